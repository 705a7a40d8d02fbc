#include "sera/models/angles.h"

#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

namespace sera::models {
namespace {

// Bitwise equality: the fast path must return std::remainder's value, sign of
// zero included, not merely a close one.
bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

TEST(WrapToPi, EqualsRemainderBitForBitAtTheEdgesAndBeyond) {
  const double pi = std::numbers::pi, inf = std::numeric_limits<double>::infinity();
  std::vector<double> values = {0.0, -0.0, 1e-300, -1e-300, 1.0, -2.5, pi, -pi, 2 * pi, -2 * pi, 3 * pi, -3 * pi,
                                1e6, -1e6, 1e300, inf, -inf};
  for (double edge : {pi, -pi, 2 * pi, -2 * pi, 3 * pi})
    for (double toward : {inf, -inf}) {
      double v = edge;
      for (int k = 0; k < 4; ++k) values.push_back(v = std::nextafter(v, toward));
    }
  for (double x : values)
    EXPECT_TRUE(SameBits(WrapToPi(x), std::remainder(x, 2.0 * pi))) << "x = " << x;
  EXPECT_TRUE(std::isnan(WrapToPi(std::numeric_limits<double>::quiet_NaN())));
}

TEST(WrapToPi, EqualsRemainderOnAGridOverManyTurns) {
  for (int i = -20000; i <= 20000; ++i) {
    const double x = i * 1.0e-3 * std::numbers::pi + 1e-9 * (i % 7);
    ASSERT_TRUE(SameBits(WrapToPi(x), std::remainder(x, 2.0 * std::numbers::pi))) << "x = " << x;
  }
}

TEST(AngleError, TakesTheShorterWayRound) {
  EXPECT_NEAR(AngleError(170 * kDeg, -170 * kDeg), -20 * kDeg, 1e-12);
  EXPECT_NEAR(AngleError(-170 * kDeg, 170 * kDeg), 20 * kDeg, 1e-12);
  EXPECT_NEAR(AngleError(0.3, 0.1), 0.2, 1e-15);
}

}  // namespace
}  // namespace sera::models
