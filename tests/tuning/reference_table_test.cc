// The tabulated references are Scenario::Sample at t_k = k T_s bit for bit,
// through the approach blend and after it, and a scenario too long to
// tabulate is computed on the spot with the same values.
#include "sera/tuning/reference_table.h"

#include <gtest/gtest.h>

namespace sera::tuning {
namespace {

void ExpectSameBits(const ReferenceSample& a, const ReferenceSample& b, int k) {
  for (int i = 0; i < 3; ++i) {
    ASSERT_EQ(a.position[i], b.position[i]) << "k " << k;
    ASSERT_EQ(a.velocity[i], b.velocity[i]) << "k " << k;
    ASSERT_EQ(a.acceleration[i], b.acceleration[i]) << "k " << k;
  }
  ASSERT_EQ(a.yaw, b.yaw) << "k " << k;
  ASSERT_EQ(a.yaw_rate, b.yaw_rate) << "k " << k;
  ASSERT_EQ(a.joints, b.joints) << "k " << k;
  ASSERT_EQ(a.joint_rates, b.joint_rates) << "k " << k;
}

TEST(ReferenceTable, EverySampleIsTheScenarioAtThatTime) {
  Scenario s = Scenario::Seed(3);
  s.approach_s = 2.5;  // the blend as well as the path
  s.yaw_reference = {0.1, 0.3, 0.7, 0.2};
  const ReferenceTable table(s);
  ASSERT_TRUE(table.tabulated());
  ReferenceSample tabulated, computed;
  for (int k = 0; k <= s.num_samples(); ++k) {
    table.Sample(k, &tabulated);
    s.Sample(k * s.sample_time_s, &computed);
    ExpectSameBits(tabulated, computed, k);
  }
}

TEST(ReferenceTable, AScenarioTooLongToTabulateIsComputedOnTheSpot) {
  Scenario s = Scenario::Seed(2);
  s.sample_time_s = 0.01;
  s.duration_s = 2500.0;  // 250,000 samples
  const ReferenceTable table(s);
  EXPECT_FALSE(table.tabulated());
  ReferenceSample tabulated, computed;
  for (int k : {0, 1, 12345, 250000}) {
    table.Sample(k, &tabulated);
    s.Sample(k * s.sample_time_s, &computed);
    ExpectSameBits(tabulated, computed, k);
  }
}

}  // namespace
}  // namespace sera::tuning
