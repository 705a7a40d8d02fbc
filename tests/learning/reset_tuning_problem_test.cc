#include "sera/learning/reset_tuning_problem.h"

#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "sera/models/block_stacking.h"
#include "sera/models/maze.h"
#include "sera/models/maze_designs.h"
#include "sera/solvers/nsga2.h"

namespace sera::learning {
namespace {

ResetTuningOptions MazeOptions() {
  ResetTuningOptions o;
  o.runs = 5;
  o.base.max_steps = 600;
  return o;
}

TEST(ResetTuningProblem, IntegersOwnUnitIntervals) {
  EXPECT_EQ(ResetTuningProblem::RoundToInteger(0.5, 1, 7), 1);  // the widened lower edge
  EXPECT_EQ(ResetTuningProblem::RoundToInteger(1.49, 1, 7), 1);
  EXPECT_EQ(ResetTuningProblem::RoundToInteger(1.5, 1, 7), 2);
  EXPECT_EQ(ResetTuningProblem::RoundToInteger(6.5, 1, 7), 7);
  EXPECT_EQ(ResetTuningProblem::RoundToInteger(7.5, 1, 7), 7);  // the widened upper edge
  EXPECT_EQ(ResetTuningProblem::RoundToInteger(-3.0, 1, 7), 1);
}

TEST(ResetTuningProblem, BoundsAndDecoding) {
  const models::Maze maze = models::Maze::Parse(models::kMaze11Text, "maze11");
  const ResetTuningProblem p(maze, MazeOptions());
  EXPECT_EQ(p.NumVariables(), 3);
  EXPECT_EQ(p.NumObjectives(), 2);
  EXPECT_DOUBLE_EQ(p.LowerBounds()[0], 0.5);
  EXPECT_DOUBLE_EQ(p.UpperBounds()[0], 7.5);
  EXPECT_DOUBLE_EQ(p.LowerBounds()[1], 99.5);
  EXPECT_DOUBLE_EQ(p.UpperBounds()[2], 0.3);
  const ResetExperimentSettings s = p.Decode(Eigen::Vector3d(2.6, 349.4, 0.05));
  EXPECT_EQ(s.recovery_limit, 3);
  EXPECT_EQ(s.max_steps, 349);
  EXPECT_DOUBLE_EQ(s.learning.epsilon, 0.05);
  EXPECT_DOUBLE_EQ(s.learning.alpha, 0.5);  // untouched parts come from base
  ResetTuningOptions fixed = MazeOptions();
  fixed.tune_epsilon = false;
  EXPECT_EQ(ResetTuningProblem(maze, fixed).NumVariables(), 2);
}

TEST(ResetTuningProblem, ObjectivesAreTheSeededMeans) {
  const models::Maze maze = models::Maze::Parse(models::kMaze11Text, "maze11");
  const ResetTuningOptions o = MazeOptions();
  const ResetTuningProblem p(maze, o);
  const Eigen::Vector3d x(2.0, 200.0, 0.1);
  const solvers::PointEvaluation a = solvers::EvaluatePoint(p, x);
  const solvers::PointEvaluation b = solvers::EvaluatePoint(p, x);
  ASSERT_TRUE(a.ok);
  EXPECT_EQ(a.f, b.f);  // common random numbers: deterministic in x
  double resets = 0.0, steps = 0.0;
  for (const RunCounts& c : RunResetMethodRepeated(maze, o.method, p.Decode(x), o.runs, o.seed)) {
    resets += static_cast<double>(c.resets) / o.runs;
    steps += static_cast<double>(c.total_steps) / o.runs;
  }
  EXPECT_DOUBLE_EQ(a.f[0], resets);
  EXPECT_DOUBLE_EQ(a.f[1], steps);
  // Short episodes cost resets on this maze: the objective sees the step limit.
  EXPECT_GT(a.f[0], solvers::EvaluatePoint(p, Eigen::Vector3d(2.0, 1000.0, 0.1)).f[0]);
}

TEST(ResetTuningProblem, RejectsMethodsWithoutRecoveryLimit) {
  const models::Maze maze = models::Maze::Parse(models::kMaze4Text);
  ResetTuningOptions o = MazeOptions();
  o.method = ResetMethod::kFailurePrevention;
  EXPECT_THROW(ResetTuningProblem(maze, o), std::invalid_argument);
  o = MazeOptions();
  o.min_recovery_limit = 5;
  o.max_recovery_limit = 2;
  std::string why;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("recovery limit range"), std::string::npos);
}

TEST(ResetTuningProblem, Nsga2ReturnsAFrontInsideTheBounds) {
  const models::BlockStacking blocks(models::BlockStackingConfig::Chapter4());
  ResetTuningOptions o;
  o.base.learning = QLearningParams::Blocks();
  o.runs = 5;
  o.max_recovery_limit = 5;
  o.min_max_steps = 10;
  o.max_max_steps = 100;
  const ResetTuningProblem p(blocks, o);
  solvers::Nsga2Options nsga;
  nsga.population_size = 8;
  nsga.generations = 3;
  const solvers::Summary a = solvers::Nsga2(nsga).Solve(p);
  ASSERT_TRUE(a.IsSolutionUsable()) << a.message;
  for (const solvers::Solution& s : a.solutions) {
    const ResetExperimentSettings d = p.Decode(s.x);
    EXPECT_GE(d.recovery_limit, 1);
    EXPECT_LE(d.recovery_limit, 5);
    EXPECT_GE(d.max_steps, 10);
    EXPECT_LE(d.max_steps, 100);
    EXPECT_GE(s.f[0], 0.0);
  }
  nsga.num_threads = 2;
  const solvers::Summary b = solvers::Nsga2(nsga).Solve(p);
  ASSERT_EQ(a.solutions.size(), b.solutions.size());
  for (std::size_t i = 0; i < a.solutions.size(); ++i) EXPECT_EQ(a.solutions[i].f, b.solutions[i].f);
}

}  // namespace
}  // namespace sera::learning
