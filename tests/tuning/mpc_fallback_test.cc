// The MPC's zero-order-hold discretisation against an independent derivation
// (the affine ODE integrated by fine RK4 steps; the nonlinear flow to third
// order), and its fallback when a QP cannot be solved: the previous input is
// held, the sample counted, and the next good sample flies on.
#include <cmath>
#include <functional>
#include <limits>

#include <gtest/gtest.h>

#include "sera/tuning/linearized_model.h"
#include "sera/tuning/mpc_controller.h"

namespace sera::tuning {
namespace {

using models::AerialManipulatorParameters;

// x(dt) of x' = f(x) from x0 by `steps` classical RK4 steps.
Eigen::VectorXd Rk4(const std::function<Eigen::VectorXd(const Eigen::VectorXd&)>& f, Eigen::VectorXd x,
                    double dt, int steps) {
  const double h = dt / steps;
  for (int k = 0; k < steps; ++k) {
    const Eigen::VectorXd k1 = f(x), k2 = f(x + 0.5 * h * k1), k3 = f(x + 0.5 * h * k2), k4 = f(x + h * k3);
    x += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  }
  return x;
}

struct Point {
  Eigen::VectorXd x0 = Eigen::VectorXd(18), u0 = Eigen::VectorXd(7);
  Point() {
    // Tilted, moving, arm bent: every coupling of the model is active.
    x0 << 0.1, -0.2, 1.0, 0.2, -0.1, 0.3, -0.5, 0.7, 0.4, 0.3, 0.1, -0.2, 0.5, -0.4, 0.2, 1.0, -1.0, 0.5;
    u0 << 5.0, 6.0, 5.5, 6.5, 0.1, -0.05, 0.02;
  }
};

TEST(MpcDiscretisation, ZeroOrderHoldMatchesTheAffineOdeIntegrated) {
  const LinearizedModel model(AerialManipulatorParameters::Seed());
  const Point p;
  const double dt = 0.02;
  const ContinuousLinearization lin = model.Linearize(p.x0, p.u0);
  const DiscreteAffineModel d = model.Discretise(p.x0, p.u0, dt);
  const Eigen::VectorXd drift = lin.f0 - lin.a * p.x0 - lin.b * p.u0;
  // Away from the linearisation point, with another held input.
  Eigen::VectorXd x = p.x0, u = p.u0;
  x[0] += 0.3;
  x[4] += 0.05;
  x[12] -= 0.2;
  u[1] += 0.7;
  u[6] -= 0.01;
  const auto affine = [&](const Eigen::VectorXd& s) -> Eigen::VectorXd { return lin.a * s + lin.b * u + drift; };
  const Eigen::VectorXd integrated = Rk4(affine, x, dt, 2000);
  const Eigen::VectorXd predicted = d.a * x + d.b * u + d.c;
  EXPECT_LT((predicted - integrated).norm(), 1e-10 * (1.0 + integrated.norm()));
  // A: the state's own flow (u = 0 and no drift), column by column.
  for (int j = 0; j < 18; ++j) {
    const Eigen::VectorXd e = Eigen::VectorXd::Unit(18, j);
    const Eigen::VectorXd column =
        Rk4([&](const Eigen::VectorXd& s) -> Eigen::VectorXd { return lin.a * s; }, e, dt, 200);
    EXPECT_LT((d.a.col(j) - column).norm(), 1e-10) << "A column " << j;
  }
}

TEST(MpcDiscretisation, OneStepFollowsTheNonlinearFlowToThirdOrder) {
  // The exact ZOH of the linearisation keeps the flow's second-order term
  // (1/2 A f0 dt^2), so its one-step error is O(dt^3): halving dt divides it
  // by about 8, where Euler's x0 + f0 dt, O(dt^2), divides by about 4.
  const LinearizedModel model(AerialManipulatorParameters::Seed());
  const Point p;
  const auto nonlinear = [&](const Eigen::VectorXd& s) -> Eigen::VectorXd { return model.Derivative(s, p.u0); };
  double previous_error = 0.0, previous_euler = 0.0;
  for (const double dt : {0.02, 0.01, 0.005}) {
    const DiscreteAffineModel d = model.Discretise(p.x0, p.u0, dt);
    const Eigen::VectorXd exact = Rk4(nonlinear, p.x0, dt, 400);
    const double error = (d.a * p.x0 + d.b * p.u0 + d.c - exact).norm();
    const double euler = (p.x0 + dt * model.Derivative(p.x0, p.u0) - exact).norm();
    if (previous_error > 0.0) {
      EXPECT_NEAR(previous_error / error, 8.0, 1.0) << dt;
      EXPECT_NEAR(previous_euler / euler, 4.0, 0.6) << dt;
    }
    previous_error = error;
    previous_euler = euler;
  }
}

Scenario LevelHover() {
  Scenario s = Scenario::Seed(3);
  s.duration_s = 1.0;
  s.initial_q.setZero();
  s.initial_q[2] = 1.0;
  s.initial_q.tail(3) = s.joint_reference_rad;
  s.initial_qd.setZero();
  s.position_reference[0] = {0.0, 0.0, 0.0, 0.0};
  s.position_reference[1] = {0.0, 0.0, 0.0, 0.0};
  s.position_reference[2] = {1.0, 0.0, 0.0, 0.0};
  return s;
}

TEST(MpcFallback, AFailedSolveHoldsThePreviousInputAndIsCounted) {
  const auto params = AerialManipulatorParameters::Seed();
  const Scenario s = LevelHover();
  MpcController mpc(params, s, std::nullopt, models::AllocationMode::kPriority, {});
  const double ts = s.sample_time_s;
  const Eigen::VectorXd qd = Eigen::VectorXd::Zero(9);
  Eigen::VectorXd q = s.initial_q;
  q[0] = 0.05;  // a little off, so the first solve moves the input
  const ReferenceSample r0 = s.Sample(0.0);
  const ControlCommand first = mpc.Update({0, 0.0, ts, q, qd, r0});
  ASSERT_TRUE(first.w.allFinite());
  ASSERT_EQ(mpc.statistics().failed_samples, 0);
  // A measurement no QP can be built on (a NaN from a sensor).
  Eigen::VectorXd broken = q;
  broken[3] = std::numeric_limits<double>::quiet_NaN();
  const ReferenceSample r1 = s.Sample(ts);
  const ControlCommand held = mpc.Update({1, ts, ts, broken, qd, r1});
  EXPECT_EQ(mpc.statistics().failed_samples, 1);
  EXPECT_EQ(held.w, first.w) << "the previous input is held, bit for bit";
  // The next good measurement is solved again, from an unpoisoned warm start.
  const ReferenceSample r2 = s.Sample(2 * ts);
  const ControlCommand next = mpc.Update({2, 2 * ts, ts, q, qd, r2});
  EXPECT_TRUE(next.w.allFinite());
  EXPECT_EQ(mpc.statistics().failed_samples, 1);
  EXPECT_EQ(mpc.statistics().qp_iterations.size(), 3u);
}

TEST(MpcFallback, AFailedFirstSolveHoldsTheHoverInput) {
  // Before any solve the held input is the hover of the scenario's start:
  // level and at rest, the thrust equals the whole weight.
  const auto params = AerialManipulatorParameters::Seed();
  const Scenario s = LevelHover();
  MpcController mpc(params, s, std::nullopt, models::AllocationMode::kPriority, {});
  Eigen::VectorXd broken = s.initial_q;
  broken[0] = std::numeric_limits<double>::quiet_NaN();
  const Eigen::VectorXd qd = Eigen::VectorXd::Zero(9);
  const ReferenceSample r0 = s.Sample(0.0);
  const ControlCommand held = mpc.Update({0, 0.0, s.sample_time_s, broken, qd, r0});
  EXPECT_EQ(mpc.statistics().failed_samples, 1);
  ASSERT_TRUE(held.w.allFinite());
  EXPECT_NEAR(held.w[0], params.total_mass_kg() * params.gravity_mps2, 1e-9);
  EXPECT_EQ(mpc.statistics().failure_action, "held the previous input");
}

}  // namespace
}  // namespace sera::tuning
