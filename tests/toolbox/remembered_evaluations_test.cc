// RememberedEvaluations: NSGA-II's own evaluations kept for the front, the
// same values as flying the front again, and only the population's kept; a
// resumed run flies again the front rows it did not evaluate.
#include "sera/toolbox/jobs/remembered_evaluations.h"

#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "sera/toolbox/config/simulation_config.h"
#include "sera/toolbox/jobs/tune_case.h"
#include "sera/tuning/pid_gains.h"

namespace sera::toolbox {
namespace {

SimulationConfig Short() {
  return ParseSimulationConfig("scenario:\n  duration_s: 3\ntuning:\n  population: 8\n  generations: 2\n", "short");
}

// Metrics aside from the wall time: what a front row reports.
void ExpectSameEvaluation(const tuning::GoalEvaluation& a, const tuning::GoalEvaluation& b) {
  EXPECT_EQ(a.diverged, b.diverged);
  ASSERT_EQ(a.goal_values.size(), b.goal_values.size());
  for (Eigen::Index i = 0; i < a.goal_values.size(); ++i) EXPECT_EQ(a.goal_values[i], b.goal_values[i]) << "goal " << i;
  ASSERT_EQ(a.runs.size(), b.runs.size());
  for (size_t p = 0; p < a.runs.size(); ++p) {
    EXPECT_EQ(a.runs[p].samples_completed, b.runs[p].samples_completed);
    EXPECT_EQ(a.runs[p].derivative_evaluations, b.runs[p].derivative_evaluations);
    EXPECT_EQ(a.runs[p].metrics.g1, b.runs[p].metrics.g1);
    EXPECT_EQ(a.runs[p].metrics.overshoot_deg, b.runs[p].metrics.overshoot_deg);
    EXPECT_EQ(a.runs[p].metrics.min_demanded_rotor_force_n, b.runs[p].metrics.min_demanded_rotor_force_n);
    EXPECT_EQ(a.runs[p].metrics.min_altitude_m, b.runs[p].metrics.min_altitude_m);
  }
}

TEST(RememberedEvaluations, KeepsTheBatchsValuesAndForgetsWhatLeftThePopulation) {
  const tuning::PidTuningProblem problem = MakeTuningProblem(Short());
  RememberedEvaluations remembered(problem);
  const int n = problem.NumVariables();
  Eigen::MatrixXd x(n, 3);
  x.col(0) = tuning::PidGains::Named("set4", 3).ToVector();
  x.col(1) = tuning::PidGains::Named("set3", 3).ToVector();
  x.col(2) = tuning::PidGains::Named("set1", 3).ToVector();
  Eigen::MatrixXd f, g, f_alone, g_alone;
  std::vector<std::uint8_t> ok, ok_alone;
  remembered.EvaluateBatch(x, 2, &f, &g, &ok);
  problem.EvaluateBatch(x, 1, &f_alone, &g_alone, &ok_alone);
  EXPECT_EQ(ok, ok_alone);
  EXPECT_TRUE(((f.array() == f_alone.array()) || (f.array().isNaN() && f_alone.array().isNaN())).all());
  EXPECT_TRUE(((g.array() == g_alone.array()) || (g.array().isNaN() && g_alone.array().isNaN())).all());
  ASSERT_EQ(remembered.size(), 3u);
  const std::vector<tuning::GoalEvaluation> flown = problem.EvaluateGoalsBatch(x, 1, false);
  for (int k = 0; k < 3; ++k) {
    ASSERT_NE(remembered.Find(x.col(k)), nullptr) << k;
    ExpectSameEvaluation(*remembered.Find(x.col(k)), flown[k]);
  }
  Eigen::VectorXd other = x.col(0);
  other[0] = std::nextafter(other[0], 1e9);  // gains differing in one bit are other gains
  EXPECT_EQ(remembered.Find(other), nullptr);

  solvers::Nsga2State state;
  state.x = x.rightCols(1);  // only set 1 stays in the population
  EXPECT_EQ(remembered.OnGeneration(state), solvers::ObserverAction::kContinue);
  EXPECT_EQ(remembered.size(), 1u);
  EXPECT_EQ(remembered.Find(x.col(0)), nullptr);
  EXPECT_NE(remembered.Find(x.col(2)), nullptr);
}

TEST(RememberedEvaluations, TheFrontIsScoredFromTheRunsFlights) {
  TuneCaseSettings settings;
  settings.threads = 2;
  const std::string dir = ::testing::TempDir() + "/remembered_front";
  std::filesystem::remove_all(dir);
  const TuneCaseResult r = TuneCase(Short(), settings, dir);
  ASSERT_FALSE(r.front.empty());
  EXPECT_EQ(r.front_rows_flown_again, 0);
  Eigen::MatrixXd x(r.problem->NumVariables(), static_cast<Eigen::Index>(r.front.size()));
  for (size_t k = 0; k < r.front.size(); ++k) x.col(static_cast<Eigen::Index>(k)) = r.front[k].gains;
  const std::vector<tuning::GoalEvaluation> flown = r.problem->EvaluateGoalsBatch(x, 1, false);
  for (size_t k = 0; k < r.front.size(); ++k) ExpectSameEvaluation(r.front[k].evaluation, flown[k]);
}

// The seed's two objectives, no hard goals: a front of several rows.
SimulationConfig SeedObjectives() {
  return ParseSimulationConfig(
      "scenario:\n  duration_s: 3\ntuning:\n  population: 12\n  generations: 3\n  objectives: g1,g2\n", "seed objectives");
}

TEST(RememberedEvaluations, AResumedRunFliesAgainTheRowsItDidNotEvaluate) {
  const std::string dir = ::testing::TempDir() + "/remembered_resume";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  TuneCaseSettings settings;
  settings.threads = 2;
  settings.checkpoint = dir + "/run.ckpt";
  const TuneCaseResult whole = TuneCase(SeedObjectives(), settings, dir + "/run");
  ASSERT_GT(whole.front.size(), 1u);
  EXPECT_EQ(whole.front_rows_flown_again, 0);
  // Resumed from its last checkpoint, the run has no generation left: this
  // session evaluated none of the front, so every row is flown again, and
  // scores as it did.
  settings.resume = true;
  const TuneCaseResult resumed = TuneCase(SeedObjectives(), settings, dir + "/run");
  ASSERT_EQ(resumed.front.size(), whole.front.size());
  EXPECT_EQ(resumed.front_rows_flown_again, static_cast<int>(resumed.front.size()));
  for (size_t k = 0; k < resumed.front.size(); ++k) {
    SCOPED_TRACE("row " + std::to_string(k));
    EXPECT_EQ(resumed.front[k].gains, whole.front[k].gains);
    ExpectSameEvaluation(resumed.front[k].evaluation, whole.front[k].evaluation);
  }
}

}  // namespace
}  // namespace sera::toolbox
