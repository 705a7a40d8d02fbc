// MPC: exact linearisation, the condensed QP on a double integrator, hover and
// a step on the aerial manipulator within its input bounds.
#include "sera/tuning/mpc_controller.h"

#include <cmath>

#include <gtest/gtest.h>

#include "sera/tuning/closed_loop_simulator.h"
#include "sera/tuning/linear_mpc.h"
#include "sera/tuning/linearized_model.h"
#include "sera/tuning/riccati.h"

#include <Eigen/LU>

namespace sera::tuning {
namespace {

using models::AerialManipulatorParameters;

TEST(LinearizedModel, JacobiansMatchCentralDifferences) {
  const LinearizedModel model(AerialManipulatorParameters::Seed());
  Eigen::VectorXd x(18), u(7);
  x << 0.1, -0.2, 1.0, 0.2, -0.1, 0.3, -0.5, 0.7, 0.4, 0.3, 0.1, -0.2, 0.5, -0.4, 0.2, 1.0, -1.0, 0.5;
  u << 5.0, 6.0, 5.5, 6.5, 0.1, -0.05, 0.02;
  const ContinuousLinearization lin = model.Linearize(x, u);
  EXPECT_LT((lin.f0 - model.Derivative(x, u)).norm(), 1e-12);
  const double h = 1e-6;
  for (int j = 0; j < 18; ++j) {
    Eigen::VectorXd xp = x, xm = x;
    xp[j] += h;
    xm[j] -= h;
    const Eigen::VectorXd numeric = (model.Derivative(xp, u) - model.Derivative(xm, u)) / (2 * h);
    EXPECT_LT((numeric - lin.a.col(j)).norm(), 1e-5 * (1 + numeric.norm())) << "state " << j;
  }
  for (int j = 0; j < 7; ++j) {
    Eigen::VectorXd up = u, um = u;
    up[j] += h;
    um[j] -= h;
    const Eigen::VectorXd numeric = (model.Derivative(x, up) - model.Derivative(x, um)) / (2 * h);
    EXPECT_LT((numeric - lin.b.col(j)).norm(), 1e-5 * (1 + numeric.norm())) << "input " << j;
  }
}

TEST(SolveDare, ScalarCaseIsTheGoldenRatioAndResidualVanishes) {
  const Eigen::MatrixXd one = Eigen::MatrixXd::Ones(1, 1);
  const auto p = SolveDare(one, one, one, one);
  ASSERT_TRUE(p.has_value());
  EXPECT_NEAR((*p)(0, 0), (1 + std::sqrt(5.0)) / 2, 1e-10);
  // Double integrator: P satisfies the Riccati equation.
  const Eigen::Matrix2d a = (Eigen::Matrix2d() << 1, 0.1, 0, 1).finished();
  const Eigen::Vector2d b(0.005, 0.1);
  const Eigen::Matrix2d q = Eigen::Vector2d(10, 1).asDiagonal();
  const Eigen::MatrixXd r = 0.1 * one;
  const auto pd = SolveDare(a, b, q, r);
  ASSERT_TRUE(pd.has_value());
  const Eigen::MatrixXd& P = *pd;
  const Eigen::MatrixXd residual =
      a.transpose() * P * a - a.transpose() * P * b * (r + b.transpose() * P * b).inverse() * b.transpose() * P * a + q - P;
  EXPECT_LT(residual.norm(), 1e-8 * P.norm());
}

TEST(LinearMpc, DoubleIntegratorTracksAStepWithinItsBounds) {
  const double dt = 0.1;
  DiscreteAffineModel d;
  d.a = (Eigen::Matrix2d() << 1, dt, 0, 1).finished();
  d.b = Eigen::Vector2d(0.5 * dt * dt, dt);
  d.c = Eigen::Vector2d::Zero();
  Eigen::VectorXd x = Eigen::Vector2d::Zero(), u = Eigen::VectorXd::Zero(1), warm;
  const Eigen::MatrixXd references = Eigen::RowVector2d(1.0, 0.0).replicate(10, 1);
  double max_u = 0.0;
  for (int k = 0; k < 200; ++k) {
    const LinearMpcStep step = SolveLinearMpc(d, x, u, references, Eigen::Vector2d(10, 1), Eigen::VectorXd::Constant(1, 0.1),
                                              Eigen::VectorXd::Constant(1, -0.5), Eigen::VectorXd::Constant(1, 0.5), 10,
                                              warm, {});
    ASSERT_EQ(step.qp.status, solvers::BoxQpStatus::kConverged);
    u = step.inputs.head(1);
    warm = step.inputs;
    max_u = std::max(max_u, std::abs(u[0]));
    x = d.a * x + d.b * u + d.c;
  }
  EXPECT_NEAR(x[0], 1.0, 1e-4);
  EXPECT_NEAR(x[1], 0.0, 1e-4);
  EXPECT_LE(max_u, 0.5 + 1e-12);
  EXPECT_GT(max_u, 0.49);  // the bound was active at the start
}

Scenario HoverScenario(double duration, double start_height) {
  Scenario s = Scenario::Seed(3);
  s.duration_s = duration;
  s.initial_q.setZero();
  s.initial_q[2] = start_height;
  s.initial_q.tail(3) = s.joint_reference_rad;
  s.position_reference[0] = {0.0, 0.0, 0.0, 0.0};
  s.position_reference[1] = {0.0, 0.0, 0.0, 0.0};
  s.position_reference[2] = {1.0, 0.0, 0.0, 0.0};
  return s;
}

TEST(MpcController, HoldsAHover) {
  const auto params = AerialManipulatorParameters::Seed();
  const Scenario s = HoverScenario(2.0, 1.0);
  ClosedLoopSimulator sim(params, {}, s, {});
  MpcController mpc(params, s, std::nullopt, models::AllocationMode::kPriority, {});
  const SimulationResult r = sim.Run(mpc);
  ASSERT_EQ(r.status, SimulationStatus::kCompleted);
  const Eigen::VectorXd last = r.trajectory.q.row(r.trajectory.size() - 1);
  EXPECT_LT(std::abs(last[2] - 1.0), 1e-6);
  EXPECT_LT(last.head<2>().norm(), 1e-6);
  EXPECT_EQ(mpc.statistics().failed_samples, 0);
}

TEST(MpcController, TracksAStepOnTheAerialManipulatorWithinRotorLimits) {
  const auto params = AerialManipulatorParameters::Seed();
  Scenario s = HoverScenario(5.0, 0.5);
  s.position_reference[0] = {0.3, 0.0, 0.0, 0.0};
  PlantOptions plant;
  plant.rotor_limits.enabled = true;
  plant.rotor_limits.max_n = 9.0;  // hover needs 22.6 N / 4 = 5.6 N per rotor
  ClosedLoopSimulator sim(params, plant, s, {});
  MpcController mpc(params, s, AirframeRotorBand(params, plant), models::AllocationMode::kPriority, {});
  const SimulationResult r = sim.Run(mpc);
  ASSERT_EQ(r.status, SimulationStatus::kCompleted);
  const Eigen::VectorXd last = r.trajectory.q.row(r.trajectory.size() - 1);
  EXPECT_LT((last.head<3>() - Eigen::Vector3d(0.3, 0.0, 1.0)).norm(), 0.02);
  EXPECT_GE(r.trajectory.rotor_forces.minCoeff(), -1e-9);
  EXPECT_LE(r.trajectory.rotor_forces.maxCoeff(), 9.0 + 1e-9);
  EXPECT_EQ(mpc.statistics().failed_samples, 0);
  EXPECT_EQ(static_cast<int>(mpc.statistics().solve_time_s.size()), r.samples_completed);
  // Its QP forces are its demand, inside the band: measured as such.
  ASSERT_TRUE(r.metrics.within_rotor_limits.has_value());
  EXPECT_TRUE(*r.metrics.within_rotor_limits);
  EXPECT_LE(*r.metrics.max_demanded_rotor_force_n, 9.0 + 1e-9);
  EXPECT_EQ(r.metrics.saturation_time_s, 0.0);
}

TEST(MpcStatistics, CountsTheSolvesSlowerThanTheSampleTime) {
  MpcStatistics stats;
  stats.solve_time_s = {0.001, 0.02, 0.0201, 0.05};
  EXPECT_EQ(stats.SolvesOver(0.02), 2);  // equal to the sample time still fits
  EXPECT_EQ(stats.SolvesOver(0.1), 0);
  EXPECT_EQ(MpcStatistics{}.SolvesOver(0.02), 0);
}

}  // namespace
}  // namespace sera::tuning
