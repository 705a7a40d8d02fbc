// ODE integrators: the embedded pairs' orders of convergence, error control
// meeting its tolerance on a stiff problem, ARKODE's ERKStep agreeing with our
// stepper, and the failure paths (too many steps, an exception from the
// right-hand side) reported as themselves.
#include <cmath>
#include <stdexcept>

#include <gtest/gtest.h>

#include "sera/solvers/arkode_erk_integrator.h"
#include "sera/solvers/cvode_integrator.h"
#include "sera/solvers/embedded_rk_integrator.h"
#include "sera/solvers/rk4_integrator.h"

namespace sera::solvers {
namespace {

// y1' = y1 cos t (y1 = exp(sin t)), y2' = y3, y3' = -y2 (y2 = cos t, y3 = -sin t).
class SmoothSystem final : public OdeSystem {
 public:
  int Dimension() const override { return 3; }
  bool Derivative(double t, const Eigen::VectorXd& x, Eigen::VectorXd& xd) override {
    xd[0] = x[0] * std::cos(t);
    xd[1] = x[2];
    xd[2] = -x[1];
    return true;
  }
  static Eigen::VectorXd Exact(double t) { return Eigen::Vector3d(std::exp(std::sin(t)), std::cos(t), -std::sin(t)); }
};

// Prothero–Robinson: y' = -lambda (y - sin t) + cos t, y = sin t; stiff for
// lambda = 1e3 (an explicit step must stay below ~3/lambda to be stable).
class ProtheroRobinson final : public OdeSystem {
 public:
  explicit ProtheroRobinson(double lambda) : lambda_(lambda) {}
  int Dimension() const override { return 1; }
  bool Derivative(double t, const Eigen::VectorXd& x, Eigen::VectorXd& xd) override {
    xd[0] = -lambda_ * (x[0] - std::sin(t)) + std::cos(t);
    return true;
  }

