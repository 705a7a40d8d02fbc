// Every flight of a mission is a cost, and the missions are fair (issue 23,
// items 3 and 4): Table 2.4's costs from hand-made reports, costs.csv's
// total row, both mission strategies on one random stream, both re-tuning
// strategies under one budget rule, and the measured thresholds equal to
// what the ROC chooses on its separate seed.
#include "sera/toolbox/jobs/reflect_costs.h"

#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "sera/toolbox/jobs/learn_reflect_write.h"
#include "sera/toolbox/jobs/reflect_alpha_roc.h"
#include "sera/toolbox/jobs/reflect_retune.h"
#include "sera/toolbox/jobs/reflect_study.h"

namespace sera::toolbox {
namespace {

std::filesystem::path CostsTempDir(const std::string& name) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("sera_reflect_costs_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

// A report of `episodes` learning episodes, `failures` of them failed, a
// monitor and `checks` TC flights of which `check_crashes` crashed, and a
// deployed flight that crashed or not.
learning::ReflectionReport Report(bool is_new, long long episodes, long long failures, long long monitoring,
                                  long long monitoring_failures, bool deployed_crashed) {
  learning::ReflectionReport r;
  r.new_situation = is_new;
  r.episodes = episodes;
  r.failures = failures;
  r.monitoring_flights = monitoring;
  r.monitoring_failures = monitoring_failures;
  r.deployed.outcome.crashed = deployed_crashed;
  r.status = is_new ? learning::ReflectionStatus::kFinished : learning::ReflectionStatus::kNotNew;
  return r;
}

// Two runs, one change 0.1 -> 0.15 kg. Run 0: the self-reflective policy is
// kept and crashes; run 1: it re-learns 4 episodes (1 failed) with 3 TC
// checks. Always-RL learns 10 (2 failed) and 12 (3 failed) episodes.
ReflectStudyResult HandMadeMission() {
  ReflectStudyResult r;
  r.settings.weights = {0.1, 0.15};
  r.settings.runs = 2;
  r.mission_reflective = {{ReflectCase{0, 0.15, 0.1, Report(false, 0, 0, 1, 1, true)}},
                          {ReflectCase{1, 0.15, 0.1, Report(true, 4, 1, 4, 0, false)}}};
  r.mission_always = {{ReflectCase{0, 0.15, 0.1, Report(true, 10, 2, 0, 0, false)}},
                      {ReflectCase{1, 0.15, 0.1, Report(true, 12, 3, 0, 0, false)}}};
  return r;
}

TEST(MissionCosts, TableTwoFourCountsEveryFlight) {
  const MissionTables t = TabulateMission(HandMadeMission());
  ASSERT_EQ(t.changes.size(), 1u);
  const MissionChangeRow& c = t.changes[0];
  // Self-reflective: run 0 is 1 monitor + 1 deployed flight, both failed;
  // run 1 is 4 episodes + 4 monitoring + 1 deployed, 1 failure.
  EXPECT_EQ(CostPerRun(c.reflective_cost, CostField::kDeployedFailures), (std::vector<double>{1, 0}));
  EXPECT_EQ(CostPerRun(c.reflective_cost, CostField::kFlights), (std::vector<double>{2, 9}));
  EXPECT_EQ(CostPerRun(c.reflective_cost, CostField::kFailures), (std::vector<double>{2, 1}));
  // Always-RL: the episodes and the deployed flight.
  EXPECT_EQ(CostPerRun(c.always_cost, CostField::kFlights), (std::vector<double>{11, 13}));
  EXPECT_EQ(CostPerRun(c.always_cost, CostField::kFailures), (std::vector<double>{2, 3}));
  EXPECT_EQ(c.reflective_deployed_failures, 1);
  EXPECT_EQ(CostPerRun(t.total_reflective_cost, CostField::kMonitoringFlights), (std::vector<double>{1, 4}));
}

// The cell of `column` in the row whose first cell is `first`.
std::string CsvCell(const std::filesystem::path& file, const std::string& first, const std::string& column) {
  std::ifstream in(file);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> header;
  std::stringstream h(line);
  for (std::string cell; std::getline(h, cell, ',');) header.push_back(cell);
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream row(line);
    for (std::string cell; std::getline(row, cell, ',');) cells.push_back(cell);
    if (cells.empty() || cells[0] != first) continue;
    for (std::size_t i = 0; i < header.size() && i < cells.size(); ++i) {
      if (header[i] == column) return cells[i];
    }
  }
  return "missing";
}

TEST(MissionCosts, CostsCsvHasEveryKindPerChangeAndInTotal) {
  const auto dir = CostsTempDir("csv");
  WriteCosts(TabulateMission(HandMadeMission()), dir);
  const auto csv = dir / "costs.csv";
  EXPECT_EQ(CsvCell(csv, "0.1", "reflective_all_deployed_failures_mean"), "0.5");
  EXPECT_EQ(CsvCell(csv, "0.1", "reflective_all_monitoring_flights_mean"), "2.5");
  EXPECT_EQ(CsvCell(csv, "total", "reflective_all_failures_mean"), "1.5");
  EXPECT_EQ(CsvCell(csv, "total", "always_all_flights_mean"), "12");
  EXPECT_EQ(CsvCell(csv, "total", "reflective_deployed_failures"), "1");
  std::filesystem::remove_all(dir);
}

TEST(MissionCosts, BothStrategiesDrawTheSameStream) {
  // α_th 0: the self-reflective strategy re-learns at the first change as
  // always-RL does, from the same designed policy; with b = 0 and equal
  // caps both have the same budget, and TC_th 0 is never met, so both run
  // the same episodes: on the same stream they fail in the same episodes.
  ReflectStudySettings s;
  s.task.duration_s = 3.0;
  s.task.avi.epsilon = 0.5;  // many random draws: another stream would fail elsewhere
  s.weights = {0.1, 0.3};
  s.reflection.necessity.alpha_threshold = 0.0;
  s.reflection.b = 0.0;
  s.reflection.termination.tc_threshold = 0.0;
  s.reflection.termination.tc_threshold_max = 0.0;
  s.reflection.episode_max_init = 40;
  s.always_relearn_cap = 40;
  s.episode_scale = 1.0;
  s.runs = 1;
  const ReflectStudyResult r = RunReflectStudy(s, {false, true, false}, nullptr);
  const learning::ReflectionReport& x = r.mission_reflective[0][0].report;
  const learning::ReflectionReport& y = r.mission_always[0][0].report;
  ASSERT_TRUE(x.new_situation);
  EXPECT_EQ(x.episodes, y.episodes);
  EXPECT_EQ(x.failures, y.failures);
  EXPECT_GT(y.failures, 0);  // the comparison is about something
  EXPECT_EQ(MissionStream(0), MissionStream(0));
  EXPECT_NE(MissionStream(0), MissionStream(1));
}

RetuneStudySettings TinyRetune(int tunings_per_change) {
  RetuneStudySettings s;
  s.retune.task.duration_s = 2.0;
  s.retune.population = 4;
  s.retune.generations = 1;
  s.timeline = {0.1, 0.25};
  s.design_tunings = 1;
  s.tunings_per_change = tunings_per_change;
  s.critical_cog_threshold = false;
  s.reflection.necessity.alpha_threshold = 0.0;  // every change is new for the self-reflective re-tuner
  s.reflection.termination.tc_threshold = 0.0;   // never met: the budget ends both
  s.reflection.termination.tc_threshold_max = 0.0;
  s.threads = 1;
  return s;
}

TEST(RetuneCosts, BothStrategiesFollowOneBudgetRuleOnOneStream) {
  for (int n : {1, 2}) {
    const auto dir = CostsTempDir("retune" + std::to_string(n));
    const std::vector<RetuneTimeline> lines = RunRetuneStudy(TinyRetune(n), dir);
    const learning::ReflectionReport& x = lines[0].changes[0].report;
    const learning::ReflectionReport& y = lines[1].changes[0].report;
    ASSERT_TRUE(x.new_situation);
    EXPECT_EQ(x.episodes, n) << n;
    EXPECT_EQ(y.episodes, n) << n;
    // Monitor + a TC flight after each tuning, for both.
    EXPECT_EQ(x.monitoring_flights, 1 + n);
    EXPECT_EQ(y.monitoring_flights, 1 + n);
    // The same stream seeds the same first tuning from the same gains.
    ASSERT_FALSE(x.tc_history.empty());
    ASSERT_FALSE(y.tc_history.empty());
    EXPECT_EQ(x.tc_history[0].tc, y.tc_history[0].tc);
    EXPECT_EQ(lines[0].changes[0].simulations, lines[1].changes[0].simulations);
    std::filesystem::remove_all(dir);
  }
}

TEST(MeasuredThresholds, AreWhatTheRocChoosesOnItsSeparateSeed) {
  AlphaRocSettings s = MeasuredThresholdsRoc();
  EXPECT_NE(s.seed, ReflectStudySettings{}.seed);  // not the reported study's seed
  // The choice reads the calibration runs only: one held-out run is enough here.
  s.runs = s.calibration_runs + 1;
  const AlphaRocResult r = RunAlphaRoc(s);
  const NecessityThresholds m = MeasuredThresholds();
  EXPECT_DOUBLE_EQ(r.chosen.cog_change_e_m, m.cog_change_e_m);
  EXPECT_DOUBLE_EQ(r.chosen.alpha_threshold, m.alpha_threshold);
  // Table 2.2 of the seed: ΔC_Qe 0.15 m, α_th 0.5.
  const NecessityThresholds seed = NamedThresholds("seed", "--thresholds");
  EXPECT_DOUBLE_EQ(seed.cog_change_e_m, 0.15);
  EXPECT_DOUBLE_EQ(seed.alpha_threshold, 0.5);
  EXPECT_DOUBLE_EQ(NamedThresholds("measured", "--thresholds").alpha_threshold, m.alpha_threshold);
  EXPECT_THROW(NamedThresholds("paper", "--thresholds"), std::invalid_argument);
}

}  // namespace
}  // namespace sera::toolbox
