// The minimum-jerk approach, the actuator-feasibility metrics and the graded
// goals, each on a hand-made case.
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "sera/tuning/metrics.h"
#include "sera/tuning/scenario.h"
#include "sera/tuning/tuning_goals.h"

namespace sera::tuning {
namespace {

Scenario WithApproach(double approach_s) {
  Scenario s = Scenario::Seed(3);
  s.approach_s = approach_s;
  return s;
}

TEST(Approach, StartsAtTheInitialStateAtRest) {
  const Scenario s = WithApproach(5.0);
  const ReferenceSample r = s.Sample(0.0);
  for (int a = 0; a < 3; ++a) {
    EXPECT_DOUBLE_EQ(r.position[a], s.initial_q[a]);
    EXPECT_DOUBLE_EQ(r.velocity[a], 0.0);
    EXPECT_DOUBLE_EQ(r.acceleration[a], 0.0);
  }
  EXPECT_DOUBLE_EQ(r.yaw, s.initial_q[5]);
}

TEST(Approach, JoinsThePathWithItsPositionRateAndAcceleration) {
  const Scenario with = WithApproach(5.0), path = WithApproach(0.0);
  const double eps = 1e-7;
  // Just before T_a the blend equals the path to first order in the gap.
  const ReferenceSample before = with.Sample(5.0 - eps), on = path.Sample(5.0 - eps);
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(before.position[a], on.position[a], 1e-12);
    EXPECT_NEAR(before.velocity[a], on.velocity[a], 1e-9);
    EXPECT_NEAR(before.acceleration[a], on.acceleration[a], 1e-5);
  }
  // From T_a on it is the path exactly.
  for (double t : {5.0, 7.3, 31.0}) {
    const ReferenceSample x = with.Sample(t), y = path.Sample(t);
    EXPECT_EQ(x.position, y.position);
    EXPECT_EQ(x.velocity, y.velocity);
    EXPECT_EQ(x.acceleration, y.acceleration);
  }
}

TEST(Approach, RatesAreTheDerivativesOfTheReference) {
  // C^2 inside the approach: central differences of position and rate match
  // the analytic rate and acceleration.
  const Scenario s = WithApproach(5.0);
  const double h = 1e-5;
  for (double t : {0.5, 1.7, 2.5, 4.2}) {
    const ReferenceSample m = s.Sample(t - h), c = s.Sample(t), p = s.Sample(t + h);
    for (int a = 0; a < 3; ++a) {
      EXPECT_NEAR((p.position[a] - m.position[a]) / (2 * h), c.velocity[a], 1e-8) << t;
      EXPECT_NEAR((p.velocity[a] - m.velocity[a]) / (2 * h), c.acceleration[a], 1e-7) << t;
    }
  }
}

TEST(Approach, DurationOutsideTheFlightIsRefused) {
  for (double bad : {-1.0, 33.0, std::nan("")}) {
    try {
      WithApproach(bad).Validate(3);
      FAIL() << bad;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("scenario.reference.approach_s"), std::string::npos);
    }
  }
  EXPECT_NO_THROW(WithApproach(32.0).Validate(3));
}

// A hand-made two-link trajectory at 0.1 s: the demand leaves the band [0, 10]
// at t = 0.1 and 0.2 (two hold intervals of 0.1 s), z dips to 0.4 m, joint 2's
// torque peaks at -0.7 N m.
Trajectory HandMade() {
  Trajectory tr;
  const int K = 6;
  tr.t = {0.0, 0.1, 0.2, 0.3, 0.4, 0.5};
  tr.q = Eigen::MatrixXd::Zero(K, 8);
  tr.q.col(2) << 1.0, 0.8, 0.4, 0.6, 0.9, 1.0;
  tr.qd = Eigen::MatrixXd::Zero(K, 8);
  tr.reference = Eigen::MatrixXd::Zero(K, 8);
  tr.reference.col(2).setConstant(1.0);
  tr.w = Eigen::MatrixXd::Zero(K, 6);
  tr.w.col(5) << 0.1, -0.7, 0.2, 0.0, 0.3, 0.0;
  tr.demanded_rotor_forces = Eigen::MatrixXd::Constant(K, 4, 5.0);
  tr.demanded_rotor_forces(1, 0) = -2.0;
  tr.demanded_rotor_forces(2, 3) = 12.5;
  tr.rotor_forces = tr.demanded_rotor_forces.cwiseMax(0.0).cwiseMin(10.0);
  return tr;
}

MetricsOptions Band() {
  MetricsOptions o;
  o.rotor_band_min_n = 0.0;
  o.rotor_band_max_n = 10.0;
  return o;
}

TEST(FeasibilityMetrics, HandMadeTrajectory) {
  const Metrics m = ComputeMetrics(HandMade(), Eigen::VectorXd::Zero(2), Band());
  EXPECT_DOUBLE_EQ(*m.min_demanded_rotor_force_n, -2.0);
  EXPECT_DOUBLE_EQ(*m.max_demanded_rotor_force_n, 12.5);
  EXPECT_DOUBLE_EQ(*m.min_applied_rotor_force_n, 0.0);
  EXPECT_DOUBLE_EQ(*m.max_applied_rotor_force_n, 10.0);
  EXPECT_NEAR(m.saturation_time_s, 0.2, 1e-12);
  EXPECT_FALSE(*m.within_rotor_limits);
  EXPECT_DOUBLE_EQ(*m.min_altitude_m, 0.4);
  ASSERT_EQ(m.peak_joint_torque_nm.size(), 2u);
  EXPECT_DOUBLE_EQ(m.peak_joint_torque_nm[0], 0.0);
  EXPECT_DOUBLE_EQ(m.peak_joint_torque_nm[1], 0.7);
}