 private:
  double lambda_;
};

class ThrowingSystem final : public OdeSystem {
 public:
  int Dimension() const override { return 1; }
  bool Derivative(double t, const Eigen::VectorXd&, Eigen::VectorXd& xd) override {
    if (t > 0.5) throw std::runtime_error("model exploded at t > 0.5");
    xd[0] = 1.0;
    return true;
  }
};

double FixedStepError(EmbeddedRkMethod method, int steps) {
  SmoothSystem system;
  EmbeddedRkIntegrator rk({.method = method, .fixed_steps_per_interval = steps});
  Eigen::VectorXd x = SmoothSystem::Exact(0.0);
  EXPECT_EQ(rk.Integrate(system, 0.0, 2.0, x), IntegrationStatus::kSuccess);
  return (x - SmoothSystem::Exact(2.0)).cwiseAbs().maxCoeff();
}

TEST(EmbeddedRkIntegrator, OrdersOfConvergenceAreFiveAndThree) {
  // Halving h divides the global error by 2^p.
  const double dp_order = std::log2(FixedStepError(EmbeddedRkMethod::kDormandPrince54, 20) /
                                    FixedStepError(EmbeddedRkMethod::kDormandPrince54, 40));
  const double bs_order = std::log2(FixedStepError(EmbeddedRkMethod::kBogackiShampine32, 40) /
                                    FixedStepError(EmbeddedRkMethod::kBogackiShampine32, 80));
  EXPECT_NEAR(dp_order, 5.0, 0.25);
  EXPECT_NEAR(bs_order, 3.0, 0.25);
}

TEST(EmbeddedRkIntegrator, OneStepOnASmoothIntervalAndEvaluationCounts) {
  SmoothSystem system;
  EmbeddedRkIntegrator dp({.relative_tolerance = 1e-6, .absolute_tolerance = 1e-8});
  Eigen::VectorXd x = SmoothSystem::Exact(0.0);
  ASSERT_EQ(dp.Integrate(system, 0.0, 0.02, x), IntegrationStatus::kSuccess);
  EXPECT_EQ(dp.accepted_steps(), 1);
  EXPECT_EQ(dp.rejected_steps(), 0);
  EXPECT_EQ(dp.derivative_evaluations(), 7);  // f(t0) and six more stages
  EXPECT_LT((x - SmoothSystem::Exact(0.02)).cwiseAbs().maxCoeff(), 1e-10);
}

TEST(EmbeddedRkIntegrator, ErrorControlMeetsItsToleranceOnAStiffProblem) {
  ProtheroRobinson system(1e3);
  double previous_error = 1.0;
  for (double tol : {1e-4, 1e-6, 1e-8}) {
    EmbeddedRkIntegrator dp({.relative_tolerance = tol, .absolute_tolerance = tol});
    Eigen::VectorXd x = Eigen::VectorXd::Zero(1);
    double worst = 0.0;
    for (int k = 0; k < 50; ++k) {  // 50 intervals of 0.02 s, as the closed loop
      ASSERT_EQ(dp.Integrate(system, 0.02 * k, 0.02 * (k + 1), x), IntegrationStatus::kSuccess);
      worst = std::max(worst, std::abs(x[0] - std::sin(0.02 * (k + 1))));
    }
    EXPECT_LT(worst, 10.0 * tol) << "tol " << tol;
    EXPECT_LT(worst, previous_error);
    previous_error = worst;
    // Stability limits the step: many steps per interval, some rejected.
    EXPECT_GT(dp.accepted_steps(), 50 * 4);
  }
}

TEST(EmbeddedRkIntegrator, TooManyStepsIsASolverFailureWithAMessage) {
  ProtheroRobinson system(1e4);
  EmbeddedRkIntegrator dp({.max_steps_per_interval = 5});
  Eigen::VectorXd x = Eigen::VectorXd::Zero(1);
  EXPECT_EQ(dp.Integrate(system, 0.0, 0.02, x), IntegrationStatus::kSolverFailed);
  EXPECT_NE(dp.last_error().find("5 steps taken"), std::string::npos) << dp.last_error();
}

TEST(EmbeddedRkIntegrator, InvalidOptionsAreRejected) {
  EXPECT_THROW(EmbeddedRkIntegrator({.relative_tolerance = 0.0}), std::invalid_argument);
  EXPECT_THROW(EmbeddedRkIntegrator({.max_steps_per_interval = 0}), std::invalid_argument);
  EXPECT_THROW(EmbeddedRkIntegrator({.fixed_steps_per_interval = -1}), std::invalid_argument);
}

TEST(ArkodeErkIntegrator, AgreesWithOurStepperAndTheExactSolution) {
  for (double tol : {1e-6, 1e-9}) {
    SmoothSystem system;
    ArkodeErkIntegrator erk({.relative_tolerance = tol, .absolute_tolerance = tol});
    EmbeddedRkIntegrator dp({.relative_tolerance = tol, .absolute_tolerance = tol});
    Eigen::VectorXd a = SmoothSystem::Exact(0.0), b = a;
    for (int k = 0; k < 100; ++k) {
      ASSERT_EQ(erk.Integrate(system, 0.02 * k, 0.02 * (k + 1), a), IntegrationStatus::kSuccess);
      ASSERT_EQ(dp.Integrate(system, 0.02 * k, 0.02 * (k + 1), b), IntegrationStatus::kSuccess);
    }
    EXPECT_LT((a - SmoothSystem::Exact(2.0)).cwiseAbs().maxCoeff(), 100 * tol);
    EXPECT_LT((b - SmoothSystem::Exact(2.0)).cwiseAbs().maxCoeff(), 100 * tol);
  }
  ProtheroRobinson stiff(1e3);
  ArkodeErkIntegrator erk({.relative_tolerance = 1e-8, .absolute_tolerance = 1e-8});
  Eigen::VectorXd x = Eigen::VectorXd::Zero(1);
  for (int k = 0; k < 50; ++k) ASSERT_EQ(erk.Integrate(stiff, 0.02 * k, 0.02 * (k + 1), x), IntegrationStatus::kSuccess);
  EXPECT_LT(std::abs(x[0] - std::sin(1.0)), 1e-7);
}

TEST(ArkodeErkIntegrator, FailurePathsKeepTheirMessageAndException) {
  ProtheroRobinson stiff(1e5);
  ArkodeErkIntegrator few({.max_steps_per_interval = 3});
  Eigen::VectorXd x = Eigen::VectorXd::Zero(1);
  EXPECT_EQ(few.Integrate(stiff, 0.0, 0.02, x), IntegrationStatus::kSolverFailed);
  EXPECT_NE(few.last_error().find("mxstep"), std::string::npos) << few.last_error();
  ThrowingSystem throwing;
  ArkodeErkIntegrator erk;
  x.setZero();
  try {
    erk.Integrate(throwing, 0.0, 1.0, x);
    FAIL() << "expected the system's exception";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "model exploded at t > 0.5");
  }
}

TEST(CvodeIntegrator, FailurePathsKeepTheirMessageAndException) {
  ProtheroRobinson stiff(1e5);
  CvodeIntegrator few({.method = CvodeMethod::kAdams, .max_steps_per_interval = 3});
  Eigen::VectorXd x = Eigen::VectorXd::Zero(1);
  EXPECT_EQ(few.Integrate(stiff, 0.0, 0.02, x), IntegrationStatus::kSolverFailed);
  EXPECT_NE(few.last_error().find("mxstep"), std::string::npos) << few.last_error();
  ThrowingSystem throwing;
  CvodeIntegrator cvode;
  x.setZero();
  try {
    cvode.Integrate(throwing, 0.0, 1.0, x);
    FAIL() << "expected the system's exception";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "model exploded at t > 0.5");
  }
}

TEST(Rk4Integrator, OrderOfConvergenceIsFour) {
  auto error = [](int steps) {
    SmoothSystem system;
    Rk4Integrator rk4({.steps_per_interval = steps});
    Eigen::VectorXd x = SmoothSystem::Exact(0.0);
    EXPECT_EQ(rk4.Integrate(system, 0.0, 2.0, x), IntegrationStatus::kSuccess);
    return (x - SmoothSystem::Exact(2.0)).cwiseAbs().maxCoeff();
  };
  EXPECT_NEAR(std::log2(error(20) / error(40)), 4.0, 0.25);
}

}  // namespace
}  // namespace sera::solvers
