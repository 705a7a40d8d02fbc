// The ε sweep on a 2 s scenario: it stays inside its simulation budget and
// counts every simulation, its ε are spaced geometrically between the
// anchors, its front is non-dominated and made of real simulations, and a
// solver without constraints is reported, not thrown.
#include "sera/tuning/epsilon_sweep.h"

#include <cmath>
#include <iostream>
#include <numeric>
#include <string>

#include <gtest/gtest.h>

#include "sera/solvers/indicators.h"
#include "sera/tuning/pid_gains.h"
#include "tests/tuning/seed_tuning_problem.h"

namespace sera::tuning {
namespace {

using models::AerialManipulatorParameters;

using test_fixtures::MakeProblem;

TEST(RunEpsilonSweep, TracesAFrontWithinItsBudget) {
  const PidTuningProblem tuning = MakeProblem(2.0);
  EpsilonSweepOptions options;
  options.scales = ObjectiveScales::FromManualSet4(tuning);
  options.num_epsilons = 3;
  options.simulation_budget = 300;
  solvers::NloptOptions cobyla;
  cobyla.algorithm = "COBYLA";
  const EpsilonSweepResult r = RunEpsilonSweep(tuning, NloptSolverFactory(cobyla), options);
  ASSERT_EQ(r.points.size(), 5u) << r.note;
  EXPECT_TRUE(r.note.empty()) << r.note;
  EXPECT_EQ(r.points[0].role, "min_g1");
  EXPECT_EQ(r.points[1].role, "min_g2");
  // Every simulation counted: each solve's evaluations plus one re-simulation.
  std::int64_t counted = 0;
  for (const EpsilonSweepPoint& p : r.points) {
    std::cout << "  " << p.role << " " << p.epsilon_g2 << ": G1 " << p.g1 << ", G2 " << p.g2 << "; "
              << p.summary.BriefReport() << "\n";
    counted += p.summary.evaluations + (p.gains.size() ? 1 : 0);
    EXPECT_EQ(p.simulations_after, counted);
    // A tight ε may leave COBYLA without a feasible point in so few
    // simulations (a failure it reports); every solve returns its best point.
    EXPECT_EQ(p.gains.size(), 27) << p.role << ": " << p.summary.BriefReport();
    EXPECT_TRUE(p.flew) << p.role;
  }
  EXPECT_TRUE(r.points[0].summary.IsSolutionUsable()) << r.points[0].summary.BriefReport();
  EXPECT_TRUE(r.points[1].summary.IsSolutionUsable()) << r.points[1].summary.BriefReport();
  EXPECT_EQ(r.simulations, counted);
  EXPECT_LE(r.simulations, 300);
  EXPECT_GT(r.simulations, 250);  // COBYLA uses its share
  // The anchors bracket the front; ε loosest first, geometric in between.
  const double g2a = r.points[0].g2, g2b = r.points[1].g2;
  ASSERT_LT(g2b, g2a);
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(r.points[2 + k].epsilon_g2, g2b * std::pow(g2a / g2b, (3.0 - k) / 4.0), 1e-9 * g2a);
  }
  // Anchors improve on set 4 in their own objective (set 4: 1, 1 normalised).
  EXPECT_LT(r.points[0].g1, options.scales.g1);
  EXPECT_LT(r.points[1].g2, options.scales.g2);
  // The front: non-dominated, sorted by G1, each a real simulation of its gains.
  ASSERT_GE(r.front.cols(), 2);
  EXPECT_EQ(static_cast<int>(solvers::NonDominatedIndices(r.front).size()), r.front.cols());
  for (Eigen::Index j = 1; j < r.front.cols(); ++j) EXPECT_LT(r.front(0, j - 1), r.front(0, j));
  const SimulationResult check = tuning.Simulate(r.front_gains[0]);
  EXPECT_EQ(check.metrics.g1, r.front(0, 0));
  EXPECT_EQ(check.metrics.g2, r.front(1, 0));
  // Hypervolume against simulations never falls as points are added.
  const Eigen::Vector2d reference(10.0 * options.scales.g1, 10.0 * options.scales.g2);
  double previous = 0.0;
  for (std::size_t k = 1; k <= r.points.size(); ++k) {
    const double hv = solvers::Hypervolume(r.FrontAfter(k), reference);
    EXPECT_GE(hv, previous);
    previous = hv;
  }
  EXPECT_DOUBLE_EQ(previous, solvers::Hypervolume(r.front, reference));
}

TEST(RunEpsilonSweep, FrontHoldsOnlyPointsMeetingTheHardGoals) {
  // The seed's G1, G2 and a hard G1 bound no gain set meets (a thousandth of
  // set 4's G1 on a 1 s run, whose first second is the 2 m descent): every
  // solve flies, none may enter the front.
  Scenario s = Scenario::Seed(3);
  s.duration_s = 1.0;
  const auto params = AerialManipulatorParameters::Seed();
  const PidTuningProblem plain(ClosedLoopSimulator(params, {}, s, {}), params, {}, {});
  PidTuningOptions hard;
  const double g1_set4 = plain.Simulate(PidGains::Named("set4", 3).ToVector()).metrics.g1;
  hard.goals = {{GoalType::kG1, false, 1.0}, {GoalType::kG2, false, 1.0}, {GoalType::kG1, true, 1e-3 * g1_set4}};
  const PidTuningProblem tuning(ClosedLoopSimulator(params, {}, s, {}), params, {}, hard);
  EpsilonSweepOptions options;
  options.scales = ObjectiveScales::FromManualSet4(tuning);
  options.num_epsilons = 1;
  options.simulation_budget = 30;
  solvers::NloptOptions cobyla;
  cobyla.algorithm = "COBYLA";
  const EpsilonSweepResult r = RunEpsilonSweep(tuning, NloptSolverFactory(cobyla), options);
  ASSERT_GE(r.points.size(), 2u) << r.note;
  for (const EpsilonSweepPoint& p : r.points) {
    EXPECT_TRUE(p.flew) << p.role;
    EXPECT_FALSE(p.meets_hard_goals) << p.role << ": G1 " << p.g1;
    EXPECT_GT(p.g1, 1e-3 * g1_set4) << p.role;
  }
  EXPECT_EQ(r.front.cols(), 0);
  // The same sweep without the hard goal has a front.
  const EpsilonSweepResult free = RunEpsilonSweep(plain, NloptSolverFactory(cobyla), options);
  EXPECT_GT(free.front.cols(), 0) << free.note;
  for (const EpsilonSweepPoint& p : free.points) EXPECT_EQ(p.meets_hard_goals, p.flew) << p.role;
}

TEST(RunEpsilonSweep, SolverWithoutConstraintsIsReportedPerPoint) {
  const PidTuningProblem tuning = MakeProblem(1.0);
  EpsilonSweepOptions options;
  options.scales = ObjectiveScales::FromManualSet4(tuning);
  options.num_epsilons = 1;
  options.simulation_budget = 30;
  solvers::NloptOptions bobyqa;
  bobyqa.algorithm = "BOBYQA";
  const EpsilonSweepResult r = RunEpsilonSweep(tuning, NloptSolverFactory(bobyqa), options);
  ASSERT_EQ(r.points.size(), 3u) << r.note;
  EXPECT_EQ(r.points[2].summary.termination, solvers::TerminationType::kInvalidInput);
  EXPECT_NE(r.points[2].summary.message.find("does not support inequality constraints"), std::string::npos);
  EXPECT_TRUE(r.points[2].gains.size() == 0);
  EXPECT_LE(r.simulations, 30);
}

TEST(RunEpsilonSweep, BadOptionsAreRefusedNamingTheField) {
  const PidTuningProblem tuning = MakeProblem(1.0);
  EpsilonSweepOptions options;
  options.scales = {1.0, 1.0};
  options.simulation_budget = 5;
  try {
    RunEpsilonSweep(tuning, NloptSolverFactory({}), options);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("simulation_budget: expected at least 2 (num_epsilons + 2) = 12"),
              std::string::npos)
        << e.what();
  }
  options.simulation_budget = 100;
  options.num_epsilons = 0;
  EXPECT_THROW(RunEpsilonSweep(tuning, NloptSolverFactory({}), options), std::invalid_argument);
  options.num_epsilons = 2;
  options.initial_point = Eigen::VectorXd::Constant(27, -1.0);
  EXPECT_THROW(RunEpsilonSweep(tuning, NloptSolverFactory({}), options), std::invalid_argument);
}

