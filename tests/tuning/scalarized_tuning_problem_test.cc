// The scalarised tuning problems evaluate as their definitions say (set 4
// normalises to 1, divergence scores the penalty, the ε constraint is
// (G2 - ε) / s2), reject bad options naming the field, and their central-
// difference gradient agrees with Richardson extrapolation. A few-second
// scenario keeps every simulation short.
#include "sera/tuning/scalarized_tuning_problem.h"

#include <cmath>
#include <iostream>
#include <limits>
#include <string>

#include <gtest/gtest.h>

#include "sera/solvers/gradient_problem.h"
#include "sera/solvers/nlopt_solver.h"
#include "sera/tuning/pid_gains.h"
#include "tests/tuning/seed_tuning_problem.h"

namespace sera::tuning {
namespace {

using models::AerialManipulatorParameters;

using test_fixtures::MakeProblem;

Eigen::VectorXd Set(const char* name) { return PidGains::Named(name, 3).ToVector(); }

// The seed's soft G1 and G2 plus one hard goal G1 <= g1_limit: its value
// v = G1 / g1_limit is known from a plain simulation, without the code under test.
PidTuningProblem MakeHardGoalProblem(double duration_s, double g1_limit) {
  Scenario s = Scenario::Seed(3);
  s.duration_s = duration_s;
  const auto params = AerialManipulatorParameters::Seed();
  PidTuningOptions options;
  options.goals = {{GoalType::kG1, false, 1.0}, {GoalType::kG2, false, 1.0}, {GoalType::kG1, true, g1_limit}};
  return PidTuningProblem(ClosedLoopSimulator(params, {}, s, {}), params, {}, options);
}

TEST(ObjectiveScales, AreManualSet4sObjectives) {
  const PidTuningProblem tuning = MakeProblem(3.0);
  const ObjectiveScales scales = ObjectiveScales::FromManualSet4(tuning);
  const SimulationResult set4 = tuning.Simulate(Set("set4"));
  EXPECT_EQ(scales.g1, set4.metrics.g1);
  EXPECT_EQ(scales.g2, set4.metrics.g2);
  EXPECT_GT(scales.g1, 0.0);
  EXPECT_GT(scales.g2, 0.0);
  // Set 1 diverges at about 2.4 s: no scale from it on a 3 s run.
  try {
    ObjectiveScales::FromGains(tuning, Set("set1"));
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("diverge"), std::string::npos) << e.what();
  }
}

TEST(WeightedSumTuningProblem, EvaluatesItsDefinition) {
  const PidTuningProblem tuning = MakeProblem(3.0);
  WeightedSumTuningOptions options;
  options.scales = ObjectiveScales::FromManualSet4(tuning);
  options.weight_g1 = 0.7;
  options.weight_g2 = 0.3;
  const WeightedSumTuningProblem problem(tuning, options);
  EXPECT_EQ(problem.NumVariables(), 27);
  EXPECT_EQ(problem.NumObjectives(), 1);
  EXPECT_EQ(problem.NumInequalityConstraints(), 0);
  EXPECT_EQ(problem.LowerBounds(), tuning.LowerBounds());
  Eigen::VectorXd f(1), g(0);
  // Set 4 is the normalisation point: F = w1 + w2.
  ASSERT_TRUE(problem.Evaluate(Set("set4"), f, g));
  EXPECT_NEAR(f[0], 1.0, 1e-12);
  // Set 3 against a direct simulation.
  const SimulationResult set3 = tuning.Simulate(Set("set3"));
  ASSERT_EQ(set3.status, SimulationStatus::kCompleted);
  ASSERT_TRUE(problem.Evaluate(Set("set3"), f, g));
  EXPECT_DOUBLE_EQ(f[0], 0.7 * set3.metrics.g1 / options.scales.g1 + 0.3 * set3.metrics.g2 / options.scales.g2);
  EXPECT_NE(f[0], 1.0);
}

TEST(WeightedSumTuningProblem, DivergenceScoresThePenaltyAndEarlierIsWorse) {
  const PidTuningProblem tuning = MakeProblem(3.0);
  WeightedSumTuningOptions options;
  options.scales = ObjectiveScales::FromManualSet4(tuning);
  options.divergence_penalty = 7.0;
  const WeightedSumTuningProblem problem(tuning, options);
  Eigen::VectorXd f(1), g(0), tuning_f(2), tuning_g(1);
  ASSERT_TRUE(problem.Evaluate(Set("set1"), f, g));  // diverges at about 2.4 s
  ASSERT_TRUE(tuning.Evaluate(Set("set1"), tuning_f, tuning_g));
  ASSERT_GT(tuning_g[0], 0.0);
  // The tuning problem's g_0 = kDivergedViolation (1 + fraction not completed).
  const double fraction = tuning_g[0] / kDivergedViolation - 1.0;
  EXPECT_NEAR(fraction, 0.2, 0.02);  // 3 s run, diverged at about 2.4 s
  EXPECT_NEAR(f[0], 7.0 * (1.0 + fraction), 1e-9);
  Eigen::VectorXd wild = Eigen::VectorXd::Constant(27, 50.0);
  for (int i = 2; i < 27; i += 3) wild[i] = 0.0;  // no damping: diverges at once
  Eigen::VectorXd f_wild(1);
  ASSERT_TRUE(problem.Evaluate(wild, f_wild, g));
  EXPECT_GT(f_wild[0], f[0]);
  EXPECT_LE(f_wild[0], 14.0);
}

TEST(EpsilonConstraintTuningProblem, EvaluatesItsDefinition) {
  const PidTuningProblem tuning = MakeProblem(3.0);
  EpsilonConstraintTuningOptions options;
  options.scales = ObjectiveScales::FromManualSet4(tuning);
  options.epsilon_g2 = 0.5 * options.scales.g2;
  const EpsilonConstraintTuningProblem problem(tuning, options);
  EXPECT_EQ(problem.NumObjectives(), 1);
  EXPECT_EQ(problem.NumInequalityConstraints(), 2);
  Eigen::VectorXd f(1), g(2);
  ASSERT_TRUE(problem.Evaluate(Set("set4"), f, g));
  EXPECT_NEAR(f[0], 1.0, 1e-12);
  EXPECT_NEAR(g[0], 0.5, 1e-12);  // (G2 - G2/2) / G2: set 4 violates half its own rate
  EXPECT_EQ(g[1], 0.0);           // it flies
  const SimulationResult set3 = tuning.Simulate(Set("set3"));
  ASSERT_TRUE(problem.Evaluate(Set("set3"), f, g));
  EXPECT_DOUBLE_EQ(f[0], set3.metrics.g1 / options.scales.g1);
  EXPECT_DOUBLE_EQ(g[0], (set3.metrics.g2 - options.epsilon_g2) / options.scales.g2);
  // Diverged: the penalty, and the divergence constraint violated by the
  // fraction of the run not completed.
  Eigen::VectorXd tuning_f(2), tuning_g(1);
  ASSERT_TRUE(tuning.Evaluate(Set("set1"), tuning_f, tuning_g));
  ASSERT_TRUE(problem.Evaluate(Set("set1"), f, g));
  EXPECT_NEAR(g[1], tuning_g[0] / kDivergedViolation - 1.0, 1e-9);
  EXPECT_GT(g[1], 0.0);
  EXPECT_DOUBLE_EQ(f[0], options.divergence_penalty * (1.0 + g[1]));
}

TEST(WeightedSumTuningProblem, PenalisesEachHardGoalItMisses) {
  const double g1_set4 = MakeProblem(3.0).Simulate(Set("set4")).metrics.g1;
  // Hard G1 <= G1(set 4) / 2: set 4 scores v = 2, one unit of violation.
  const PidTuningProblem missed = MakeHardGoalProblem(3.0, 0.5 * g1_set4);
  WeightedSumTuningOptions options;
  options.scales = ObjectiveScales::FromManualSet4(missed);
  ASSERT_EQ(options.scales.g1, g1_set4);
  Eigen::VectorXd f(1), g(0);
  ASSERT_TRUE(WeightedSumTuningProblem(missed, options).Evaluate(Set("set4"), f, g));
  EXPECT_NEAR(f[0], 1.0 + 10.0 * 1.0, 1e-12);  // w.G/s = 1, penalty 10 x (2 - 1)
  options.hard_goal_penalty = 3.0;
  ASSERT_TRUE(WeightedSumTuningProblem(missed, options).Evaluate(Set("set4"), f, g));
  EXPECT_NEAR(f[0], 1.0 + 3.0, 1e-12);
  options.hard_goal_penalty = 0.0;  // ignored
  ASSERT_TRUE(WeightedSumTuningProblem(missed, options).Evaluate(Set("set4"), f, g));
  EXPECT_NEAR(f[0], 1.0, 1e-12);
  // Hard G1 <= 2 G1(set 4): met (v = 1/2), no penalty.
  const PidTuningProblem met = MakeHardGoalProblem(3.0, 2.0 * g1_set4);
  options.hard_goal_penalty = 10.0;
  ASSERT_TRUE(WeightedSumTuningProblem(met, options).Evaluate(Set("set4"), f, g));
  EXPECT_NEAR(f[0], 1.0, 1e-12);
  // Diverged (set 1 at about 2.4 s): above any flying set's penalty, every
  // hard goal counted at the cap.
  Eigen::VectorXd tuning_f(2), tuning_g(2);
  ASSERT_TRUE(met.Evaluate(Set("set1"), tuning_f, tuning_g));
  const double fraction = tuning_g[0] / kDivergedViolation - 1.0;
  ASSERT_GT(fraction, 0.0);
  ASSERT_TRUE(WeightedSumTuningProblem(met, options).Evaluate(Set("set1"), f, g));
  EXPECT_NEAR(f[0], 10.0 * (1.0 + fraction) + 10.0 * kGoalViolationCap, 1e-9);
  options.hard_goal_penalty = -1.0;
  try {
    WeightedSumTuningProblem(met, options);
    FAIL() << "a negative hard_goal_penalty was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("hard_goal_penalty: expected a finite value >= 0"), std::string::npos)
        << e.what();
  }
}

TEST(EpsilonConstraintTuningProblem, EachHardGoalIsAConstraint) {
  const double g1_set4 = MakeProblem(3.0).Simulate(Set("set4")).metrics.g1;
  const PidTuningProblem missed = MakeHardGoalProblem(3.0, 0.5 * g1_set4);
  const PidTuningProblem met = MakeHardGoalProblem(3.0, 2.0 * g1_set4);
  EpsilonConstraintTuningOptions options;
  options.scales = ObjectiveScales::FromManualSet4(missed);
  options.epsilon_g2 = 2.0 * options.scales.g2;
  const EpsilonConstraintTuningProblem on_missed(missed, options), on_met(met, options);
  ASSERT_EQ(on_missed.NumInequalityConstraints(), 3);
  Eigen::VectorXd f(1), g(3);
  ASSERT_TRUE(on_missed.Evaluate(Set("set4"), f, g));
  EXPECT_NEAR(f[0], 1.0, 1e-12);
  EXPECT_NEAR(g[0], -1.0, 1e-12);  // (G2 - 2 G2) / G2
  EXPECT_EQ(g[1], 0.0);
  EXPECT_NEAR(g[2], 1.0, 1e-12);   // v - 1 = 2 - 1: violated
  ASSERT_TRUE(on_met.Evaluate(Set("set4"), f, g));
  EXPECT_NEAR(g[2], -0.5, 1e-12);  // 1/2 - 1: met
  ASSERT_TRUE(on_met.Evaluate(Set("set1"), f, g));  // diverges: the goal counts as failed
  EXPECT_GT(g[1], 0.0);
  EXPECT_EQ(g[2], kGoalViolationCap);
  // Without hard goals the problem keeps its two constraints.
  EXPECT_EQ(EpsilonConstraintTuningProblem(MakeProblem(3.0), options).NumInequalityConstraints(), 2);
}

TEST(ScalarizedTuningProblems, RejectBadOptionsNamingTheField) {
  const PidTuningProblem tuning = MakeProblem(1.0);
  auto message = [](auto make) {
    try {
      make();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no exception");
  };
  WeightedSumTuningOptions ws;
  EXPECT_NE(message([&] { WeightedSumTuningProblem(tuning, ws); }).find("scales.g1: expected a finite value > 0"),
            std::string::npos);
  ws.scales = {1.0, 1.0};
  ws.weight_g2 = -1.0;
  EXPECT_NE(message([&] { WeightedSumTuningProblem(tuning, ws); }).find("weight_g2: expected a finite value >= 0, got -1"),
            std::string::npos);
  ws.weight_g2 = 0.0;
  ws.weight_g1 = 0.0;
  EXPECT_NE(message([&] { WeightedSumTuningProblem(tuning, ws); }).find("positive sum"), std::string::npos);
  ws.weight_g1 = 1.0;
  ws.divergence_penalty = 0.0;
  EXPECT_NE(message([&] { WeightedSumTuningProblem(tuning, ws); }).find("divergence_penalty"), std::string::npos);
  EpsilonConstraintTuningOptions ec;
  ec.scales = {1.0, 1.0};
  ec.epsilon_g2 = std::numeric_limits<double>::infinity();
  EXPECT_NE(message([&] { EpsilonConstraintTuningProblem(tuning, ec); }).find("epsilon_g2: expected a finite value > 0"),
            std::string::npos);
}

TEST(WeightedSumTuningProblem, CentralDifferencesAgreeWithRichardsonExtrapolation) {
  // The closed loop is a simulation through a non-templated controller and
  // integrator, so its gradient comes from central differences. Check them
  // against Richardson's extrapolation (error O(h^4)) at set 4, where the
  // integral gains sit on their lower bound (one-sided formulas there).
  const PidTuningProblem tuning = MakeProblem(2.0);
  WeightedSumTuningOptions options;
  options.scales = ObjectiveScales::FromManualSet4(tuning);
  const WeightedSumTuningProblem problem(tuning, options);
  solvers::FiniteDifferenceOptions central;
  central.num_threads = 2;
  solvers::FiniteDifferenceOptions richardson = central;
  richardson.scheme = solvers::DifferenceScheme::kRichardson;
  richardson.relative_step = 1e-3;
  const Eigen::VectorXd x = Set("set4");
  const solvers::GradientEvaluation d = solvers::CentralDifferences(problem, x, central);
  const solvers::GradientEvaluation r = solvers::CentralDifferences(problem, x, richardson);
  ASSERT_TRUE(d.ok && r.ok);
  EXPECT_EQ(d.evaluations, 1 + 2 * 27);
  const double scale = r.gradient.lpNorm<Eigen::Infinity>();
  ASSERT_GT(scale, 0.0);
  const double error = (d.gradient - r.gradient).lpNorm<Eigen::Infinity>() / scale;
  std::cout << "  |central - richardson| / |richardson| = " << error << ", |grad| = " << scale << "\n";
  EXPECT_LT(error, 1e-5);
  // And the same result on one thread.
  central.num_threads = 1;
  EXPECT_EQ(solvers::CentralDifferences(problem, x, central).gradient, d.gradient);
}

TEST(WeightedSumTuningProblem, BobyqaImprovesOnSet4WithinItsSimulationBudget) {
  const PidTuningProblem tuning = MakeProblem(2.0);
  WeightedSumTuningOptions options;
  options.scales = ObjectiveScales::FromManualSet4(tuning);
  const WeightedSumTuningProblem problem(tuning, options);
  solvers::NloptOptions bobyqa;
  bobyqa.algorithm = "BOBYQA";
  bobyqa.initial_point = Set("set4");
  bobyqa.max_evaluations = 80;
  const solvers::Summary s = solvers::NloptSolver(bobyqa).Solve(problem);
  ASSERT_TRUE(s.IsSolutionUsable()) << s.BriefReport();
  EXPECT_EQ(s.termination, solvers::TerminationType::kMaxEvaluations) << s.BriefReport();
  EXPECT_EQ(s.evaluations, 80);
  EXPECT_LT(s.solutions[0].f[0], 0.99) << s.BriefReport();  // set 4 scores 1
  EXPECT_EQ(s.history.front().best_objective, 1.0);
}

}  // namespace
}  // namespace sera::tuning
