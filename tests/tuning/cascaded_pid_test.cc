// The cascaded PID's parts, each against a value worked out by hand from the
// seed's equations (§5.4.1): the integral's clamp (anti-windup) and how fast
// it unwinds, the tilt references of the thrust-direction inversion and their
// limit, the reference-acceleration feed-forward, and the yaw error taken the
// short way round.
#include "sera/tuning/cascaded_pid_controller.h"

#include <cmath>
#include <memory>
#include <numbers>

#include <gtest/gtest.h>

namespace sera::tuning {
namespace {

using models::AerialManipulatorParameters;

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr int kLinks = 3, kDofs = 6 + kLinks;

// Gains with only the named loop's triple set (the others 0).
PidGains Only(int variable, PidTriple triple) {
  std::vector<PidTriple> triples(kDofs);
  triples[variable] = triple;
  return PidGains(triples);
}

// A hover at the origin, level, arm at rest, the reference there too.
struct Sample {
  Eigen::VectorXd q = Eigen::VectorXd::Zero(kDofs);
  Eigen::VectorXd qd = Eigen::VectorXd::Zero(kDofs);
  ReferenceSample reference;
  Sample() {
    reference.position.setZero();
    reference.velocity.setZero();
    reference.acceleration.setZero();
    reference.joints = Eigen::VectorXd::Zero(kLinks);
    reference.joint_rates = Eigen::VectorXd::Zero(kLinks);
  }
  ControlCommand Fly(CascadedPidController& pid, double ts, int k = 0) const {
    return pid.Update({k, k * ts, ts, q, qd, reference});
  }
};

// Controllers built on one shared nominal model compute with that very
// object and fly exactly as those built from its parameters; a new payload
// on one gives it a model of its own and leaves the others' alone.
TEST(CascadedPid, ASharedNominalModelIsUsedAsIsAndNeverChangedInPlace) {
  const AerialManipulatorParameters seed = AerialManipulatorParameters::Seed();
  const auto shared = std::make_shared<const models::FixedLinkDynamics>(seed);
  const PidGains gains = Only(2, {4.0, 0.5, 4.0});
  CascadedPidController a(gains, shared, {}), b(gains, shared, {}), own(gains, seed, {});
  EXPECT_EQ(a.ComputedTorqueModel(), shared.get());
  EXPECT_EQ(b.ComputedTorqueModel(), shared.get());
  EXPECT_NE(own.ComputedTorqueModel(), shared.get());
  Sample s;
  s.q[2] = -0.2;
  const ControlCommand ca = s.Fly(a, 0.02), cown = s.Fly(own, 0.02);
  EXPECT_EQ(ca.w, cown.w);
  a.SetNominalPayload(0.3);
  EXPECT_NE(a.ComputedTorqueModel(), shared.get());
  EXPECT_EQ(shared->parameters().payload_kg, seed.payload_kg);
  EXPECT_EQ(b.ComputedTorqueModel(), shared.get());
  EXPECT_THROW(CascadedPidController(gains, std::shared_ptr<const models::FixedLinkDynamics>(), {}),
               std::invalid_argument);
}

TEST(CascadedPid, IntegralIsClampedAndUnwindsAtOnce) {
  CascadedPidOptions options;
  options.integral_limit = 0.5;  // m s
  CascadedPidController pid(Only(0, {0.0, 1.0, 0.0}), AerialManipulatorParameters::Seed(), options);
  Sample s;
  s.reference.position[0] = 1.0;  // 1 m of x error, every sample
  const double ts = 0.1;
  for (int k = 0; k < 3; ++k) s.Fly(pid, ts, k);
  EXPECT_NEAR(pid.integrals()[0], 0.3, 1e-12);  // rectangle rule: 3 x 1 m x 0.1 s
  for (int k = 3; k < 20; ++k) s.Fly(pid, ts, k);
  EXPECT_DOUBLE_EQ(pid.integrals()[0], 0.5);  // 2 m s unclamped
  // The error reverses: a clamped integral starts down from the limit, where
  // an unclamped one would first have to shed 1.5 m s.
  s.reference.position[0] = -1.0;
  s.Fly(pid, ts, 20);
  EXPECT_NEAR(pid.integrals()[0], 0.4, 1e-12);
  // y, z and the joints saw no error (the tilt the x loop asks for does give
  // the attitude loops one).
  for (int v : {1, 2, 6, 7, 8}) EXPECT_EQ(pid.integrals()[v], 0.0) << v;
  // The limit holds on the negative side too.
  for (int k = 21; k < 40; ++k) s.Fly(pid, ts, k);
  EXPECT_DOUBLE_EQ(pid.integrals()[0], -0.5);
}

TEST(CascadedPid, TiltReferencesInvertTheThrustDirectionAndRespectTheLimit) {
  const auto params = AerialManipulatorParameters::Seed();
  const double g = params.gravity_mps2, kp = 20.0, ts = 0.02;
  Sample s;
  s.reference.position[0] = 1.0;  // desired x acceleration kp x 1 m
  {
    CascadedPidController pid(Only(0, {kp, 0.0, 0.0}), params, {});
    const ControlCommand c = s.Fly(pid, ts);
    // b = (kp, 0, g) at zero yaw: pitch forward by atan(kp / g), no roll.
    EXPECT_NEAR(c.attitude_reference[1], std::atan(kp / g), 1e-12);
    EXPECT_NEAR(c.attitude_reference[0], 0.0, 1e-15);
  }
  {
    // At a yaw of 90 deg, world x is body -y: the same error asks for roll.
    Sample turned = s;
    turned.q[5] = 90.0 * kDeg;
    turned.reference.yaw = 90.0 * kDeg;
    CascadedPidController pid(Only(0, {kp, 0.0, 0.0}), params, {});
    const ControlCommand c = turned.Fly(pid, ts);
    EXPECT_NEAR(c.attitude_reference[0], std::atan(kp / g), 1e-12);
    EXPECT_NEAR(c.attitude_reference[1], 0.0, 1e-12);
  }
  {
    CascadedPidOptions limited;
    limited.tilt_limit_rad = 20.0 * kDeg;  // below atan(20 / 9.81) = 63.9 deg
    Sample both = s;
    both.reference.position[1] = -1.0;  // and a y error: roll would be atan(kp / hypot(kp, g))
    std::vector<PidTriple> triples(kDofs);
    triples[0] = triples[1] = {kp, 0.0, 0.0};
    CascadedPidController pid(PidGains(triples), params, limited);
    const ControlCommand c = both.Fly(pid, ts);
    EXPECT_DOUBLE_EQ(c.attitude_reference[1], 20.0 * kDeg);
    EXPECT_DOUBLE_EQ(c.attitude_reference[0], 20.0 * kDeg);
    ASSERT_GT(std::atan(kp / std::hypot(kp, g)), 20.0 * kDeg);  // so the roll was clamped too
  }
}

TEST(CascadedPid, FeedForwardAddsTheReferenceAcceleration) {
  const auto params = AerialManipulatorParameters::Seed();
  const double g = params.gravity_mps2, ts = 0.02;
  Sample s;
  s.reference.acceleration = Eigen::Vector3d(0.0, 2.0, 0.0);  // no error, only the reference accelerates
  for (const bool feedforward : {false, true}) {
    CascadedPidOptions options;
    options.reference_acceleration_feedforward = feedforward;
    CascadedPidController pid(PidGains::Named("set4", kLinks), params, options);
    const ControlCommand c = s.Fly(pid, ts);
    // b = (0, 2, g): roll of -atan(2 / g) to accelerate along +y; level without feed-forward.
    EXPECT_NEAR(c.attitude_reference[0], feedforward ? -std::atan(2.0 / g) : 0.0, 1e-12) << feedforward;
    EXPECT_NEAR(c.attitude_reference[1], 0.0, 1e-12) << feedforward;
  }
}

TEST(CascadedPid, YawErrorTakesTheShortWayRound) {
  CascadedPidOptions options;
  options.integral_limit = 100.0;
  const double ts = 0.01;
  for (const auto& [reference_deg, actual_deg, error_deg] :
       {std::tuple{179.0, -179.0, -2.0}, std::tuple{-179.0, 179.0, 2.0}, std::tuple{10.0, 370.0, 0.0},
        std::tuple{90.0, -90.0, 180.0}}) {
    CascadedPidController pid(Only(5, {0.0, 1.0, 0.0}), AerialManipulatorParameters::Seed(), options);
    Sample s;
    s.q[5] = actual_deg * kDeg;
    s.reference.yaw = reference_deg * kDeg;
    s.Fly(pid, ts);
    // The yaw integral is the error times one sample time.
    EXPECT_NEAR(std::abs(pid.integrals()[5]), std::abs(error_deg) * kDeg * ts, 1e-12)
        << reference_deg << " vs " << actual_deg;
    if (error_deg != 180.0 && error_deg != 0.0) {
      EXPECT_EQ(pid.integrals()[5] > 0.0, error_deg > 0.0) << reference_deg << " vs " << actual_deg;
    }
  }
}

TEST(CascadedPid, HoverNeedsTheWeightAndNothingElse) {
  // At the reference, level and at rest, the thrust carries the whole weight
  // (body, links and payload), whatever the arm's pose, and no tilt is asked.
  const auto params = AerialManipulatorParameters::Seed();
  CascadedPidController pid(PidGains::Named("set4", kLinks), params, {});
  Sample s;
  const ControlCommand c = s.Fly(pid, 0.02);
  EXPECT_NEAR(c.w[0], params.total_mass_kg() * params.gravity_mps2, 1e-9);
  EXPECT_EQ(c.attitude_reference, Eigen::Vector3d::Zero());
}

}  // namespace
}  // namespace sera::tuning

