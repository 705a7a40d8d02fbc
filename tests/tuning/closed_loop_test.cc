// Closed-loop simulation: integrators agree, divergence is reported, the
// controller holds a hover, rotor limits and actuator lag take effect.
#include "sera/tuning/closed_loop_simulator.h"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "sera/tuning/cascaded_pid_controller.h"
#include "tests/tuning/hover_scenario.h"

namespace sera::tuning {
namespace {

using models::AerialManipulatorParameters;

Scenario ShortSeedScenario(double duration_s) {
  Scenario s = Scenario::Seed(3);
  s.duration_s = duration_s;
  return s;
}

SimulationResult Fly(const std::string& gains, const SimulationOptions& options, const Scenario& scenario,
                     const PlantOptions& plant_options = {}) {
  const auto params = AerialManipulatorParameters::Seed();
  ClosedLoopSimulator sim(params, plant_options, scenario, options);
  CascadedPidController pid(PidGains::Named(gains, 3), params, {});
  return sim.Run(pid);
}

TEST(ClosedLoopSimulator, Rk4AndCvodeAgree) {
  const Scenario scenario = ShortSeedScenario(8.0);
  SimulationOptions rk4;
  SimulationOptions bdf;
  bdf.integrator = IntegratorKind::kCvodeBdf;
  bdf.cvode.relative_tolerance = 1e-10;
  bdf.cvode.absolute_tolerance = 1e-12;
  SimulationOptions adams = bdf;
  adams.integrator = IntegratorKind::kCvodeAdams;
  const double g1_rk4 = Fly("set4", rk4, scenario).metrics.g1;
  const double g1_bdf = Fly("set4", bdf, scenario).metrics.g1;
  const double g1_adams = Fly("set4", adams, scenario).metrics.g1;
  EXPECT_NEAR(g1_rk4 / g1_bdf, 1.0, 1e-6);
  EXPECT_NEAR(g1_adams / g1_bdf, 1.0, 1e-6);
}

TEST(ClosedLoopSimulator, RouthUnstableSetDivergesAndIsReported) {
  // Set 1 (Kp_x = 8, Kp_a = 10, Kd = 2) has a negative Routh entry in the
  // linearised horizontal cascade: it must diverge, not crash.
  const SimulationResult r = Fly("set1", {}, Scenario::Seed(3));
  EXPECT_EQ(r.status, SimulationStatus::kDiverged);
  ASSERT_TRUE(r.diverged_at_s.has_value());
  EXPECT_GT(*r.diverged_at_s, 0.0);
  EXPECT_LT(*r.diverged_at_s, 32.0);
  EXPECT_GT(r.fraction_not_completed, 0.0);
  EXPECT_TRUE(std::isfinite(r.metrics.g1));
  EXPECT_TRUE(std::isfinite(r.metrics.g2));
  EXPECT_EQ(r.trajectory.size(), r.samples_completed);
}

TEST(ClosedLoopSimulator, AbsurdGainsDivergeWithFiniteMetrics) {
  const auto params = AerialManipulatorParameters::Seed();
  Eigen::VectorXd v = Eigen::VectorXd::Constant(27, 50.0);
  for (int i = 2; i < 27; i += 3) v[i] = 0.0;  // no damping at all
  ClosedLoopSimulator sim(params, {}, Scenario::Seed(3), {});
  CascadedPidController pid(PidGains::FromVector(v), params, {});
  const SimulationResult r = sim.Run(pid);
  EXPECT_EQ(r.status, SimulationStatus::kDiverged);
  EXPECT_FALSE(r.divergence_reason.empty());
  EXPECT_TRUE(r.trajectory.q.allFinite());
  EXPECT_TRUE(std::isfinite(r.metrics.g1));
}

TEST(ClosedLoopSimulator, ControllerHoldsAHover) {
  const Scenario s = test_fixtures::HoverScenario(4.0);
  const SimulationResult r = Fly("set4", {}, s);
  ASSERT_EQ(r.status, SimulationStatus::kCompleted);
  const Eigen::VectorXd last = r.trajectory.q.row(r.trajectory.size() - 1);
  EXPECT_LT(std::abs(last[2] - 1.0), 1e-9);
  EXPECT_LT(last.head<2>().norm(), 1e-9);
  EXPECT_LT((last.tail(3) - s.joint_reference_rad).norm(), 1e-9);
  EXPECT_LT(r.metrics.g2, 1e-12);
}

TEST(ClosedLoopSimulator, RotorLimitsClipEveryAppliedRotorForce) {
  PlantOptions limited;
  limited.rotor_limits.enabled = true;
  limited.rotor_limits.min_n = 0.0;
  limited.rotor_limits.max_n = 8.0;
  const SimulationResult r = Fly("set4", {}, ShortSeedScenario(3.0), limited);
  EXPECT_GE(r.trajectory.rotor_forces.minCoeff(), 0.0);
  EXPECT_LE(r.trajectory.rotor_forces.maxCoeff(), 8.0);
  // The seed's first samples ask for more roll torque than l f_max gives.
  const SimulationResult ideal = Fly("set4", {}, ShortSeedScenario(3.0));
  EXPECT_GT(ideal.trajectory.w.col(1).cwiseAbs().maxCoeff(), 0.1 * 8.0 * 2);
  EXPECT_LE(r.trajectory.w.col(1).cwiseAbs().maxCoeff(), 0.1 * 8.0 + 1e-12);
}

TEST(ClosedLoopSimulator, ActuatorLagIsIntegratedByCvodeAndChangesTheResponse) {
  PlantOptions lag;
  lag.actuator_lag.rotor_time_constant_s = 0.01;
  lag.actuator_lag.joint_time_constant_s = 0.005;
  SimulationOptions bdf;
  bdf.integrator = IntegratorKind::kCvodeBdf;
  const SimulationResult lagged = Fly("set4", bdf, ShortSeedScenario(4.0), lag);
  const SimulationResult ideal = Fly("set4", bdf, ShortSeedScenario(4.0));
  ASSERT_EQ(lagged.status, SimulationStatus::kCompleted);
  EXPECT_GT(std::abs(lagged.metrics.g1 - ideal.metrics.g1), 1e-6 * ideal.metrics.g1);
  EXPECT_NEAR(lagged.metrics.g1 / ideal.metrics.g1, 1.0, 0.2);
}

TEST(ClosedLoopSimulator, InvalidScenarioIsRejectedWithItsField) {
  Scenario s = Scenario::Seed(3);
  s.sample_time_s = -1.0;
  try {
    ClosedLoopSimulator sim(AerialManipulatorParameters::Seed(), {}, s, {});
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("scenario.sample_time_s"), std::string::npos);
  }
}

TEST(Metrics, OvershootSettlingAndObjectivesOnAHandTrajectory) {
  // One link stepping from 0 to 10 deg: peaks at 12 deg, then settles at 5 s.
  constexpr double kDeg = std::numbers::pi / 180.0;
  Trajectory tr;
  const int samples = 11;
  tr.q = Eigen::MatrixXd::Zero(samples, 7);
  tr.reference = Eigen::MatrixXd::Zero(samples, 7);
  tr.w = Eigen::MatrixXd::Zero(samples, 5);
  tr.rotor_forces = Eigen::MatrixXd::Zero(samples, 4);
  const double eta[samples] = {0, 5, 12, 11, 9, 10.05, 10.1, 9.95, 10, 10, 10};
  for (int k = 0; k < samples; ++k) {
    tr.t.push_back(k);
    tr.q(k, 6) = eta[k] * kDeg;
    tr.reference(k, 6) = 10 * kDeg;
    tr.reference(k, 2) = 1.0;
    tr.q(k, 2) = k < 3 ? 0.5 : 1.0 - 0.01 * k;
    tr.w(k, 0) = k;
  }
  const Metrics m = ComputeMetrics(tr, Eigen::VectorXd::Zero(1), {});
  EXPECT_NEAR(m.overshoot_deg[0], 2.0, 1e-9);
  ASSERT_TRUE(m.settling_time_s[0].has_value());
  EXPECT_DOUBLE_EQ(*m.settling_time_s[0], 5.0);  // band max(0.2, 0.5) deg
  ASSERT_TRUE(m.tracking_starts_s.has_value());
  EXPECT_DOUBLE_EQ(*m.tracking_starts_s, 3.0);
  EXPECT_NEAR(*m.max_position_deviation_m, 0.10, 1e-12);
  EXPECT_NEAR(m.g2, 0.5 * 10, 1e-12);  // ten unit steps of f_z
  double g1 = 0.0;
  for (int k = 1; k < samples; ++k) {
    const double ez = tr.reference(k, 2) - tr.q(k, 2);
    const double e_eta = 10 - eta[k];
    g1 += ez * ez + e_eta * e_eta;
  }
  EXPECT_NEAR(m.g1, g1, 1e-9);
  // The raw per-channel sums in SI units: z in m^2, the joint in rad^2.
  ASSERT_EQ(m.squared_error_sum.size(), 7u);
  ASSERT_EQ(m.squared_rate_sum.size(), 5u);
  double sz = 0.0, s_eta = 0.0;
  for (int k = 1; k < samples; ++k) {
    sz += std::pow(tr.reference(k, 2) - tr.q(k, 2), 2);
    s_eta += std::pow((10 - eta[k]) * kDeg, 2);
  }
  EXPECT_NEAR(m.squared_error_sum[2], sz, 1e-12);
  EXPECT_NEAR(m.squared_error_sum[6], s_eta, 1e-15);
  EXPECT_EQ(m.squared_error_sum[0], 0.0);
  EXPECT_NEAR(m.squared_rate_sum[0], 5.0, 1e-12);
  EXPECT_EQ(m.summed_samples, samples - 1);
  EXPECT_EQ(m.max_tilt_rad, 0.0);
  EXPECT_FALSE(m.max_demanded_rotor_force_n.has_value());  // not recorded in this hand trajectory
}

TEST(Metrics, DemandedRotorForcesAreThoseBeforeClipping) {
  // With rotor limits on, the applied forces stay inside [f_min, f_max] while
  // the demanded ones (what a rotor-limit goal checks) may leave it.
  PlantOptions limited;
  limited.rotor_limits.enabled = true;
  limited.rotor_limits.max_n = 6.0;
  ClosedLoopSimulator sim(models::AerialManipulatorParameters::Seed(), limited, Scenario::Seed(3), {});
  CascadedPidController pid(PidGains::Named("set4", 3), models::AerialManipulatorParameters::Seed(), {});
  const SimulationResult r = sim.Run(pid);
  ASSERT_TRUE(r.metrics.max_demanded_rotor_force_n.has_value());
  EXPECT_LE(r.trajectory.rotor_forces.maxCoeff(), 6.0 + 1e-12);
  EXPECT_GT(*r.metrics.max_demanded_rotor_force_n, 6.0);
  EXPECT_DOUBLE_EQ(*r.metrics.max_demanded_rotor_force_n, r.trajectory.demanded_rotor_forces.maxCoeff());
  EXPECT_GT(r.metrics.max_tilt_rad, 0.0);
  EXPECT_EQ(r.trajectory.qd.rows(), r.trajectory.size());
}

}  // namespace
}  // namespace sera::tuning
