// The 27-gain tuning problem: objectives match a direct simulation, divergence
// becomes a constraint violation that grows with how early it happened.
#include "tuning/pid_tuning_problem.h"

#include <gtest/gtest.h>

namespace sera::tuning {
namespace {

using models::AerialManipulatorParameters;

PidTuningProblem MakeProblem(double duration_s, PidTuningOptions options = {}) {
  Scenario s = Scenario::Seed(3);
  s.duration_s = duration_s;
  const auto params = AerialManipulatorParameters::Seed();
  return PidTuningProblem(ClosedLoopSimulator(params, {}, s, {}), params, {}, std::move(options));
}

TEST(PidTuningProblem, SizesAndDefaultBoundsAreTable52) {
  const PidTuningProblem p = MakeProblem(2.0);
  EXPECT_EQ(p.NumVariables(), 27);
  EXPECT_EQ(p.NumObjectives(), 2);
  EXPECT_EQ(p.NumInequalityConstraints(), 1);
  EXPECT_EQ(p.LowerBounds(), Eigen::VectorXd::Zero(27));
  EXPECT_EQ(p.UpperBounds(), Eigen::VectorXd::Constant(27, 50.0));
}

TEST(PidTuningProblem, ObjectivesAreTheSimulationsG1AndG2) {
  const PidTuningProblem p = MakeProblem(6.0);
  const Eigen::VectorXd set4 = PidGains::Named("set4", 3).ToVector();
  Eigen::VectorXd f(2), g(1);
  ASSERT_TRUE(p.Evaluate(set4, f, g));
  const SimulationResult r = p.Simulate(set4);
  EXPECT_DOUBLE_EQ(f[0], r.metrics.g1);
  EXPECT_DOUBLE_EQ(f[1], r.metrics.g2);
  EXPECT_EQ(g[0], 0.0);
  EXPECT_EQ(p.diverged_evaluations(), 0);
}

TEST(PidTuningProblem, EarlierDivergenceIsAWorseViolation) {
  const PidTuningProblem p = MakeProblem(8.0);
  Eigen::VectorXd f(2), g_set1(1), g_wild(1);
  ASSERT_TRUE(p.Evaluate(PidGains::Named("set1", 3).ToVector(), f, g_set1));  // diverges at ~2.4 s
  Eigen::VectorXd wild = Eigen::VectorXd::Constant(27, 50.0);
  for (int i = 2; i < 27; i += 3) wild[i] = 0.0;  // no damping: diverges at once
  ASSERT_TRUE(p.Evaluate(wild, f, g_wild));
  EXPECT_GT(g_set1[0], 0.0);
  EXPECT_GT(g_wild[0], g_set1[0]);
  EXPECT_LE(g_wild[0], 1.0);
  EXPECT_EQ(p.diverged_evaluations(), 2);
}

TEST(PidTuningProblem, ThirdObjectiveIsLinkOneOvershoot) {
  PidTuningOptions options;
  options.objectives = ParseObjectives("g1,g2,overshoot1");
  const PidTuningProblem p = MakeProblem(6.0, options);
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
    MakeProblem(2.0, options);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("ki_y"), std::string::npos);
  }
}

}  // namespace
}  // namespace sera::tuning
