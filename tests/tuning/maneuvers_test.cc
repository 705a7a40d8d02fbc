// Several maneuvers and noise realisations in one tuning problem: each goal is
// the stated statistic over a (plant, scenario)'s realisations, then the worst
// over them; realisations are common random numbers (the same seed for every
// candidate), and the batch evaluation is the same on 1 and 2 threads, in
// lanes and one at a time, with a payload-event scenario (flown one at a
// time) beside lane-flown ones. A scenario's payload events are applied as
// the stepper's own.
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "sera/tuning/cascaded_pid_controller.h"
#include "sera/tuning/closed_loop_stepper.h"
#include "sera/tuning/lane_flights.h"
#include "sera/tuning/pid_gains.h"
#include "sera/tuning/pid_tuning_problem.h"
#include "tests/tuning/expect_same_results.h"
#include "tests/tuning/seed_tuning_problem.h"

namespace sera::tuning {
namespace {

using models::AerialManipulatorParameters;

TEST(NoiseStatistic, KnownAnswers) {
  EXPECT_EQ(ApplyNoiseStatistic(NoiseStatistic::kMean, {1.0, 2.0, 3.0, 4.0}), 2.5);
  EXPECT_EQ(ApplyNoiseStatistic(NoiseStatistic::kMax, {1.0, 7.0, 3.0}), 7.0);
  // Nearest rank: ceil(0.9 N)-th smallest.
  EXPECT_EQ(ApplyNoiseStatistic(NoiseStatistic::kP90, {10, 9, 8, 7, 6, 5, 4, 3, 2, 1}), 9.0);
  std::vector<double> twenty;
  for (int i = 20; i >= 1; --i) twenty.push_back(i);
  EXPECT_EQ(ApplyNoiseStatistic(NoiseStatistic::kP90, twenty), 18.0);
  EXPECT_EQ(ApplyNoiseStatistic(NoiseStatistic::kP90, {3.0, 1.0, 2.0}), 3.0);  // N < 10: the largest
  EXPECT_EQ(ApplyNoiseStatistic(NoiseStatistic::kMean, {0.1}), 0.1);
  EXPECT_THROW(ApplyNoiseStatistic(NoiseStatistic::kMean, {}), std::invalid_argument);
  EXPECT_THROW(ParseNoiseStatistic("median", "tuning.noise_statistic"), std::invalid_argument);
}

Scenario Maneuver(int which) {
  Scenario s = Scenario::Seed(3);
  s.duration_s = 3.0;
  if (which == 1) {  // a faster circle with a gust and noise
    s.name = "fast gusty circle";
    s.position_reference[0].frequency_rad_s = s.position_reference[1].frequency_rad_s = 0.6;
    s.disturbance.type = DisturbanceType::kGust;
    s.disturbance.gust_force_std_n = {0.3, 0.3, 0.1};
    s.sensor_noise.position_m = 0.005;
    s.sensor_noise.attitude_rad = 0.005;
  } else if (which == 2) {  // a payload picked up at 1 s
    s.name = "pick-up";
    s.payload_events = {{1.0, 0.1}};
    s.sensor_noise.joints_rad = 0.002;
  } else {
    s.name = "circle";
  }
  return s;
}

// Cases: scenario s, realisation r at s N + r, seeds as a tuning derives
// them (any fixed function of (s, r) will do here).
std::vector<PlantCase> ManeuverCases(int realisations, bool with_pickup) {
  const AerialManipulatorParameters p = AerialManipulatorParameters::Seed();
  std::vector<PlantCase> cases;
  for (int s = 0; s < (with_pickup ? 3 : 2); ++s) {
    const ClosedLoopSimulator base(p, {}, Maneuver(s), {});
    for (int r = 0; r < realisations; ++r)
      cases.push_back({"case", base.WithSeed(1000 + 10 * s + r), p});
  }
  return cases;
}

Eigen::MatrixXd Candidates() {
  Eigen::MatrixXd x(27, 6);
  x.col(0) = PidGains::Named("set4", 3).ToVector();
  x.col(1) = PidGains::Named("set5", 3).ToVector();
  x.col(2) = PidGains::Named("set6", 3).ToVector();
  x.col(3) = PidGains::Named("set1", 3).ToVector();  // diverges
  x.col(4) = 0.5 * (x.col(1) + x.col(2));
  x.col(5) = 0.9 * x.col(0) + 0.1 * x.col(2);
  return x;
}

TEST(Maneuvers, EachGoalIsTheStatisticOverRealisationsThenTheWorstOverManeuvers) {
  constexpr int kRealisations = 4;
  for (NoiseStatistic statistic : {NoiseStatistic::kMean, NoiseStatistic::kP90, NoiseStatistic::kMax}) {
    PidTuningOptions o;
    o.noise_realisations = kRealisations;
    o.noise_statistic = statistic;
    const PidTuningProblem problem(ManeuverCases(kRealisations, false), {}, o);
    const GoalEvaluation e = problem.EvaluateGoals(PidGains::Named("set5", 3).ToVector());
    ASSERT_FALSE(e.diverged);
    ASSERT_EQ(e.runs.size(), 2u * kRealisations);
    for (size_t g = 0; g < problem.goals().size(); ++g) {
      double worst = 0.0;
      for (int s = 0; s < 2; ++s) {
        std::vector<double> v;
        for (int r = 0; r < kRealisations; ++r)
          v.push_back(GoalValue(problem.goals()[g], e.runs[s * kRealisations + r].metrics, problem.goal_context()));
        double reduced = 0.0;
        if (statistic == NoiseStatistic::kMean) reduced = (v[0] + v[1] + v[2] + v[3]) / 4.0;
        else reduced = std::max(std::max(v[0], v[1]), std::max(v[2], v[3]));  // p90 of 4 is the largest
        worst = std::max(worst, reduced);
      }
      EXPECT_DOUBLE_EQ(e.goal_values[g], worst) << ToString(statistic) << ", goal " << g;
    }
    // The realisations differ (the noise is not the same draw four times)...
    EXPECT_NE(e.runs[kRealisations].metrics.g1, e.runs[kRealisations + 1].metrics.g1);
  }
  // ...and the realisations are common random numbers: flown again, the same.
  PidTuningOptions o;
  o.noise_realisations = kRealisations;
  const PidTuningProblem problem(ManeuverCases(kRealisations, false), {}, o);
  const Eigen::VectorXd gains = PidGains::Named("set6", 3).ToVector();
  EXPECT_EQ(problem.EvaluateGoals(gains).goal_values, problem.EvaluateGoals(gains).goal_values);
}

// The loop goals of noise realisations, which share one linearised loop,
// are analysed once per case: 2 maneuvers x 3 realisations give 2 analyses,
// and the goals (and a miss in words) equal those of a problem whose
// realisations are simulators built one by one (each analysed).
TEST(Maneuvers, RealisationsOfACaseShareItsLoopAnalysis) {
  constexpr int kRealisations = 3;
  PidTuningOptions o = test_fixtures::SeedGoalsWithPoles();
  o.noise_realisations = kRealisations;
  const PidTuningProblem shared(ManeuverCases(kRealisations, false), {}, o);
  const AerialManipulatorParameters p = AerialManipulatorParameters::Seed();
  std::vector<PlantCase> one_by_one;
  for (int s = 0; s < 2; ++s)
    for (int r = 0; r < kRealisations; ++r) {
      Scenario scenario = Maneuver(s);
      scenario.seed = 1000 + 10 * s + r;  // ManeuverCases' seeds
      one_by_one.push_back({"case", ClosedLoopSimulator(p, {}, scenario, {}), p});
    }
  const PidTuningProblem each(one_by_one, {}, o);
  const Eigen::MatrixXd x = Candidates();
  ASSERT_TRUE(shared.LoopScores(x.col(0)).has_value());
  EXPECT_EQ(shared.LoopScores(x.col(0))->size(), 2u);
  EXPECT_EQ(each.LoopScores(x.col(0))->size(), 6u);
  const std::vector<GoalEvaluation> a = shared.EvaluateGoalsBatch(x, 2, false), b = each.EvaluateGoalsBatch(x, 1, false);
  const int goal = static_cast<int>(o.goals.size()) - 1;
  int measured = 0;
  for (Eigen::Index k = 0; k < x.cols(); ++k) {
    EXPECT_EQ(a[k].diverged, b[k].diverged) << k;
    EXPECT_TRUE(a[k].goal_values == b[k].goal_values) << k;
    if (!a[k].diverged) ++measured;
    EXPECT_EQ(shared.DescribeLoopGoalMiss(x.col(k), goal), each.DescribeLoopGoalMiss(x.col(k), goal)) << k;
  }
  EXPECT_GE(measured, 4);
  // A controller model of another plant is another loop, even on the same simulator.
  std::vector<PlantCase> other_model = ManeuverCases(kRealisations, false);
  other_model[1].nominal_model.payload_kg = 0.05;
  EXPECT_EQ(PidTuningProblem(other_model, {}, o).LoopScores(x.col(0))->size(), 3u);
}

TEST(Maneuvers, TheBatchIsTheSameOnOneAndTwoThreadsInLanesAndOneAtATime) {
  PidTuningOptions o;
  o.noise_realisations = 2;
  o.noise_statistic = NoiseStatistic::kP90;
  PidTuningProblem problem(ManeuverCases(2, true), {}, o);
  const Eigen::MatrixXd x = Candidates();
  Eigen::MatrixXd f1, g1, f2, g2, f3, g3;
  std::vector<std::uint8_t> ok1, ok2, ok3;
  problem.EvaluateBatch(x, 1, &f1, &g1, &ok1);
  problem.EvaluateBatch(x, 2, &f2, &g2, &ok2);
  problem.set_lanes(0);
  problem.EvaluateBatch(x, 2, &f3, &g3, &ok3);
  EXPECT_TRUE(f1 == f2 && g1 == g2 && ok1 == ok2);
  EXPECT_TRUE(f1 == f3 && g1 == g3 && ok1 == ok3);
  // One at a time, serially, the same again.
  for (int k = 0; k < x.cols(); ++k) {
    Eigen::VectorXd f(problem.NumObjectives()), g(problem.NumInequalityConstraints());
    problem.Evaluate(x.col(k), f, g);
    EXPECT_TRUE(f == f1.col(k) && g == g1.col(k)) << "candidate " << k;
  }
  EXPECT_GE(g1(0, 3), kDivergedViolation);  // set 1 diverges
  EXPECT_EQ(g1(0, 0), 0.0);                 // set 4 flies every maneuver
}

TEST(Maneuvers, AScenariosPayloadEventsAreTheSteppersOwn) {
  const AerialManipulatorParameters p = AerialManipulatorParameters::Seed();
  Scenario with = Maneuver(2);
  with.sensor_noise = {};
  Scenario without = with;
  without.payload_events.clear();
  const ClosedLoopSimulator a(p, {}, with, {}), b(p, {}, without, {});
  EXPECT_TRUE(LaneFlights::Supports(a));  // payload events fly in lanes too
  EXPECT_TRUE(LaneFlights::Supports(b));
  CascadedPidController pa(PidGains::Named("set4", 3), p, {}), pb(PidGains::Named("set4", 3), p, {});
  const SimulationResult scheduled_by_scenario = a.Run(pa, true);
  ClosedLoopStepper stepper(b, pb, true);
  stepper.SchedulePayloadChange(1.0, 0.1);
  stepper.RunToEnd();
  test_fixtures::ExpectSameResult(scheduled_by_scenario, stepper.Result());
  // And a Reset schedules them again.
  ClosedLoopStepper again(a, pa, true);
  again.RunToEnd();
  again.Reset();
  again.RunToEnd();
  test_fixtures::ExpectSameResult(scheduled_by_scenario, again.Result());
}

TEST(Maneuvers, OneRunAloneIsScoredByItsOwnGoalsUnderRealisations) {
  // Objectives(one run) is no whole block: the run's own goal values, not zeros.
  PidTuningOptions o;
  o.noise_realisations = 2;
  const PidTuningProblem problem(ManeuverCases(2, false), {}, o);
  const SimulationResult r = problem.Simulate(PidGains::Named("set5", 3).ToVector(), 0, false);
  const Eigen::VectorXd f = problem.Objectives(r);
  for (int i = 0; i < problem.NumObjectives(); ++i)
    EXPECT_EQ(f[i], GoalValue(problem.goals()[problem.objective_goals()[i]], r.metrics, problem.goal_context()));
  EXPECT_GT(f[0], 0.0);
}

TEST(Maneuvers, RefusesRealisationCountsOutsideTheLimitOrNotInWholeBlocks) {
  PidTuningOptions o;
  o.noise_realisations = 0;
  EXPECT_THROW(PidTuningProblem(ManeuverCases(1, false), {}, o), std::invalid_argument);
  o.noise_realisations = kMaxNoiseRealisations + 1;
  EXPECT_THROW(PidTuningProblem(ManeuverCases(1, false), {}, o), std::invalid_argument);
  o.noise_realisations = 3;  // 2 cases are no whole blocks of 3
  try {
    PidTuningProblem problem(ManeuverCases(1, false), {}, o);
    FAIL() << "accepted 2 cases in blocks of 3";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("tuning.noise_realisations"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace sera::tuning
