// The offset-free MPC: the disturbance observer against its closed form on a
// linear model, and the closed loop with a payload its model does not know:
// no steady error with the observer, a clear one without, and the estimate
// equal to what the nominal model gets wrong at rest (from the models alone).
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "sera/models/aerial_manipulator.h"
#include "sera/tuning/closed_loop_simulator.h"
#include "sera/tuning/mpc_controller.h"
#include "sera/tuning/mpc_disturbance_observer.h"
#include "tests/tuning/hover_scenario.h"

namespace sera::tuning {
namespace {

using models::AerialManipulatorParameters;

TEST(MpcDisturbanceObserver, ConvergesGeometricallyToAConstantDisturbance) {
  // x+ = A x + B_d d on a linear model the observer predicts exactly: the
  // prediction error is B_d (d - d^), so d - d^ shrinks by (1 - alpha) per sample.
  const double ts = 0.02, tau = 0.1;
  MpcDisturbanceObserver observer(tau, ts);
  const double alpha = 1.0 - std::exp(-ts / tau);
  EXPECT_DOUBLE_EQ(observer.gain(), alpha);
  const Eigen::Matrix2d a = (Eigen::Matrix2d() << 1.0, ts, 0.0, 1.0).finished();
  const Eigen::MatrixXd b_d = Eigen::Vector2d(0.5 * ts * ts, ts);
  const Eigen::VectorXd d_true = Eigen::VectorXd::Constant(1, -0.85);
  Eigen::VectorXd x = Eigen::Vector2d(0.3, -0.1);
  for (int k = 0; k < 40; ++k) {
    observer.Correct(x);
    const Eigen::VectorXd d_hat = observer.EstimateOrZero(1);
    EXPECT_NEAR(d_hat[0] - d_true[0], -d_true[0] * std::pow(1.0 - alpha, k), 1e-12) << "sample " << k;
    observer.Predict(a * x + b_d * d_hat, b_d);
    x = a * x + b_d * d_true;
  }
}

TEST(MpcDisturbanceObserver, RefusesANegativeTimeConstant) {
  EXPECT_THROW(MpcDisturbanceObserver(-0.1, 0.02), std::invalid_argument);
  EXPECT_DOUBLE_EQ(MpcDisturbanceObserver(0.0, 0.02).gain(), 1.0);
}

// The seed's airframe (unlimited rotors) hovering at 1 m for `duration` s
// with a 0.2 kg payload at the end effector that the MPC's model lacks.
struct PayloadHover {
  SimulationResult result;
  Eigen::VectorXd disturbance;
  Eigen::VectorXd last_input;
};

PayloadHover FlyWithUnknownPayload(bool offset_free, double duration) {
  const AerialManipulatorParameters nominal = AerialManipulatorParameters::Seed();
  AerialManipulatorParameters plant = nominal;
  plant.payload_kg = 0.2;
  const Scenario s = test_fixtures::HoverScenario(duration);
  ClosedLoopSimulator sim(plant, {}, s, {});
  MpcOptions options;
  options.offset_free = offset_free;
  MpcController mpc(nominal, s, std::nullopt, models::AllocationMode::kPriority, options);
  PayloadHover h;
  h.result = sim.Run(mpc);
  h.disturbance = mpc.disturbance_estimate();
  h.last_input = h.result.trajectory.w.row(h.result.trajectory.size() - 1).transpose();
  return h;
}

// Largest |error| over the last second of tracked outputs: position (m) and
// joint angles (rad, reported in m of 0.1 m links for one tolerance).
double SteadyError(const SimulationResult& r, const Scenario& s) {
  const Trajectory& t = r.trajectory;
  const int last = static_cast<int>(t.size()) - 1, window = static_cast<int>(1.0 / s.sample_time_s);
  double worst = 0.0;
  for (int k = last - window; k <= last; ++k) {
    worst = std::max(worst, (t.q.row(k).head<3>() - Eigen::RowVector3d(0.0, 0.0, 1.0)).cwiseAbs().maxCoeff());
    worst = std::max(worst, 0.1 * (t.q.row(k).tail(3) - s.joint_reference_rad.transpose()).cwiseAbs().maxCoeff());
  }
  return worst;
}

// The tolerance: 2 % of the 5 cm the position weight calls acceptable
// (Bryson's rule, MpcWeights), i.e. 1 mm. Offset-free theory gives zero at
// rest; the residual is the closed loop's transient after 20 s, and the
// unknown payload's offset without the observer is many times this.
constexpr double kSteadyTolerance = 0.02 * 0.05;

TEST(MpcOffsetFree, AnUnknownPayloadLeavesNoSteadyErrorWithTheObserver) {
  const double duration = 20.0;
  const Scenario s = test_fixtures::HoverScenario(duration);
  const PayloadHover with = FlyWithUnknownPayload(true, duration);
  const PayloadHover without = FlyWithUnknownPayload(false, duration);
  ASSERT_EQ(with.result.status, SimulationStatus::kCompleted) << with.result.divergence_reason;
  ASSERT_EQ(without.result.status, SimulationStatus::kCompleted) << without.result.divergence_reason;
  const double e_with = SteadyError(with.result, s), e_without = SteadyError(without.result, s);
  char text[64];
  std::snprintf(text, sizeof text, "%.3g", e_with);
  RecordProperty("steady_error_offset_free_m", text);
  std::snprintf(text, sizeof text, "%.3g", e_without);
  RecordProperty("steady_error_without_m", text);
  EXPECT_LT(e_with, kSteadyTolerance);
  EXPECT_GT(e_without, 10.0 * kSteadyTolerance) << "without the observer the payload must leave an offset";
}

TEST(MpcOffsetFree, TheEstimateIsWhatTheNominalModelGetsWrongAtRest) {
  // At rest the plant's acceleration is zero; the nominal model, given the
  // same state and input, predicts a_n. The estimate must be d = -a_n.
  const PayloadHover h = FlyWithUnknownPayload(true, 20.0);
  ASSERT_EQ(h.result.status, SimulationStatus::kCompleted);
  const models::AerialManipulator<double> nominal(AerialManipulatorParameters::Seed());
  const Trajectory& t = h.result.trajectory;
  const models::VectorQ<double> q = t.q.row(t.size() - 1).transpose();
  const models::VectorQ<double> qd = models::VectorQ<double>::Zero(q.size());
  const Eigen::VectorXd a_n = nominal.Acceleration(q, qd, models::VectorW<double>(h.last_input));
  ASSERT_EQ(h.disturbance.size(), a_n.size());
  EXPECT_GT(a_n.norm(), 0.1) << "the nominal model must be wrong here: the payload is 0.2 kg";
  EXPECT_LT((h.disturbance + a_n).norm(), 1e-3 * a_n.norm());
  // At rest and level the thrust carries the whole real weight, payload included.
  const AerialManipulatorParameters p = AerialManipulatorParameters::Seed();
  EXPECT_NEAR(h.last_input[0], (p.total_mass_kg() + 0.2) * p.gravity_mps2, 1e-4 * p.total_mass_kg() * p.gravity_mps2);
}

}  // namespace
}  // namespace sera::tuning
