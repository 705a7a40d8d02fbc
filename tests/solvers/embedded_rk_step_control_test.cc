// The step-size factor skips pow only where the clamp decides: for every
// error, its bounded factor is bit-identical to clamping 0.9 err^exponent
// (the control as Hairer, Nørsett & Wanner state it), for the exponents of
// every pair the integrators offer and a few more.
#include "sera/solvers/embedded_rk_step_control.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <random>
#include <vector>

#include <gtest/gtest.h>

namespace sera::solvers::embedded_rk {
namespace {

std::uint64_t Bits(double v) {
  std::uint64_t b;
  std::memcpy(&b, &v, sizeof b);
  return b;
}

// Errors log-uniform over 1e-300..1e300, zero, one, and the doubles next to
// where the clamped factor 0.9 err^e reaches 0.2, 1 and 5 (found here by
// bisection on the clamped formula, not from StepFactor).
std::vector<double> Errors(double exponent) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> decade(-300.0, 300.0);
  std::vector<double> errs = {0.0, 1.0, 1e-300, 1e300, 1e10};
  for (int i = 0; i < 200000; ++i) errs.push_back(std::pow(10.0, decade(rng)));
  for (double bound : {0.2, 1.0, 5.0}) {
    double lo = 1e-300, hi = 1e300;  // 0.9 lo^e > bound >= 0.9 hi^e
    for (int k = 0; k < 4000 && std::nextafter(lo, hi) < hi; ++k) {
      const double mid = std::sqrt(lo) * std::sqrt(hi);
      const double m = mid > lo && mid < hi ? mid : std::nextafter(lo, hi);
      (0.9 * std::pow(m, exponent) > bound ? lo : hi) = m;
    }
    double e = lo;
    for (int k = 0; k < 64; ++k) e = std::nextafter(e, 0.0);
    for (int k = 0; k < 128; ++k, e = std::nextafter(e, 2.0 * hi)) errs.push_back(e);
  }
  return errs;
}

TEST(StepFactor, BoundedFactorIsTheClampedPowForEveryError) {
  for (int order = 1; order <= 8; ++order) {
    const double exponent = -1.0 / (order + 1);
    const StepFactor factors(exponent);
    int accepted = 0, rejected = 0;
    for (double err : Errors(exponent)) {
      const double unbounded = 0.9 * std::pow(err, exponent);
      if (err <= 1.0) {
        for (bool rejected_last : {false, true}) {
          const double expected = std::clamp(unbounded, 0.2, rejected_last ? 1.0 : 5.0);
          ASSERT_EQ(Bits(factors.Accepted(err, rejected_last)), Bits(expected))
              << "order " << order << " err " << err << " rejected_last " << rejected_last;
        }
        ++accepted;
      } else {
        ASSERT_EQ(Bits(factors.Rejected(err)), Bits(std::clamp(unbounded, 0.2, 0.9)))
            << "order " << order << " err " << err;
        ++rejected;
      }
    }
    EXPECT_GT(accepted, 1000);
    EXPECT_GT(rejected, 1000);
  }
}

TEST(StepFactor, StepsFollowTheFactor) {
  const StepFactor factors(-0.2);
  // An error of 1e-6 would grow the step 14-fold: capped at 5, or at 1 right
  // after a rejection; a stretched step never proposes less than h.
  EXPECT_EQ(StepAfterAccept(0.01, 0.02, factors.Accepted(1e-6, false), false), 0.01 * 5.0);
  EXPECT_EQ(StepAfterAccept(0.01, 0.02, factors.Accepted(1e-6, true), false), 0.01);
  EXPECT_EQ(StepAfterAccept(0.01, 0.02, factors.Accepted(1e-6, true), true), 0.02);
  // An error of 1e6 cuts to a fifth; 32 to 0.9 * 32^-0.2 = 0.45.
  EXPECT_EQ(StepAfterReject(0.01, factors.Rejected(1e6)), 0.01 * 0.2);
  EXPECT_DOUBLE_EQ(StepAfterReject(0.01, factors.Rejected(32.0)), 0.01 * 0.45);
}

}  // namespace
}  // namespace sera::solvers::embedded_rk
