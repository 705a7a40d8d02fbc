// Finite differences against exact gradients (interior points and points on
// the bounds, where one-sided formulas take over), their evaluation counts,
// thread-count independence, and GradientProblem's exact path.
#include "sera/solvers/gradient_problem.h"

#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "sera/solvers/random_stream.h"
#include "sera/solvers/single_objective_problems.h"
#include "tests/solvers/single_objective_test_fixtures.h"

namespace sera::solvers {
namespace {

using fixtures::WithoutGradient;

Eigen::VectorXd ExactGradient(const GradientProblem& problem, const Eigen::VectorXd& x, Eigen::MatrixXd* jacobian) {
  Eigen::VectorXd gradient(problem.NumVariables());
  jacobian->resize(problem.NumInequalityConstraints(), problem.NumVariables());
  EXPECT_TRUE(problem.Gradient(x, gradient, *jacobian));
  return gradient;
}

double RelativeError(const Eigen::MatrixXd& approximate, const Eigen::MatrixXd& exact) {
  if (exact.size() == 0) return 0.0;
  return (approximate - exact).lpNorm<Eigen::Infinity>() / std::max(1.0, exact.lpNorm<Eigen::Infinity>());
}

TEST(CentralDifferences, AgreeWithExactGradientsOfTheFixtures) {
  for (const std::string& name : SingleObjectiveBenchmarkNames()) {
    const auto problem = MakeSingleObjectiveBenchmark(name);
    const WithoutGradient hidden(*problem);
    const Eigen::VectorXd lower = problem->LowerBounds(), upper = problem->UpperBounds();
    for (int trial = 0; trial < 5; ++trial) {
      RandomStream random(7, static_cast<std::uint64_t>(trial), 0);
      Eigen::VectorXd x(problem->NumVariables());
      for (int i = 0; i < x.size(); ++i) x[i] = lower[i] + (upper[i] - lower[i]) * (0.05 + 0.9 * random.Uniform01());
      Eigen::MatrixXd jacobian;
      const Eigen::VectorXd exact = ExactGradient(*problem, x, &jacobian);
      FiniteDifferenceOptions options;
      const GradientEvaluation central = CentralDifferences(hidden, x, options);
      ASSERT_TRUE(central.ok);
      EXPECT_LT(RelativeError(central.gradient, exact), 1e-8) << name;
      EXPECT_LT(RelativeError(central.jacobian, jacobian), 1e-8) << name;
      options.scheme = DifferenceScheme::kRichardson;
      options.relative_step = 1e-3;
      const GradientEvaluation richardson = CentralDifferences(hidden, x, options);
      EXPECT_LT(RelativeError(richardson.gradient, exact), 1e-9) << name;
      EXPECT_LT(RelativeError(richardson.jacobian, jacobian), 1e-9) << name;
      // Interior points: 2n (4n) stencil points plus the point itself.
      EXPECT_EQ(central.evaluations, 1 + StencilEvaluations(problem->NumVariables(), DifferenceScheme::kCentral));
      EXPECT_EQ(richardson.evaluations, 1 + 4 * problem->NumVariables());
      EXPECT_EQ(central.value.f[0], EvaluatePoint(*problem, x).f[0]);
    }
  }
}

TEST(CentralDifferences, UseOneSidedFormulasOnTheBounds) {
  // HS071's customary start (1, 5, 5, 1) lies on the bounds in every variable.
  const Hs071 hs071;
  const WithoutGradient hidden(hs071);
  const Eigen::VectorXd x = hs071.StartingPoint();
  Eigen::MatrixXd jacobian;
  const Eigen::VectorXd exact = ExactGradient(hs071, x, &jacobian);
  for (DifferenceScheme scheme : {DifferenceScheme::kCentral, DifferenceScheme::kRichardson}) {
    FiniteDifferenceOptions options;
    options.scheme = scheme;
    if (scheme == DifferenceScheme::kRichardson) options.relative_step = 1e-3;
    const GradientEvaluation d = CentralDifferences(hidden, x, options);
    ASSERT_TRUE(d.ok);
    EXPECT_LT(RelativeError(d.gradient, exact), 1e-8);
    EXPECT_LT(RelativeError(d.jacobian, jacobian), 1e-8);
  }
  // A box narrower than the step: h shrinks to fit, still second order.
  class Narrow final : public Problem {
   public:
    int NumObjectives() const override { return 1; }
    Eigen::VectorXd LowerBounds() const override { return Eigen::VectorXd::Constant(1, 1.0); }
    Eigen::VectorXd UpperBounds() const override { return Eigen::VectorXd::Constant(1, 1.0 + 1e-7); }
    bool Evaluate(ConstVectorRef x, VectorRef f, VectorRef) const override {
      f[0] = std::exp(3.0 * x[0]);
      return true;
    }
  } narrow;
  const GradientEvaluation d = CentralDifferences(narrow, Eigen::VectorXd::Constant(1, 1.0), {});
  ASSERT_TRUE(d.ok);
  EXPECT_NEAR(d.gradient[0], 3.0 * std::exp(3.0), 1e-6);
}

TEST(CentralDifferences, FixedVariablesGetZeroAndPointsOutsideAreRefused) {
  class Fixed final : public Problem {
   public:
    int NumObjectives() const override { return 1; }
    Eigen::VectorXd LowerBounds() const override { return Eigen::Vector2d(0.0, 2.0); }
    Eigen::VectorXd UpperBounds() const override { return Eigen::Vector2d(1.0, 2.0); }
    bool Evaluate(ConstVectorRef x, VectorRef f, VectorRef) const override {
      f[0] = x[0] * x[1];
      return true;
    }
  } fixed;
  const GradientEvaluation d = CentralDifferences(fixed, Eigen::Vector2d(0.5, 2.0), {});
  EXPECT_NEAR(d.gradient[0], 2.0, 1e-9);
  EXPECT_EQ(d.gradient[1], 0.0);
  EXPECT_EQ(d.evaluations, 3);
  try {
    CentralDifferences(fixed, Eigen::Vector2d(1.5, 2.0), {});
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("x[0] = 1.5 is outside its bounds [0, 1]"), std::string::npos) << e.what();
  }
  FiniteDifferenceOptions bad;
  bad.relative_step = 0.5;
  std::string why;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_NE(why.find("relative_step: expected a value in (0, 0.1], got 0.5"), std::string::npos) << why;
  EXPECT_THROW(CentralDifferences(fixed, Eigen::Vector2d(0.5, 2.0), bad), std::invalid_argument);
}

TEST(CentralDifferences, ResultDoesNotDependOnThreadCount) {
  const Rosenbrock rosenbrock(12);
  const WithoutGradient hidden(rosenbrock);
  const Eigen::VectorXd x = rosenbrock.StartingPoint();
  FiniteDifferenceOptions options;
  const GradientEvaluation one = CentralDifferences(hidden, x, options);
  options.num_threads = 2;
  const GradientEvaluation two = CentralDifferences(hidden, x, options);
  options.num_threads = 0;
  const GradientEvaluation all = CentralDifferences(hidden, x, options);
  EXPECT_EQ(one.gradient, two.gradient);  // bit-identical
  EXPECT_EQ(one.gradient, all.gradient);
}

TEST(CentralDifferences, KnownValueSavesAnEvaluationAndFailuresAreReported) {
  const Rosenbrock rosenbrock;
  const WithoutGradient hidden(rosenbrock);
  const Eigen::VectorXd x(Eigen::Vector2d(0.3, -0.2));
  const PointEvaluation known = EvaluatePoint(hidden, x);
  const GradientEvaluation d = CentralDifferences(hidden, x, {}, &known);
  EXPECT_EQ(d.evaluations, 4);
  EXPECT_EQ(d.gradient, CentralDifferences(hidden, x, {}).gradient);
  // A stencil point that fails makes the whole derivative unusable.
  class FailsRightOfZero final : public Problem {
   public:
    int NumObjectives() const override { return 1; }
    Eigen::VectorXd LowerBounds() const override { return Eigen::VectorXd::Constant(1, -1.0); }
    Eigen::VectorXd UpperBounds() const override { return Eigen::VectorXd::Constant(1, 1.0); }
    bool Evaluate(ConstVectorRef x, VectorRef f, VectorRef) const override {
      f[0] = x[0];
      return x[0] <= 0.0;
    }
  } fails;
  const GradientEvaluation failed = CentralDifferences(fails, Eigen::VectorXd::Zero(1), {});
  EXPECT_TRUE(failed.value.ok);
  EXPECT_FALSE(failed.ok);
  EXPECT_EQ(failed.failed_evaluations, 1);
}

TEST(EvaluateWithGradient, UsesExactGradientsOfAGradientProblem) {
  const Hs071 hs071;
  const Eigen::VectorXd x(Eigen::Vector4d(1.5, 4.0, 3.5, 1.5));
  const GradientEvaluation exact = EvaluateWithGradient(hs071, x, {});
  Eigen::MatrixXd jacobian;
  EXPECT_EQ(exact.gradient, ExactGradient(hs071, x, &jacobian));
  EXPECT_EQ(exact.jacobian, jacobian);
  EXPECT_EQ(exact.evaluations, 1);
  const WithoutGradient hidden(hs071);
  EXPECT_EQ(EvaluateWithGradient(hidden, x, {}).evaluations, 9);
}

}  // namespace
}  // namespace sera::solvers
