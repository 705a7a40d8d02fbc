#include "sera/learning/reset_experiment.h"

#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "sera/learning/statistics.h"
#include "sera/models/block_stacking.h"
#include "sera/models/maze.h"
#include "sera/models/maze_designs.h"

namespace sera::learning {
namespace {

bool SameCounts(const RunCounts& a, const RunCounts& b) {
  return a.resets == b.resets && a.failures == b.failures &&
         a.recovered_failures == b.recovered_failures && a.episodes == b.episodes &&
         a.total_steps == b.total_steps && a.recovery_steps == b.recovery_steps &&
         a.goals == b.goals && a.timeouts == b.timeouts && a.stuck == b.stuck &&
         a.dead_ends == b.dead_ends && a.aborts == b.aborts &&
         a.reset_policy_steps == b.reset_policy_steps && a.converged == b.converged &&
         a.episodes_to_converge == b.episodes_to_converge &&
         a.greedy_path_length == b.greedy_path_length;
}

ResetExperimentSettings BlocksSettings() {
  ResetExperimentSettings s;
  s.learning = QLearningParams::Blocks();
  s.max_steps = 50;
  return s;
}

TEST(Statistics, MeanAndSampleStandardDeviation) {
  const MeanSd s = Summarize(std::vector<double>{0.0, 1.0, 2.0});
  EXPECT_DOUBLE_EQ(s.mean, 1.0);
  EXPECT_DOUBLE_EQ(s.sd, 1.0);
  EXPECT_DOUBLE_EQ(s.min, 0.0);
  EXPECT_DOUBLE_EQ(s.max, 2.0);
  EXPECT_EQ(s.ToString(1), "1.0 \u00b1 1.0");
  EXPECT_DOUBLE_EQ(Summarize(std::vector<double>{4.0}).sd, 0.0);
  EXPECT_EQ(Summarize(std::vector<double>{}).n, 0);
}

TEST(ResetMethod, NamesRoundTrip) {
  for (ResetMethod m : kAllResetMethods) EXPECT_EQ(ParseResetMethod(MethodName(m)), m);
  EXPECT_FALSE(ParseResetMethod("msrr").has_value());
}

TEST(ResetExperimentSettings, InvalidFieldsAreNamed) {
  ResetExperimentSettings s;
  EXPECT_TRUE(s.IsValid(nullptr));
  std::string why;
  s.recovery_limit = 0;
  EXPECT_FALSE(s.IsValid(&why));
  EXPECT_EQ(why, "recovery_limit: expected 1..1000, got 0");
  s = {};
  s.converge_window = 20;
  s.max_episodes = 10;
  EXPECT_FALSE(s.IsValid(&why));
  EXPECT_THAT(why, ::testing::HasSubstr("converge_window"));
  const models::Maze maze = models::Maze::Parse(models::kMaze4Text);
  EXPECT_THROW(RunResetMethod(maze, ResetMethod::kStandard, s, 1), std::invalid_argument);
}

TEST(ResetExperiment, SeededRunsAreReproducibleAndIndependentOfThreads) {
  const models::Maze maze = models::Maze::Parse(models::kMaze11Text, "maze11");
  ResetExperimentSettings s;
  s.max_steps = 600;
  for (ResetMethod m : {ResetMethod::kStandard, ResetMethod::kSelfRecoverableReset,
                        ResetMethod::kResetPolicy}) {
    s.max_episodes = m == ResetMethod::kResetPolicy ? 300 : 5000;
    const std::vector<RunCounts> one = RunResetMethodRepeated(maze, m, s, 6, 42, 1);
    const std::vector<RunCounts> three = RunResetMethodRepeated(maze, m, s, 6, 42, 3);
    const std::vector<RunCounts> again = RunResetMethodRepeated(maze, m, s, 6, 42, 2);
    ASSERT_EQ(one.size(), 6u);
    for (std::size_t i = 0; i < one.size(); ++i) {
      EXPECT_TRUE(SameCounts(one[i], three[i])) << MethodName(m) << " run " << i;
      EXPECT_TRUE(SameCounts(one[i], again[i])) << MethodName(m) << " run " << i;
    }
    // A single run with the run's stream seed is the same run.
    EXPECT_TRUE(SameCounts(RunResetMethodRepeated(maze, m, s, 1, 42, 1)[0], one[0]));
    // Different runs differ.
    EXPECT_FALSE(SameCounts(one[0], one[1]));
  }
}

TEST(ResetExperiment, CountsAreConsistent) {
  const models::Maze maze = models::Maze::Parse(models::kMaze11Text, "maze11");
  ResetExperimentSettings s;
  s.max_steps = 300;  // short enough for a few timeouts
  for (ResetMethod m : {ResetMethod::kStandard, ResetMethod::kFailurePrevention,
                        ResetMethod::kMultiStateRecovery, ResetMethod::kSelfRecoverableReset}) {
    for (const RunCounts& c : RunResetMethodRepeated(maze, m, s, 10, 7)) {
      // One reset per unrecovered failure, timeout and stuck episode; nothing else.
      EXPECT_EQ(c.resets, c.failures - c.recovered_failures + c.timeouts + c.stuck);
      EXPECT_EQ(c.episodes, c.goals + c.dead_ends + c.resets);
      if (m == ResetMethod::kStandard || m == ResetMethod::kFailurePrevention) {
        EXPECT_EQ(c.recovered_failures, 0);
        EXPECT_EQ(c.recovery_steps, 0);
      } else {
        EXPECT_EQ(c.recovered_failures, c.failures);
      }
      EXPECT_TRUE(c.converged);
      EXPECT_EQ(c.episodes_to_converge, c.episodes);
      EXPECT_EQ(c.greedy_path_length, 24);
    }
  }
}

TEST(ResetExperiment, ResetPolicyNeedsAWayBackToTheStart) {
  const models::BlockStacking blocks(models::BlockStackingConfig::Chapter4());
  EXPECT_FALSE(StartReachableFromEverywhere(blocks));
  EXPECT_TRUE(StartReachableFromEverywhere(models::Maze::Parse(models::kMaze4Text)));
  EXPECT_THROW(RunResetMethod(blocks, ResetMethod::kResetPolicy, BlocksSettings(), 1),
               std::invalid_argument);
}

// The seed's qualitative claims (§4.6.2) on our mazes and blocks, with the
// seed's run counts and fixed seeds.
TEST(ResetExperiment, ReproducesTheSeedsOrdering) {
  const models::Maze maze4 = models::Maze::Parse(models::kMaze4Text, "maze4");
  const models::Maze maze11 = models::Maze::Parse(models::kMaze11Text, "maze11");
  const models::BlockStacking blocks(models::BlockStackingConfig::Chapter4());
  ResetExperimentSettings s4;
  ResetExperimentSettings s11;
  s11.max_steps = 600;
  auto summary = [](const models::DiscreteEnvironment& env, ResetMethod m,
                    const ResetExperimentSettings& s, int runs) {
    return SummarizeRuns(m, RunResetMethodRepeated(env, m, s, runs, 1),
                         models::ShortestPathLength(env));
  };
  for (const auto& [env, settings, runs] :
       {std::tuple<const models::DiscreteEnvironment*, ResetExperimentSettings, int>{&maze4, s4, 50},
        {&maze11, s11, 50},
        {&blocks, BlocksSettings(), 20}}) {
    const ResetMethodSummary standard = summary(*env, ResetMethod::kStandard, settings, runs);
    const ResetMethodSummary fp = summary(*env, ResetMethod::kFailurePrevention, settings, runs);
    const ResetMethodSummary msr = summary(*env, ResetMethod::kMultiStateRecovery, settings, runs);
    const ResetMethodSummary srr = summary(*env, ResetMethod::kSelfRecoverableReset, settings, runs);
    SCOPED_TRACE(env->name());
    EXPECT_LT(fp.resets.mean, standard.resets.mean);
    EXPECT_LT(fp.failures.mean, standard.failures.mean);
    EXPECT_LT(srr.failures.mean, msr.failures.mean);
    EXPECT_LT(msr.resets.mean, 1.0);  // none on maze4 and blocks, almost none on maze11
    EXPECT_LT(srr.resets.mean, 1.0);
    for (const ResetMethodSummary* s : {&standard, &fp, &msr, &srr}) {
      EXPECT_EQ(s->greedy_shortest_runs, runs) << MethodName(s->method);
    }
    if (env != &maze11) {
      EXPECT_EQ(msr.resets.max, 0.0);
      EXPECT_EQ(srr.resets.max, 0.0);
    }
    if (env == &maze4) {
      const ResetMethodSummary lnt = summary(*env, ResetMethod::kResetPolicy, settings, runs);
      EXPECT_GT(lnt.resets.mean, msr.resets.mean);
      EXPECT_GT(lnt.resets.mean, srr.resets.mean);
    }
  }
}

}  // namespace
}  // namespace sera::learning
