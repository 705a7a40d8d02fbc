// A flight's miss known before its end (tuning::MissedForCertain), and the
// held-out check that ends flights there (PidTuningProblem::
// MeetHardGoalsBatch). The oracle is the whole flight: on the default's and
// the held-out maneuvers, with gain sets scattered around the default's,
// every goal said to be missed at some sample is missed by the whole
// flight, and the verdicts with flights ended early are those of the whole
// flights, for 1 and 2 threads and 5 and the default lanes.
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "sera/toolbox/config/simulation_config.h"
#include "sera/toolbox/jobs/validate_front.h"
#include "sera/tuning/cascaded_pid_controller.h"
#include "sera/tuning/closed_loop_stepper.h"
#include "sera/tuning/pid_gains.h"
#include "sera/tuning/pid_tuning_problem.h"
#include "tests/toolbox/scattered_gains.h"

namespace sera::toolbox {
namespace {

// The default's gains, then gain sets scattered around them.
Eigen::MatrixXd ScatteredGains(const SimulationConfig& c, int count, std::uint64_t seed) {
  return test_fixtures::ScatteredGains(c, count, seed, true);
}

// The default config flying one maneuver.
SimulationConfig On(const tuning::Scenario& s) {
  SimulationConfig c = DefaultSimulationConfig();
  c.tuning.scenarios = {s};
  return c;
}

std::vector<tuning::Scenario> Maneuvers() {
  std::vector<tuning::Scenario> all = HeldOutScenarios(DefaultSimulationConfig());
  all.push_back(DefaultSimulationConfig().scenario);
  return all;
}

TEST(MissedForCertain, EveryMissItCallsIsTheWholeFlightsMiss) {
  std::map<std::string, int> called;  // goal name: flights whose miss it called before the end
  int checked = 0;
  for (const tuning::Scenario& s : Maneuvers()) {
    const tuning::PidTuningProblem problem = MakeTuningProblem(On(s));
    std::vector<tuning::TuningGoal> goals = problem.goals();
    // Sums without a mean, hard, at limits some of these flights pass.
    goals.push_back({tuning::GoalType::kG1, true, 2e3});
    goals.push_back({tuning::GoalType::kG2, true, 20.0});
    const Eigen::MatrixXd x = ScatteredGains(DefaultSimulationConfig(), 8, 11);
    const tuning::PlantCase& plant = problem.plant(0);
    for (Eigen::Index k = 0; k < x.cols(); ++k) {
      SCOPED_TRACE(s.name + ", gain set " + std::to_string(k));
      tuning::CascadedPidController pid(tuning::PidGains::FromVector(x.col(k)), plant.nominal_model,
                                        problem.controller_options());
      tuning::ClosedLoopStepper flight(plant.simulator, pid, false);
      std::vector<int> called_at(goals.size(), -1);
      while (!flight.finished()) {
        const tuning::Metrics so_far = flight.MetricsSoFar();
        for (size_t j = 0; j < goals.size(); ++j)
          if (called_at[j] < 0 && !tuning::IsLoopGoal(goals[j].type) &&
              tuning::MissedForCertain(goals[j], so_far, flight.num_samples(), problem.goal_context()))
            called_at[j] = flight.sample_index();
        flight.Step();
      }
      const tuning::SimulationResult whole = flight.Result();
      if (whole.status != tuning::SimulationStatus::kCompleted) continue;  // a miss anyway
      for (size_t j = 0; j < goals.size(); ++j) {
        if (called_at[j] < 0) continue;
        ++checked;
        ++called[goals[j].Name()];
        EXPECT_GT(tuning::GoalValue(goals[j], whole.metrics, problem.goal_context()), 1.0)
            << goals[j].Name() << " called missed at sample " << called_at[j];
      }
    }
  }
  // Not vacuous: each kind of rule called some completed flight's miss.
  for (const char* name : {"rotor_forces", "settling", "smoothness_limit", "saturation_time", "g1_limit", "g2_limit"})
    EXPECT_GT(called[name], 0) << name;
  EXPECT_GT(checked, 50);
}

TEST(MeetHardGoalsBatch, GivesTheWholeFlightsVerdictsAndEndsMostMissesEarly) {
  int ended_early = 0, meets = 0, misses = 0;
  for (const tuning::Scenario& s : Maneuvers()) {
    tuning::PidTuningProblem problem = MakeTuningProblem(On(s));
    const Eigen::MatrixXd x = ScatteredGains(DefaultSimulationConfig(), 24, 5);
    std::vector<bool> expected;
    for (const tuning::GoalEvaluation& e : problem.EvaluateGoalsBatch(x, 2, false))
      expected.push_back(problem.MeetsHardGoals(e));
    for (int lanes : {-1, 5}) {
      problem.set_lanes(lanes);
      for (int threads : {1, 2}) {
        SCOPED_TRACE(s.name + ", lanes " + std::to_string(lanes) + ", " + std::to_string(threads) + " threads");
        const tuning::PidTuningProblem::HardGoalVerdicts v = problem.MeetHardGoalsBatch(x, threads);
        EXPECT_EQ(v.meets, expected);
        if (lanes == -1 && threads == 2) ended_early += v.flights_ended_early;
      }
    }
    for (bool m : expected) (m ? meets : misses) += 1;
  }
  EXPECT_GT(meets, 0);
  EXPECT_GT(ended_early, misses / 2) << "of " << misses << " missing flights";
}

TEST(MeetHardGoalsBatch, FliesWholeWhereOneRealisationsMissNeedNotBeTheRows) {
  // The mean over three noise realisations: one flight's miss is not its
  // row's, so every flight flies to its end.
  tuning::Scenario noisy = HeldOutScenarios(DefaultSimulationConfig()).back();
  SimulationConfig c = On(noisy);
  c.tuning.noise_realisations = 3;
  c.tuning.noise_statistic = tuning::NoiseStatistic::kMean;
  const tuning::PidTuningProblem problem = MakeTuningProblem(c);
  const Eigen::MatrixXd x = ScatteredGains(DefaultSimulationConfig(), 6, 3);
  std::vector<bool> expected;
  for (const tuning::GoalEvaluation& e : problem.EvaluateGoalsBatch(x, 2, false))
    expected.push_back(problem.MeetsHardGoals(e));
  const tuning::PidTuningProblem::HardGoalVerdicts v = problem.MeetHardGoalsBatch(x, 2);
  EXPECT_EQ(v.meets, expected);
  EXPECT_EQ(v.flights_ended_early, 0);
}

}  // namespace
}  // namespace sera::toolbox
