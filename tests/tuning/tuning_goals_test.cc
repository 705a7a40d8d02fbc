// Tuning goals on hand-made metrics: each normalised value against its
// formula worked by hand, and the default Bryson scales of the seed's plant
// against Table 5.1's numbers.
#include "sera/tuning/tuning_goals.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

namespace sera::tuning {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// One link, K = 4 samples; every sum chosen by hand.
Metrics HandMadeMetrics() {
  Metrics m;
  m.summed_samples = 4;
  m.squared_error_sum = {0.04, 0.0, 0.0, 0.0, 0.0, 0.0, 4 * std::pow(2 * kDeg, 2)};  // 7 coordinates
  m.squared_rate_sum = {0.5, 0.0, 0.0, 0.0, 0.0};                                     // 5 inputs
  m.overshoot_deg = {6.0};
  m.settling_time_s = {std::nullopt};
  m.tracking_starts_s = 4.0;
  m.max_position_deviation_m = 0.05;
  m.max_tilt_rad = 15 * kDeg;
  m.min_demanded_rotor_force_n = 1.0;
  m.max_demanded_rotor_force_n = 9.0;
  m.g1 = 1234.0;
  m.g2 = 56.0;
  return m;
}

NormalisationScales UnitScales(int links) {
  NormalisationScales s;
  s.error = Eigen::VectorXd::Constant(6 + links, 0.1);
  s.error.tail(links).setConstant(2 * kDeg);
  s.rate = Eigen::VectorXd::Constant(4 + links, 10.0);
  return s;
}

TEST(TuningGoals, TrackingIsTheMeanOfScaledSquaredErrors) {
  const Metrics m = HandMadeMetrics();
  // (0.04 / 0.1^2 + 4 (2 deg)^2 / (2 deg)^2) / 4 = (4 + 4) / 4.
  EXPECT_NEAR(TrackingValue(m, UnitScales(1)), 2.0, 1e-12);
  const GoalContext c{UnitScales(1), 0.02};
  EXPECT_NEAR(GoalValue({GoalType::kTracking, false, 4.0}, m, c), 0.5, 1e-12);
}

TEST(TuningGoals, SmoothnessScalesTheRateByTheSampleTime) {
  // 1/2 dw^2 summed = 0.5: dw^2 = 1 over K = 4; rate dw / T_s = 50 N/s per
  // unit step, against a tolerance of 10 N/s: (1 / (0.02 * 10)^2) / 4 = 6.25.
  EXPECT_NEAR(SmoothnessValue(HandMadeMetrics(), UnitScales(1), 0.02), 6.25, 1e-12);
}

TEST(TuningGoals, DefaultSmoothnessBoundRejectsChatter) {
  // The default goals bound smoothness at 100, hard.
  const auto goals = DefaultGoals(models::AerialManipulatorParameters::Seed(), {});
  const auto bound = std::find_if(goals.begin(), goals.end(),
                                  [](const TuningGoal& g) { return g.type == GoalType::kSmoothness && g.hard; });
  ASSERT_NE(bound, goals.end());
  EXPECT_EQ(bound->limit, 100.0);
  EXPECT_EQ(bound->Name(), "smoothness_limit");
  // One input (tolerance r = 10 N/s) alternating by +-A every sample: dw = 2A
  // in each of the K samples, so smoothness = (2A / (T_s r))^2, and the bound
  // passes exactly while A <= 5 T_s r (0.1 r at T_s = 0.02 s).
  const GoalContext c{UnitScales(1), 0.02};
  for (const double factor : {0.99, 1.01}) {
    Metrics m = HandMadeMetrics();
    const double a = factor * 5.0 * 0.02 * 10.0;
    m.squared_rate_sum = {0.5 * 4 * std::pow(2 * a, 2), 0.0, 0.0, 0.0, 0.0};
    EXPECT_NEAR(GoalValue(*bound, m, c), factor * factor, 1e-12);
  }
}

TEST(TuningGoals, EachGoalIsItsMeasureOverItsLimit) {
  const Metrics m = HandMadeMetrics();
  const GoalContext c{UnitScales(1), 0.02};
  EXPECT_NEAR(GoalValue({GoalType::kOvershoot, true, 10 * kDeg, 1}, m, c), 0.6, 1e-12);
  EXPECT_NEAR(GoalValue({GoalType::kOvershoot, true, 3 * kDeg, 0}, m, c), 2.0, 1e-12);
  EXPECT_NEAR(GoalValue({GoalType::kMaxPositionDeviation, true, 0.1}, m, c), 0.5, 1e-12);
  EXPECT_NEAR(GoalValue({GoalType::kTrackingStart, true, 10.0}, m, c), 0.4, 1e-12);
  EXPECT_NEAR(GoalValue({GoalType::kMaxTilt, true, 30 * kDeg}, m, c), 0.5, 1e-12);
  EXPECT_NEAR(GoalValue({GoalType::kG1, false, 1.0}, m, c), 1234.0, 1e-9);
  EXPECT_NEAR(GoalValue({GoalType::kG2, false, 2.0}, m, c), 28.0, 1e-12);
  // Never settled: graded by how far off it ends, max(1, T_end / limit) (1 + r):
  // a 32 s run ending 3 bands off scores 3.2 x 4.
  Metrics late = m;
  late.last_time_s = 32.0;
  late.settling_residual.assign(late.settling_time_s.size(), 3.0);
  EXPECT_NEAR(GoalValue({GoalType::kSettlingTime, true, 10.0, 1}, late, c), 12.8, 1e-12);
}

TEST(TuningGoals, RotorForcesAreMetInsideTheBandOnly) {
  const Metrics m = HandMadeMetrics();  // demanded forces in [1, 9] N
  const GoalContext c{UnitScales(1), 0.02};
  TuningGoal band{GoalType::kRotorForces, true};
  band.min_n = 0.0;
  band.max_n = 10.0;
  EXPECT_NEAR(GoalValue(band, m, c), 0.8, 1e-12);  // 4 N from the centre of a 5 N half-width
  band.max_n = 8.0;                                 // 9 N demanded: outside
  EXPECT_NEAR(GoalValue(band, m, c), 5.0 / 4.0, 1e-12);
  EXPECT_GT(GoalValue(band, m, c), 1.0);
}

TEST(TuningGoals, DefaultScalesOfTheSeedPlant) {
  const auto plant = models::AerialManipulatorParameters::Seed();
  const NormalisationScales s = NormalisationScales::Default(plant);
  ASSERT_TRUE(s.IsValid(3, nullptr));
  // Table 5.1: m = 2 + 3 x 0.1 kg, l = 0.1 m, gamma_d / gamma_t = 7.5e-7 / 3.13e-5,
  // f_max defaults to the total weight, links 0.1 m and 0.1 kg.
  const double weight = 2.3 * 9.81;
  EXPECT_NEAR(s.rate[0], weight, 1e-9);
  EXPECT_NEAR(s.rate[1], 0.1 * weight, 1e-9);
  EXPECT_NEAR(s.rate[3], 2 * 7.5e-7 / 3.13e-5 * weight, 1e-12);
  // Joint 1 holds links at 0.05, 0.15, 0.25 m; joint 3 one link at 0.05 m.
  EXPECT_NEAR(s.rate[4], 0.1 * 9.81 * (0.05 + 0.15 + 0.25), 1e-12);
  EXPECT_NEAR(s.rate[6], 0.1 * 9.81 * 0.05, 1e-12);
  EXPECT_NEAR(s.error[0], 0.1, 0.0);
  EXPECT_NEAR(s.error[6], 2 * kDeg, 1e-15);
}

TEST(TuningGoals, BadGoalsAreRejectedNamingTheField) {
  EXPECT_THROW(ParseGoalType("speed", "tuning.goals[0].type"), std::invalid_argument);
  try {
    TuningGoal{GoalType::kOvershoot, true, -1.0}.Validate(3, "tuning.goals[2]");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("tuning.goals[2]"), std::string::npos);
  }
  EXPECT_THROW((TuningGoal{GoalType::kSettlingTime, true, 1.0, 4}.Validate(3, "g")), std::invalid_argument);
}

}  // namespace
}  // namespace sera::tuning
