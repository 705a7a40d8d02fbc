// Re-tuning as the learner of the self-reflective strategy
// (toolbox/jobs/reflect_retune.h) with tiny NSGA-II budgets: the flights a tuning
// spends, the warm start from the previous front, a situation that is not new
// costing only the monitor, the (2.6) budget, and the study's independence
// from the thread count.
#include "sera/toolbox/jobs/reflect_retune.h"

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace sera::toolbox {
namespace {

std::filesystem::path RetuneTempDir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("sera_retune_test_" + name);
  std::filesystem::remove_all(dir);
  return dir;
}

RetuneSettings Tiny() {
  RetuneSettings s;
  s.task.duration_s = 2.0;
  s.population = 4;
  s.generations = 1;
  return s;
}

nlohmann::json ReadJson(const std::filesystem::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}

TEST(RetuningLearner, OneTuningSpendsTheFlightsItCounts) {
  const auto dir = RetuneTempDir("count");
  RetuningLearner learner(Tiny(), 0.2, dir);
  learning::Rng rng(1);
  EXPECT_FALSE(learner.RunEpisode(rng).failed);
  // NSGA-II: N (G + 1) = 8 evaluations; TuneCase scores set4..set1 and the
  // reference set (5), then re-flies the front (1..N rows).
  const nlohmann::json summary = ReadJson(dir / "tuning-1" / "summary.json");
  EXPECT_EQ(summary["evaluations"].get<long long>(), 8);
  EXPECT_GE(learner.simulations(), 5 + 8 + 1);
  EXPECT_LE(learner.simulations(), 5 + 8 + 4);
  EXPECT_EQ(learner.tunings(), 1);
  EXPECT_TRUE(std::filesystem::exists(learner.front_csv()));
}

TEST(RetuningLearner, TheNextTuningStartsFromThePreviousFront) {
  const auto dir = RetuneTempDir("warm");
  RetuningLearner learner(Tiny(), 0.2, dir);
  learning::Rng rng(2);
  learner.RunEpisode(rng);
  const std::string front = learner.front_csv();
  learner.RunEpisode(rng);
  const nlohmann::json first = ReadJson(dir / "tuning-1" / "summary.json");
  const nlohmann::json second = ReadJson(dir / "tuning-2" / "summary.json");
  EXPECT_EQ(first["initial_population"]["source"].get<std::string>(), "config");
  EXPECT_EQ(second["initial_population"]["source"].get<std::string>(), front);
  EXPECT_GE(second["initial_population"]["individuals"].get<int>(), 1);
}

TEST(RetuningLearner, ASituationThatIsNotNewCostsOnlyTheMonitor) {
  RetuningLearner learner(Tiny(), 0.2, RetuneTempDir("notnew"));
  learning::SelfReflectionSettings rs;
  rs.necessity.alpha_threshold = 1.0;  // nothing is new
  learning::Rng rng(3);
  const learning::ReflectionReport r = learning::SelfReflect(learner, rs, rng);
  EXPECT_FALSE(r.new_situation);
  EXPECT_EQ(r.episodes, 0);
  EXPECT_EQ(learner.tunings(), 0);
  EXPECT_EQ(learner.simulations(), 1);
}

TEST(RetuningLearner, ANewSituationTunesWithinTheBudgetOfTwoSix) {
  RetuningLearner learner(Tiny(), 0.2, RetuneTempDir("budget"));
  learning::SelfReflectionSettings rs;
  rs.necessity.alpha_threshold = 0.0;  // everything with α > 0 is new
  rs.episode_max_init = 1;
  rs.b = 0.0;                       // (2.6): exactly one tuning
  rs.termination.tc_threshold = 0.0;  // never met: the budget ends it
  rs.termination.tc_threshold_max = 0.0;
  learning::Rng rng(4);
  const learning::ReflectionReport r = learning::SelfReflect(learner, rs, rng);
  ASSERT_TRUE(r.new_situation);
  EXPECT_EQ(r.episode_max, 1);
  EXPECT_EQ(r.episodes, 1);
  EXPECT_EQ(learner.tunings(), 1);
  EXPECT_NE(r.status, learning::ReflectionStatus::kFinished);
}

TEST(RetuneStudy, IsIdenticalForOneAndTwoThreads) {
  RetuneStudySettings s;
  s.retune = Tiny();
  s.timeline = {0.1, 0.25};
  s.design_tunings = 1;
  s.tunings_per_change = 1;
  s.reflection.episode_max_init = 1;
  s.threads = 1;
  const std::vector<RetuneTimeline> one = RunRetuneStudy(s, RetuneTempDir("threads1"));
  s.threads = 2;
  const std::vector<RetuneTimeline> two = RunRetuneStudy(s, RetuneTempDir("threads2"));
  ASSERT_EQ(one.size(), 3u);
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(one[k].strategy, two[k].strategy);
    EXPECT_EQ(one[k].simulations(), two[k].simulations());
    ASSERT_EQ(one[k].changes.size(), 1u);
    EXPECT_EQ(one[k].changes[0].report.alpha, two[k].changes[0].report.alpha);
    EXPECT_EQ(one[k].changes[0].report.tc, two[k].changes[0].report.tc);
    EXPECT_EQ(one[k].changes[0].report.deployed.outcome.performance,
              two[k].changes[0].report.deployed.outcome.performance);
  }
  // Never re-tuning spends the monitor's flight only; always re-tuning its tuning too.
  EXPECT_EQ(one[2].simulations(), 1);
  EXPECT_EQ(one[1].changes[0].report.episodes, 1);
}

TEST(RetuneSettings, BadInputNamesTheOption) {
  RetuneSettings s = Tiny();
  s.population = 3;
  try {
    s.Validate();
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("--retune-population"), std::string::npos);
  }
  s = Tiny();
  s.generations = 0;
  EXPECT_THROW(s.Validate(), std::invalid_argument);
  RetuneStudySettings st;
  st.timeline = {0.1};
  EXPECT_THROW(st.Validate(), std::invalid_argument);
}

}  // namespace
}  // namespace sera::toolbox