TEST(FeasibilityMetrics, InsideTheBandIsWithinLimits) {
  Trajectory tr = HandMade();
  tr.demanded_rotor_forces.setConstant(5.0);
  const Metrics m = ComputeMetrics(tr, Eigen::VectorXd::Zero(2), Band());
  EXPECT_TRUE(*m.within_rotor_limits);
  EXPECT_EQ(m.saturation_time_s, 0.0);
  // Without a band there is no verdict.
  EXPECT_FALSE(ComputeMetrics(tr, Eigen::VectorXd::Zero(2), {}).within_rotor_limits.has_value());
}

GoalContext Context() {
  NormalisationScales s;
  s.error = Eigen::VectorXd::Ones(8);
  s.rate = Eigen::VectorXd::Ones(6);
  return {s, 0.1, 0.1};
}

TEST(GradedGoals, MinAltitudeIsOneAtTheBoundAndGraded) {
  const TuningGoal goal{GoalType::kMinAltitude, true, 0.3};
  Metrics m;
  double previous = -INFINITY;
  for (double z : {1.0, 0.6, 0.3, 0.2, 0.0, -0.5}) {
    m.min_altitude_m = z;
    const double v = GoalValue(goal, m, Context());
    EXPECT_GT(v, previous) << z;  // lower is worse, everywhere
    previous = v;
    if (z == 0.3) {
      EXPECT_DOUBLE_EQ(v, 1.0);
    }
  }
}

TEST(GradedGoals, SaturationShare) {
  const TuningGoal goal{GoalType::kSaturationTime, true, 0.02};
  Metrics m;
  m.last_time_s = 32.0;
  m.saturation_time_s = 0.64;  // 2 %
  EXPECT_DOUBLE_EQ(GoalValue(goal, m, Context()), 1.0);
  m.saturation_time_s = 1.28;
  EXPECT_DOUBLE_EQ(GoalValue(goal, m, Context()), 2.0);
}

TEST(GradedGoals, NeverSettlingFallsAsTheFinalErrorShrinks) {
  const TuningGoal goal{GoalType::kSettlingTime, true, 10.0, 1};
  Metrics m;
  m.overshoot_deg = {0.0};
  m.settling_time_s = {std::nullopt};
  m.last_time_s = 32.0;
  double previous = INFINITY;
  for (double residual : {50.0, 10.0, 3.0, 1.01}) {
    m.settling_residual = {residual};
    const double v = GoalValue(goal, m, Context());
    EXPECT_LT(v, previous) << residual;
    EXPECT_GT(v, 1.0);  // still failed
    previous = v;
  }
  // A link that settles late scores below any that never settles.
  m.settling_time_s = {31.9};
  EXPECT_LT(GoalValue(goal, m, Context()), previous);
}

TEST(GradedGoals, BandNeverEnteredFallsWithTheClosestApproach) {
  const TuningGoal start{GoalType::kTrackingStart, true, 10.0}, deviation{GoalType::kMaxPositionDeviation, true, 0.1};
  Metrics m;
  m.last_time_s = 32.0;
  double previous_start = INFINITY, previous_deviation = INFINITY;
  for (double closest : {5.0, 1.0, 0.3, 0.11}) {
    m.min_position_error_m = closest;
    const double vs = GoalValue(start, m, Context()), vd = GoalValue(deviation, m, Context());
    EXPECT_LT(vs, previous_start);
    EXPECT_LT(vd, previous_deviation);
    EXPECT_GT(vs, 1.0);
    EXPECT_GT(vd, 1.0);
    previous_start = vs, previous_deviation = vd;
  }
  EXPECT_EQ(DescribeMiss(deviation, m, Context()),
            "max_position_deviation: never within 0.1 m of the reference (closest 0.11 m)");
}

TEST(GradedGoals, MissesAreDescribedWithTheirNumbers) {
  Metrics m;
  m.min_demanded_rotor_force_n = -43.5;
  m.max_demanded_rotor_force_n = 45.3;
  TuningGoal rotors{GoalType::kRotorForces, true};
  rotors.min_n = 0.0;
  rotors.max_n = 8.55;
  EXPECT_EQ(DescribeMiss(rotors, m, Context()), "rotor_forces: demanded -43.5 ... 45.3 N, outside [0, 8.55] N");
  m.min_altitude_m = 0.12;
  EXPECT_EQ(DescribeMiss({GoalType::kMinAltitude, true, 0.3}, m, Context()), "min_altitude 0.12 m < 0.3 m");
  m.min_altitude_m = 0.5;
  EXPECT_EQ(DescribeMiss({GoalType::kMinAltitude, true, 0.3}, m, Context()), "");
}

}  // namespace
}  // namespace sera::tuning
