// The 27-gain tuning problem: objectives match a direct simulation, divergence
// becomes a constraint violation that grows with how early it happened and
// outranks every hard-goal violation, hard goals become constraints
// v - 1, robust tuning takes each goal's worst case over the plants.
#include "sera/tuning/pid_tuning_problem.h"

#include <gtest/gtest.h>

#include "sera/solvers/problem.h"

namespace sera::tuning {
namespace {

using models::AerialManipulatorParameters;

PidTuningProblem MakeProblemWith(double duration_s, PidTuningOptions options = {}) {
  Scenario s = Scenario::Seed(3);
  s.duration_s = duration_s;
  const auto params = AerialManipulatorParameters::Seed();
  return PidTuningProblem(ClosedLoopSimulator(params, {}, s, {}), params, {}, std::move(options));
}

TEST(PidTuningProblem, SizesAndDefaultBoundsAreTable52) {
  const PidTuningProblem p = MakeProblemWith(2.0);
  EXPECT_EQ(p.NumVariables(), 27);
  EXPECT_EQ(p.NumObjectives(), 2);
  EXPECT_EQ(p.NumInequalityConstraints(), 1);
  EXPECT_EQ(p.LowerBounds(), Eigen::VectorXd::Zero(27));
  EXPECT_EQ(p.UpperBounds(), Eigen::VectorXd::Constant(27, 50.0));
}

// That the objectives are G1 and G2 of the flight is checked against the
// seed's definitions written out independently in
// pid_tuning_problem_hardening_test.cc (ObjectivesAreG1AndG2OfTheRecordedFlight).

TEST(PidTuningProblem, AFlyingSetHasNoViolationAndIsNotCountedAsDiverged) {
  const PidTuningProblem p = MakeProblemWith(6.0);
  Eigen::VectorXd f(2), g(1);
  ASSERT_TRUE(p.Evaluate(PidGains::Named("set4", 3).ToVector(), f, g));
  EXPECT_GT(f[0], 0.0);
  EXPECT_GT(f[1], 0.0);
  EXPECT_EQ(g[0], 0.0);
  EXPECT_EQ(p.diverged_evaluations(), 0);
}

TEST(PidTuningProblem, EarlierDivergenceIsAWorseViolation) {
  const PidTuningProblem p = MakeProblemWith(8.0);
  Eigen::VectorXd f(2), g_set1(1), g_wild(1);
  ASSERT_TRUE(p.Evaluate(PidGains::Named("set1", 3).ToVector(), f, g_set1));  // diverges at ~2.4 s
  Eigen::VectorXd wild = Eigen::VectorXd::Constant(27, 50.0);
  for (int i = 2; i < 27; i += 3) wild[i] = 0.0;  // no damping: diverges at once
  ASSERT_TRUE(p.Evaluate(wild, f, g_wild));
  EXPECT_GT(g_set1[0], kDivergedViolation);
  EXPECT_GT(g_wild[0], g_set1[0]);
  EXPECT_LE(g_wild[0], 2.0 * kDivergedViolation);
  EXPECT_EQ(p.diverged_evaluations(), 2);
}

TEST(PidTuningProblem, ADivergedRunNeverScoresBest) {
  // Starting beyond the tilt limit, a run diverges before its first sample:
  // its partial G1 and G2 are 0, the best any run could score. Its
  // objectives must still be worse than those of a run that flies.
  Scenario tilted = Scenario::Seed(3);
  tilted.duration_s = 4.0;
  tilted.initial_q[3] = 70.0 * 3.14159265358979323846 / 180.0;
  SimulationOptions strict;
  strict.divergence.max_tilt_rad = 60.0 * 3.14159265358979323846 / 180.0;  // beyond it from the start
  const auto params = AerialManipulatorParameters::Seed();
  const PidTuningProblem at_once(ClosedLoopSimulator(params, {}, tilted, strict), params, {}, {});
  const Eigen::VectorXd set4 = PidGains::Named("set4", 3).ToVector();
  const SimulationResult none = at_once.Simulate(set4);
  ASSERT_EQ(none.status, SimulationStatus::kDiverged);
  ASSERT_EQ(none.metrics.g1, 0.0);
  ASSERT_EQ(none.metrics.g2, 0.0);
  Eigen::VectorXd f_none(2), f_set4(2), g(1);
  ASSERT_TRUE(at_once.Evaluate(set4, f_none, g));
  EXPECT_GT(g[0], kDivergedViolation);
  ASSERT_TRUE(MakeProblemWith(4.0).Evaluate(set4, f_set4, g));
  ASSERT_EQ(g[0], 0.0);
  EXPECT_GT(f_none[0], f_set4[0]);
  EXPECT_GT(f_none[1], f_set4[1]);
  EXPECT_GT(at_once.Objectives(none)[0], f_set4[0]);
}

PidTuningOptions HardGoals() {
  PidTuningOptions o;
  constexpr double kDeg = 3.14159265358979323846 / 180.0;
  o.goals = {{GoalType::kTracking, false, 1.0},
             {GoalType::kSmoothness, false, 1.0},
             {GoalType::kOvershoot, true, 2 * kDeg, 1},
             {GoalType::kMaxTilt, true, 30 * kDeg}};
  return o;
}

TEST(PidTuningProblem, HardGoalsAreConstraintsVMinusOne) {
  const PidTuningProblem p = MakeProblemWith(6.0, HardGoals());
  EXPECT_EQ(p.NumObjectives(), 2);
  EXPECT_EQ(p.NumInequalityConstraints(), 3);
  const Eigen::VectorXd set3 = PidGains::Named("set3", 3).ToVector();
  Eigen::VectorXd f(2), g(3);
  ASSERT_TRUE(p.Evaluate(set3, f, g));
  const Metrics m = p.Simulate(set3).metrics;
  constexpr double kDeg = 3.14159265358979323846 / 180.0;
  EXPECT_EQ(g[0], 0.0);
  EXPECT_NEAR(g[1], m.overshoot_deg[0] / 2.0 - 1.0, 1e-12);
  EXPECT_NEAR(g[2], m.max_tilt_rad / (30 * kDeg) - 1.0, 1e-12);
  const NormalisationScales s = NormalisationScales::Default(AerialManipulatorParameters::Seed());
  double tracking = 0.0;
  for (int i = 0; i < 9; ++i) tracking += m.squared_error_sum[i] / (s.error[i] * s.error[i]);
  EXPECT_NEAR(f[0], tracking / m.summed_samples, 1e-12 * f[0]);
}

TEST(PidTuningProblem, ViolationsRankAsNsga2Expects) {
  // Deb's ranking: feasible < small violation < large violation < any divergence.
  const PidTuningProblem p = MakeProblemWith(6.0, HardGoals());
  auto violation = [&](const Eigen::VectorXd& x) {
    Eigen::VectorXd f(2), g(3);
    p.Evaluate(x, f, g);
    return solvers::ConstraintViolation(g);
  };
  const double set4 = violation(PidGains::Named("set4", 3).ToVector());
  const double set1 = violation(PidGains::Named("set1", 3).ToVector());  // diverges
  Eigen::VectorXd wild = Eigen::VectorXd::Constant(27, 50.0);
  for (int i = 2; i < 27; i += 3) wild[i] = 0.0;
  EXPECT_LT(set4, kGoalViolationCap * 2);
  EXPECT_GT(set1, set4);
  EXPECT_GT(violation(wild), set1);  // earlier divergence: worse
}

TEST(PidTuningProblem, RobustGoalsTakeTheWorstPlant) {
  Scenario s = Scenario::Seed(3);
  s.duration_s = 5.0;
  const auto nominal = AerialManipulatorParameters::Seed();
  auto heavy = nominal;
  heavy.payload_kg = 0.3;  // unknown to the controller
  std::vector<PlantCase> plants = {{"empty", ClosedLoopSimulator(nominal, {}, s, {}), nominal},
                                   {"heavy", ClosedLoopSimulator(heavy, {}, s, {}), nominal}};
  PidTuningOptions options = HardGoals();
  options.scales = NormalisationScales::Default(nominal);  // one set of tolerances for all three
  const PidTuningProblem robust(plants, {}, options);
  const PidTuningProblem empty(ClosedLoopSimulator(nominal, {}, s, {}), nominal, {}, options);
  const PidTuningProblem loaded(ClosedLoopSimulator(heavy, {}, s, {}), nominal, {}, options);
  const Eigen::VectorXd set4 = PidGains::Named("set4", 3).ToVector();
  const GoalEvaluation r = robust.EvaluateGoals(set4), a = empty.EvaluateGoals(set4), b = loaded.EvaluateGoals(set4);
  ASSERT_EQ(r.runs.size(), 2u);
  for (int i = 0; i < r.goal_values.size(); ++i)
    EXPECT_EQ(r.goal_values[i], std::max(a.goal_values[i], b.goal_values[i])) << i;
  EXPECT_NE(a.goal_values[0], b.goal_values[0]);  // the payload matters
  // The batch over (gain set, plant) gives the same as one at a time, for any thread count.
  Eigen::MatrixXd x(27, 3);
  x << set4, PidGains::Named("set3", 3).ToVector(), PidGains::Named("set1", 3).ToVector();
  Eigen::MatrixXd f1, g1, f2, g2;
  std::vector<std::uint8_t> ok1, ok2;
  robust.EvaluateBatch(x, 1, &f1, &g1, &ok1);
  robust.EvaluateBatch(x, 2, &f2, &g2, &ok2);
  EXPECT_EQ(f1, f2);
  EXPECT_EQ(g1, g2);
  Eigen::VectorXd f(2), g(3);
  robust.Evaluate(set4, f, g);
  EXPECT_EQ(f, f1.col(0));
  EXPECT_EQ(g, g1.col(0));
}

TEST(PidTuningProblem, ThirdObjectiveIsLinkOneOvershoot) {
  PidTuningOptions options;
  options.objectives = ParseObjectives("g1,g2,overshoot1");
  const PidTuningProblem p = MakeProblemWith(6.0, options);
  Eigen::VectorXd f(3), g(1);
  const Eigen::VectorXd set3 = PidGains::Named("set3", 3).ToVector();
  ASSERT_TRUE(p.Evaluate(set3, f, g));
  EXPECT_DOUBLE_EQ(f[2], p.Simulate(set3).metrics.overshoot_deg[0]);
  EXPECT_THROW(ParseObjectives("g1"), std::invalid_argument);
}

TEST(PidTuningProblem, BadBoundsAreRejectedNamingTheGain) {
  PidTuningOptions options;
  options.lower_bounds = Eigen::VectorXd::Zero(27);
  options.upper_bounds = Eigen::VectorXd::Constant(27, 50.0);
  options.upper_bounds[4] = -1.0;
  try {
    MakeProblemWith(2.0, options);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("ki_y"), std::string::npos);
  }
}

}  // namespace
}  // namespace sera::tuning