namespace sera::tuning {
namespace {

// A 1 m altitude error asks for f_z = m (g + 10) = 45 N; the band [0, 6] N
// per rotor gives at most 24 N, so the allocation saturates every sample.
CascadedPidOptions TightBand() {
  CascadedPidOptions o;
  o.rotor_band = models::RotorBand{0.0, 6.0};
  return o;
}

TEST(CascadedPidAntiWindup, IntegratorHoldsWhileTheAllocationSaturates) {
  CascadedPidController pid(Only(2, {10.0, 1.0, 0.0}), AerialManipulatorParameters::Seed(), TightBand());
  Sample s;
  s.reference.position[2] = 1.0;
  const double ts = 0.02;
  const ControlCommand first = s.Fly(pid, ts, 0);
  ASSERT_TRUE(first.saturated);
  ASSERT_TRUE(first.demand_known);
  EXPECT_GT(first.demanded_rotor_forces.maxCoeff(), 6.0);
  EXPECT_LE(pid.integrals()[2], 1.0 * ts + 1e-15);  // the first sample did not know yet
  const double after_first = pid.integrals()[2];
  for (int k = 1; k < 50; ++k) EXPECT_TRUE(s.Fly(pid, ts, k).saturated);
  EXPECT_EQ(pid.integrals()[2], after_first);  // no growth while saturated
  // The same loop without a band winds up: 50 samples x 1 m x 0.02 s.
  CascadedPidController free(Only(2, {10.0, 1.0, 0.0}), AerialManipulatorParameters::Seed(), {});
  for (int k = 0; k < 50; ++k) s.Fly(free, ts, k);
  EXPECT_NEAR(free.integrals()[2], 1.0, 1e-12);
}

TEST(CascadedPidAntiWindup, SaturatedIntegratorMayShrink) {
  CascadedPidController pid(Only(2, {10.0, 1.0, 0.0}), AerialManipulatorParameters::Seed(), TightBand());
  Sample s;
  s.reference.position[2] = 1.0;
  for (int k = 0; k < 5; ++k) s.Fly(pid, 0.5, k);
  const double held = pid.integrals()[2];
  EXPECT_NEAR(held, 0.5, 1e-12);  // the first sample's 1 m x 0.5 s, then held
  // Saturated again (now by too little thrust: f_z < 0), but the error has
  // reversed, so the integral moves towards zero: 0.5 - 3 m x 0.02 s.
  s.reference.position[2] = -3.0;
  EXPECT_TRUE(s.Fly(pid, 0.02, 5).saturated);
  EXPECT_NEAR(pid.integrals()[2], 0.44, 1e-12);
}

TEST(CascadedPidAntiWindup, TiltLimitHoldsThePositionIntegrator) {
  CascadedPidOptions o;
  o.tilt_limit_rad = 5 * kDeg;
  CascadedPidController pid(Only(0, {10.0, 1.0, 0.0}), AerialManipulatorParameters::Seed(), o);
  Sample s;
  s.reference.position[0] = 2.0;  // asks for atan(20 / 9.81) = 64 deg of pitch
  for (int k = 0; k < 20; ++k) s.Fly(pid, 0.02, k);
  EXPECT_NEAR(pid.integrals()[0], 2.0 * 0.02, 1e-15);  // only the first sample integrated
}

TEST(CascadedPidAllocation, DemandInsideTheBandLeavesTheWrenchUntouched) {
  CascadedPidOptions banded;
  banded.rotor_band = models::RotorBand{0.0, 100.0};
  CascadedPidController with(PidGains::Named("set4", kLinks), AerialManipulatorParameters::Seed(), banded);
  CascadedPidController without(PidGains::Named("set4", kLinks), AerialManipulatorParameters::Seed(), {});
  Sample s;
  s.reference.position << 0.1, -0.2, 0.05;
  const ControlCommand a = s.Fly(with, 0.02), b = s.Fly(without, 0.02);
  EXPECT_FALSE(a.saturated);
  EXPECT_EQ(a.w, b.w);
}

}  // namespace
}  // namespace sera::tuning
