// Each divergence check of the closed loop, in free fall where the time it
// must fire is known by hand: with no input every part falls at g together
// (no torque, no relative motion), so the speed is g t and the drop g t^2 / 2.
// A check fires at the first sample past its limit, with its own reason.
#include <cmath>
#include <limits>
#include <numbers>

#include <gtest/gtest.h>

#include "sera/tuning/closed_loop_simulator.h"

namespace sera::tuning {
namespace {

using models::AerialManipulatorParameters;

// No thrust, no torque: free fall.
class Off final : public Controller {
 public:
  void Reset() override {}
  ControlCommand Update(const ControllerInput& in) override {
    ControlCommand c;
    c.w = Eigen::VectorXd::Zero(in.q.size() - 2);  // 4 + n inputs for 6 + n coordinates
    return c;
  }
  std::string Name() const override { return "off"; }
};

struct Flight {
  Scenario scenario = Scenario::Seed(3);
  SimulationOptions options;
  Flight() {
    scenario.duration_s = 2.0;
    scenario.initial_q.setZero();
    scenario.initial_q[2] = 50.0;
    scenario.initial_qd.setZero();
    options.integrator = IntegratorKind::kRk4;
  }
  SimulationResult Run() const {
    const auto params = AerialManipulatorParameters::Seed();
    Off off;
    return ClosedLoopSimulator(params, {}, scenario, options).Run(off, false);
  }
};

// The first sample time at or after t (samples every ts from 0).
double FirstSampleAfter(double t, double ts) { return std::ceil(t / ts - 1e-9) * ts; }

TEST(DivergenceBranches, SpeedBoundFiresAtTheSampleAfterGTEqualsTheLimit) {
  Flight f;
  f.options.divergence.max_speed_mps = 5.0;
  const SimulationResult r = f.Run();
  const double g = AerialManipulatorParameters::Seed().gravity_mps2;
  ASSERT_EQ(r.status, SimulationStatus::kDiverged);
  EXPECT_EQ(r.divergence_reason, "speed beyond the bound");
  ASSERT_TRUE(r.diverged_at_s.has_value());
  EXPECT_NEAR(*r.diverged_at_s, FirstSampleAfter(5.0 / g, f.scenario.sample_time_s), 1e-9);
  EXPECT_GT(r.fraction_not_completed, 0.7);  // stopped near 0.52 s of 2 s
}

TEST(DivergenceBranches, PositionBoundFiresWhenTheDropReachesIt) {
  Flight f;
  f.options.divergence.max_position_m = 1.0;
  const SimulationResult r = f.Run();
  const double g = AerialManipulatorParameters::Seed().gravity_mps2;
  ASSERT_EQ(r.status, SimulationStatus::kDiverged);
  EXPECT_EQ(r.divergence_reason, "position beyond the bound");
  ASSERT_TRUE(r.diverged_at_s.has_value());
  EXPECT_NEAR(*r.diverged_at_s, FirstSampleAfter(std::sqrt(2.0 * 1.0 / g), f.scenario.sample_time_s), 1e-9);
}

TEST(DivergenceBranches, AngularRateBoundFiresAtTheStart) {
  Flight f;
  f.scenario.initial_qd[7] = 2.0;  // joint 2 at 2 rad/s against a 1 rad/s bound
  f.options.divergence.max_angular_rate_rad_s = 1.0;
  const SimulationResult r = f.Run();
  ASSERT_EQ(r.status, SimulationStatus::kDiverged);
  EXPECT_EQ(r.divergence_reason, "angular rate beyond the bound");
  EXPECT_EQ(r.diverged_at_s.value_or(-1.0), 0.0);
  EXPECT_EQ(r.samples_completed, 0);
}

TEST(DivergenceBranches, TiltBoundFiresOnARollingBody) {
  Flight f;
  f.scenario.initial_qd[3] = 1.0;  // roll at about 1 rad/s
  f.options.divergence.max_tilt_rad = 30.0 * std::numbers::pi / 180.0;
  const SimulationResult r = f.Run();
  ASSERT_EQ(r.status, SimulationStatus::kDiverged);
  EXPECT_EQ(r.divergence_reason, "tilt beyond the limit");
  // 0.52 rad at about 1 rad/s (the free arm changes the rate a little).
  ASSERT_TRUE(r.diverged_at_s.has_value());
  EXPECT_GT(*r.diverged_at_s, 0.3);
  EXPECT_LT(*r.diverged_at_s, 0.9);
}

TEST(DivergenceBranches, WithinEveryBoundTheFallCompletes) {
  Flight f;  // default bounds: 100 m, 100 m/s; 2 s of fall is 19.6 m and 19.6 m/s
  const SimulationResult r = f.Run();
  EXPECT_EQ(r.status, SimulationStatus::kCompleted) << r.divergence_reason;
  EXPECT_FALSE(r.diverged_at_s.has_value());
}

}  // namespace
}  // namespace sera::tuning
