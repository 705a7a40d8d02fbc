// TuneCase as a library: the warm-start individuals are the first of the
// initial population, the folder holds the resolved configuration, robust
// cases fly every plant.
#include "sera/toolbox/jobs/tune_case.h"

#include <filesystem>

#include <gtest/gtest.h>

#include "tests/common/test_files.h"

namespace sera::toolbox {
namespace {

std::string Fresh(const std::string& name) { return sera::testing::FreshDir(name).string(); }

class FirstGeneration final : public solvers::Nsga2Observer {
 public:
  solvers::ObserverAction OnGeneration(const solvers::Nsga2State& state) override {
    if (state.generation == 0) x = state.x;
    return solvers::ObserverAction::kContinue;
  }
  Eigen::MatrixXd x;
};

SimulationConfig Short() {
  return ParseSimulationConfig("scenario:\n  duration_s: 3\ntuning:\n  population: 8\n  generations: 1\n", "short");
}

TEST(TuneCase, WarmStartIndividualsOpenThePopulation) {
  SimulationConfig c = Short();
  c.tuning.initial_population = "set4,set5";
  FirstGeneration first;
  TuneCaseSettings settings;
  settings.threads = 1;
  settings.make_observers = [&](const tuning::PidTuningProblem&) { return std::vector<solvers::Nsga2Observer*>{&first}; };
  const std::string dir = ::testing::TempDir() + "/tune_case_warm";
  std::filesystem::remove_all(dir);  // a run of an earlier suite would be refused
  const TuneCaseResult r = TuneCase(c, settings, dir);
  ASSERT_EQ(first.x.cols(), 8);
  EXPECT_EQ(first.x.col(0), tuning::PidGains::Named("set4", 3).ToVector());
  EXPECT_EQ(first.x.col(1), tuning::PidGains::Named("set5", 3).ToVector());
  // The rest are the seeded random draws: the same as without a warm start.
  c.tuning.initial_population = "none";
  FirstGeneration cold;
  settings.make_observers = [&](const tuning::PidTuningProblem&) { return std::vector<solvers::Nsga2Observer*>{&cold}; };
  TuneCase(c, settings, Fresh("tune_case_warm_cold"));
  EXPECT_EQ(first.x.rightCols(6), cold.x.rightCols(6));
  EXPECT_NE(first.x.col(0), cold.x.col(0));
  EXPECT_TRUE(std::filesystem::exists(dir + "/config.yaml"));
  EXPECT_EQ(r.summary.evaluations, 16);
}

TEST(TuneCase, DefaultPopulationOpensWithTheConfigsGains) {
  SimulationConfig c = ParseSimulationConfig(
      "scenario:\n  duration_s: 3\ncontroller:\n  gains: set3\ntuning:\n  population: 8\n  generations: 1\n", "short");
  FirstGeneration first;
  TuneCaseSettings settings;
  settings.threads = 1;
  settings.make_observers = [&](const tuning::PidTuningProblem&) { return std::vector<solvers::Nsga2Observer*>{&first}; };
  const TuneCaseResult r = TuneCase(c, settings, Fresh("tune_case_default_warm"));
  ASSERT_EQ(first.x.cols(), 8);
  EXPECT_EQ(first.x.col(0), tuning::PidGains::Named("set3", 3).ToVector());
  EXPECT_NE(first.x.col(1), tuning::PidGains::Named("set3", 3).ToVector());
  EXPECT_EQ(r.summary.evaluations, 16);
}

TEST(TuneCase, RobustCaseFliesEveryPlant) {
  SimulationConfig c = Short();
  c.tuning.plants = PayloadPlants("0,0.2");
  TuneCaseSettings settings;
  settings.threads = 2;
  const TuneCaseResult r = TuneCase(c, settings, Fresh("tune_case_robust"));
  ASSERT_FALSE(r.front.empty());
  EXPECT_EQ(r.front[0].evaluation.runs.size(), 2u);
  EXPECT_EQ(r.manual[0].evaluation.runs[1].trajectory.size(), r.manual[0].evaluation.runs[0].trajectory.size());
}

}  // namespace
}  // namespace sera::toolbox