TEST(RunEpsilonSweep, IpoptSweepsWithDifferencedGradients) {
  const PidTuningProblem tuning = MakeProblem(1.0);
  EpsilonSweepOptions options;
  options.scales = ObjectiveScales::FromManualSet4(tuning);
  options.num_epsilons = 1;
  options.simulation_budget = 3 * 300;
  solvers::IpoptOptions ipopt = TuningIpoptOptions();
  ipopt.finite_difference.num_threads = 2;
  const EpsilonSweepResult r = RunEpsilonSweep(tuning, IpoptSolverFactory(ipopt), options);
  ASSERT_EQ(r.points.size(), 3u) << r.note;
  EXPECT_LE(r.simulations, options.simulation_budget);
  for (const EpsilonSweepPoint& p : r.points) {
    EXPECT_TRUE(p.summary.IsSolutionUsable()) << p.role << ": " << p.summary.BriefReport();
    EXPECT_TRUE(p.flew) << p.role;
  }
  // The ε point respects its bound when Ipopt calls it feasible (within its
  // constraint tolerance on the normalised constraint).
  for (const EpsilonSweepPoint& p : r.points) std::cout << "  " << p.role << ": " << p.summary.BriefReport() << "\n";
  const solvers::Solution& best = r.points[2].summary.solutions[0];
  if (best.constraint_violation <= 1e-6) {
    EXPECT_LE(r.points[2].g2, r.points[2].epsilon_g2 + 1e-6 * options.scales.g2);
  } else {
    EXPECT_EQ(r.points[2].summary.termination, solvers::TerminationType::kMaxEvaluations);
  }
}

}  // namespace
}  // namespace sera::tuning
