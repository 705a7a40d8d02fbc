// The reward, features and failure rule of the payload task's MDP (§2.4.2).
#include "sera/learning/payload_task_reward.h"

#include <cmath>
#include <string>

#include <gtest/gtest.h>

namespace sera::learning {
namespace {

PayloadTaskState At(double z) {
  PayloadTaskState s;
  s.altitude_m = z;
  s.position_error_m = {0.0, 0.0, z - 0.3};
  return s;
}

TEST(PayloadReward, WeighsTheSquaredErrorsByBeta) {
  PayloadRewardParameters p;
  PayloadTaskState s = At(0.32);
  s.end_effector_error_m = {0.03, 0.0, 0.04};
  EXPECT_NEAR(PayloadReward(s, p), -10000 * 0.0004 - 800 * 0.0025, 1e-9);
}

TEST(PayloadReward, TheFloorAppliesBelowItsTolerance) {
  PayloadRewardParameters p;  // floor 0.3 - 0.01
  EXPECT_NEAR(PayloadReward(At(0.2999), p), -10000 * 1e-8, 1e-12);
  EXPECT_FALSE(IsPayloadFailure(At(0.2999), PayloadReward(At(0.2999), p), p));
  const double below = PayloadReward(At(0.289), p);
  EXPECT_NEAR(below, -10000 * 0.011 * 0.011 + 50 * -10000, 1e-6);
  EXPECT_TRUE(IsPayloadFailure(At(0.289), below, p));
  p.floor_tolerance_m = 0.0;  // the literal floor: any dip fails
  EXPECT_TRUE(IsPayloadFailure(At(0.2999), PayloadReward(At(0.2999), p), p));
}

TEST(PayloadReward, LargeDeviationsAndTiltAreFailures) {
  PayloadRewardParameters p;
  PayloadTaskState far = At(0.3);
  far.position_error_m = {1.01, 0.0, 0.0};  // 10000 * 1.0201 > 10000
  EXPECT_TRUE(IsPayloadFailure(far, PayloadReward(far, p), p));
  far.position_error_m = {0.99, 0.0, 0.0};
  EXPECT_FALSE(IsPayloadFailure(far, PayloadReward(far, p), p));
  PayloadTaskState tilted = At(0.3);
  tilted.pitch_rad = -61.0 * 3.14159265358979323846 / 180.0;
  EXPECT_TRUE(IsPayloadFailure(tilted, PayloadReward(tilted, p), p));
  tilted.pitch_rad = 0.0;
  tilted.roll_rad = 59.0 * 3.14159265358979323846 / 180.0;
  EXPECT_FALSE(IsPayloadFailure(tilted, PayloadReward(tilted, p), p));
}

TEST(PayloadFeatures, AreTheSquaredNormsWithABias) {
  PayloadRewardParameters p;
  PayloadTaskState s = At(0.31);
  s.velocity_mps = {0.1, 0.2, 0.0};
  s.end_effector_error_m = {0.0, 0.3, 0.0};
  s.end_effector_velocity_mps = {0.0, 0.0, 2.0};
  const std::vector<double> f = PayloadFeatures(s, p);
  ASSERT_EQ(f.size(), 5u);
  EXPECT_EQ(f[0], 1.0);
  EXPECT_NEAR(f[1], 1e-4, 1e-15);
  EXPECT_NEAR(f[2], 0.05, 1e-15);
  EXPECT_NEAR(f[3], 0.09, 1e-15);
  EXPECT_NEAR(f[4], 4.0, 1e-15);
  p.bias_feature = false;
  EXPECT_EQ(PayloadFeatures(s, p).size(), 4u);
  EXPECT_EQ(PayloadFeatureCount(p), 4);
}

TEST(PayloadRewardParameters, RejectsANegativeTolerance) {
  PayloadRewardParameters p;
  p.floor_tolerance_m = -0.01;
  std::string why;
  EXPECT_FALSE(p.IsValid(&why));
  EXPECT_NE(why.find("floor_tolerance"), std::string::npos);
}

}  // namespace
}  // namespace sera::learning
