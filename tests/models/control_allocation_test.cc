// Control allocation: known answers worked by hand for the "+" mixing (5.18)
// with l = 0.25 m, c = 0.02 m and the band [0, 10] N, where
//   f1 = fz/4 - mu_theta/(2l) + mu_psi/(4c)    f2 = fz/4 + mu_phi/(2l) - mu_psi/(4c)
//   f3 = fz/4 + mu_theta/(2l) + mu_psi/(4c)    f4 = fz/4 - mu_phi/(2l) - mu_psi/(4c),
// and invariants on random demands.
#include "sera/models/control_allocation.h"

#include <cmath>
#include <limits>
#include <random>

#include "sera/models/yaw_range.h"

#include <gtest/gtest.h>

namespace sera::models {
namespace {

constexpr double kArmM = 0.25, kMomentM = 0.02;

ControlAllocator Priority() { return ControlAllocator(RotorMixing(kArmM, kMomentM), {0.0, 10.0}, AllocationMode::kPriority); }
ControlAllocator Clip() { return ControlAllocator(RotorMixing(kArmM, kMomentM), {0.0, 10.0}, AllocationMode::kClip); }

void ExpectForces(const Eigen::Vector4d& f, const Eigen::Vector4d& expected) {
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(f[i], expected[i], 1e-9) << "rotor " << i + 1;
}

TEST(ControlAllocation, DemandInsideTheBandIsReproducedExactly) {
  const Eigen::Vector4d w(20.0, 0.3, -0.2, 0.01);  // f = [5.525, 5.475, 4.725, 4.275]
  for (const ControlAllocator& a : {Priority(), Clip()}) {
    const Allocation out = a.Allocate(w);
    EXPECT_FALSE(out.saturated);
    EXPECT_EQ(out.forces, a.mixing().RotorForces(w));  // bit for bit
    ExpectForces(out.forces, {5.525, 5.475, 4.725, 4.275});
  }
}

TEST(ControlAllocation, TooMuchThrustGivesUpThrustAndKeepsRoll) {
  // fz 38, mu_phi 0.5: f* = [9.5, 10.5, 9.5, 8.5]. Roll needs f2 - f4 = 2, so
  // the collective drops to 9: f = [9, 10, 9, 8], fz 36, mu_phi kept.
  const Eigen::Vector4d w(38.0, 0.5, 0.0, 0.0);
  const Allocation p = Priority().Allocate(w);
  EXPECT_TRUE(p.saturated);
  ExpectForces(p.forces, {9.0, 10.0, 9.0, 8.0});
  const Eigen::Vector4d produced = Priority().mixing().Wrench(p.forces);
  EXPECT_NEAR(produced[1], 0.5, 1e-9);
  EXPECT_NEAR(produced[0], 36.0, 1e-9);
  // Clipping each rotor loses a quarter of the roll instead: f2 - f4 = 1.5.
  const Allocation c = Clip().Allocate(w);
  ExpectForces(c.forces, {9.5, 10.0, 9.5, 8.5});
  EXPECT_NEAR(Clip().mixing().Wrench(c.forces)[1], 0.375, 1e-9);
}

TEST(ControlAllocation, YawIsGivenUpBeforeThrust) {
  // fz 36 (9 per rotor), mu_psi 0.16 (y = 2): f* = [11, 7, 11, 7]. Thrust
  // stays; yaw is halved: f = [10, 8, 10, 8], mu_psi 0.08.
  const Allocation p = Priority().Allocate({36.0, 0.0, 0.0, 0.16});
  ExpectForces(p.forces, {10.0, 8.0, 10.0, 8.0});
  EXPECT_NEAR(p.yaw_fraction, 0.5, 1e-9);
  const Eigen::Vector4d produced = Priority().mixing().Wrench(p.forces);
  EXPECT_NEAR(produced[0], 36.0, 1e-9);
  EXPECT_NEAR(produced[3], 0.08, 1e-9);
}

TEST(ControlAllocation, YawAloneBeyondTheBandKeepsThrust) {
  // fz 20, mu_psi 0.48 (y = 6): f* = [11, -1, 11, -1]; k = 5/6 gives [10, 0, 10, 0].
  const Allocation p = Priority().Allocate({20.0, 0.0, 0.0, 0.48});
  ExpectForces(p.forces, {10.0, 0.0, 10.0, 0.0});
  EXPECT_NEAR(p.yaw_fraction, 5.0 / 6.0, 1e-9);
}

TEST(ControlAllocation, RollBeyondTheBandIsScaledAndThrustCentred) {
  // mu_phi 3 needs f2 - f4 = 12 > 10: roll scaled by s = 10/12, and the
  // collective must then be 5 whatever was asked (16 N here): [5, 10, 5, 0].
  const Allocation p = Priority().Allocate({16.0, 3.0, 0.0, 0.0});
  EXPECT_NEAR(p.roll_pitch_fraction, 10.0 / 12.0, 1e-9);
  ExpectForces(p.forces, {5.0, 10.0, 5.0, 0.0});
  EXPECT_NEAR(Priority().mixing().Wrench(p.forces)[1], 2.5, 1e-9);
}

TEST(ControlAllocation, RandomDemandsStayInTheBandAndKeepTheirPriorities) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> fz(-10.0, 60.0), mu(-3.0, 3.0), yaw(-0.5, 0.5);
  const ControlAllocator a = Priority();
  for (int trial = 0; trial < 20000; ++trial) {
    const Eigen::Vector4d w(fz(rng), mu(rng), mu(rng), yaw(rng));
    const Allocation out = a.Allocate(w);
    ASSERT_GE(out.forces.minCoeff(), 0.0) << trial;
    ASSERT_LE(out.forces.maxCoeff(), 10.0) << trial;
    const Eigen::Vector4d produced = a.mixing().Wrench(out.forces);
    // Roll and pitch in the demanded direction, scaled by s; yaw by k in [0, 1].
    EXPECT_NEAR(produced[1], out.roll_pitch_fraction * w[1], 1e-7) << trial;
    EXPECT_NEAR(produced[2], out.roll_pitch_fraction * w[2], 1e-7) << trial;
    EXPECT_GE(out.yaw_fraction, -1e-12);
    EXPECT_LE(out.yaw_fraction, 1.0 + 1e-12);
    // When roll and pitch fit (s = 1) and the thrust is met, only yaw was given up.
    if (out.roll_pitch_fraction == 1.0 && std::abs(produced[0] - w[0]) < 1e-9) {
      EXPECT_LE(std::abs(produced[3]), std::abs(w[3]) + 1e-12);
    }
  }
}

// The bisection's feasibility test (YawPairs) decides exactly as the scalar
// YawRange on random demands, on degenerate ones (no yaw, no roll or pitch,
// equal rotors) and on non-finite parts, at random fractions and at those a
// bisection visits; and the priority allocation's s is the one a plain
// 60-step bisection on YawRange gives, bit for bit. Near where a bisection
// ends (within a few ulps) YawPairs' products cannot decide and its
// divisions do; a subnormal or huge yaw difference takes the divisions only.
TEST(ControlAllocation, TheBisectionsFeasibilityTestDecidesAsYawRange) {
  const RotorMixing mixing(kArmM, kMomentM);
  std::mt19937_64 rng(41);
  std::uniform_real_distribution<double> fz(0.0, 60.0), mu(-3.0, 3.0), yaw(-0.5, 0.5), unit(0.0, 1.0);
  const double inf = std::numeric_limits<double>::infinity(), nan = std::numeric_limits<double>::quiet_NaN();
  int empty = 0, decisions = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    Eigen::Vector4d w(fz(rng), mu(rng), mu(rng), yaw(rng));
    if (trial % 7 == 1) w[3] = 0.0;             // every y_i = 0
    if (trial % 7 == 2) w[1] = w[2] = 0.0;      // every a_i = 0
    if (trial % 7 == 3) w[2] = 0.0, w[3] = w[1] * 0.01;
    allocation::Parts p;
    p.a = mixing.RotorForces(Eigen::Vector4d(0.0, w[1], w[2], 0.0));
    p.y = mixing.RotorForces(Eigen::Vector4d(0.0, 0.0, 0.0, w[3]));
    p.t0 = 0.25 * w[0];
    p.lo = 0.0;
    p.hi = trial % 5 == 0 ? 2.0 : 10.0;
    if (trial == 11) p.a[2] = inf;
    if (trial == 12) p.y[1] = -inf;
    if (trial == 13) p.a[0] = nan;
    if (trial == 14) p.y[3] = nan;
    if (trial == 15) p.y[0] = 1e-310, p.y[1] = p.y[2] = p.y[3] = 0.0;  // a subnormal d: no reciprocal
    if (trial == 16) p.y[2] = 1e303;                                   // a huge d: no reciprocal
    const allocation::YawPairs pairs(p);
    double feasible = 0.0, infeasible = 1.0;
    for (int k = 0; k < 80; ++k) {
      const double s = k < 20 ? unit(rng) : 0.5 * (feasible + infeasible);
      const bool scalar = allocation::YawRange(p, s).empty();
      ASSERT_EQ(pairs.Empty(s), scalar) << "trial " << trial << ", s " << s;
      ASSERT_EQ(pairs.EmptyByDivision(s), scalar) << "trial " << trial << ", s " << s;
      if (k >= 20) (scalar ? infeasible : feasible) = s;
      empty += scalar ? 1 : 0;
      ++decisions;
    }
    // Within a few ulps of where the bisection ended (the products' bound
    // cannot decide there: the divisions do).
    double above = feasible, below = feasible;
    for (int k = 0; k < 6; ++k, above = std::nextafter(above, 2.0), below = std::nextafter(below, -1.0))
      for (double at : {above, below})
        ASSERT_EQ(pairs.Empty(at), allocation::YawRange(p, at).empty()) << "trial " << trial << ", s " << at;
    // The allocator's s against a plain bisection (only where it bisects).
    if (trial % 7 == 0 && allocation::YawRange(p, 1.0).empty() && std::isfinite(p.a.sum() + p.y.sum())) {
      const ControlAllocator allocator(mixing, {p.lo, p.hi}, AllocationMode::kPriority);
      double f = 0.0, i = 1.0;
      for (int it = 0; it < 60; ++it) {
        const double mid = 0.5 * (f + i);
        (allocation::YawRange(p, mid).empty() ? i : f) = mid;
      }
      ASSERT_EQ(allocator.Allocate(w).roll_pitch_fraction, f) << "trial " << trial;
    }
  }
  // Both answers occur often enough for the comparison to mean something.
  EXPECT_GT(empty, decisions / 10);
  EXPECT_LT(empty, decisions - decisions / 10);
}

// Near the end of a bisection the products YawPairs tries first can decide
// otherwise than the divisions (about 1 % of parts, found on random ones:
// a test with products alone fails here); YawPairs' bound leaves those
// decisions to its divisions. Random parts (any a, y), the bisection's end
// and 8 ulps either side of it.
TEST(ControlAllocation, TheBisectionsFeasibilityTestDecidesAsYawRangeWithinUlpsOfTheBoundary) {
  std::mt19937_64 rng(43);
  std::uniform_real_distribution<double> part(-3.0, 3.0), band(1.0, 10.0);
  int bisected = 0;
  for (int trial = 0; trial < 5000; ++trial) {
    allocation::Parts p;
    for (int i = 0; i < 4; ++i) p.a[i] = part(rng), p.y[i] = part(rng);
    p.t0 = 0.0, p.lo = 0.0, p.hi = band(rng);
    if (!allocation::YawRange(p, 1.0).empty() || allocation::YawRange(p, 0.0).empty()) continue;
    ++bisected;
    const allocation::YawPairs pairs(p);
    double feasible = 0.0, infeasible = 1.0;
    for (int it = 0; it < 60; ++it) {
      const double mid = 0.5 * (feasible + infeasible);
      if (mid == feasible || mid == infeasible) break;
      (allocation::YawRange(p, mid).empty() ? infeasible : feasible) = mid;
    }
    double at = feasible;
    for (int k = 0; k < 8; ++k) at = std::nextafter(at, -1.0);
    for (int k = 0; k <= 16; ++k, at = std::nextafter(at, 2.0))
      ASSERT_EQ(pairs.Empty(at), allocation::YawRange(p, at).empty()) << "trial " << trial << ", s " << at;
  }
  EXPECT_GT(bisected, 1000);
}

TEST(ControlAllocation, NamesAndBandAreChecked) {
  EXPECT_EQ(ParseAllocationMode("priority", "controller.allocation"), AllocationMode::kPriority);
  EXPECT_EQ(ParseAllocationMode("clip", "controller.allocation"), AllocationMode::kClip);
  try {
    ParseAllocationMode("mix", "controller.allocation");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("controller.allocation: unknown allocation 'mix'"), std::string::npos);
  }
  EXPECT_THROW(ControlAllocator(RotorMixing(kArmM, kMomentM), {5.0, 5.0}, AllocationMode::kPriority), std::invalid_argument);
  EXPECT_THROW(ControlAllocator(RotorMixing(kArmM, kMomentM), {-1.0, 5.0}, AllocationMode::kPriority), std::invalid_argument);
  EXPECT_THROW(ControlAllocator(RotorMixing(kArmM, kMomentM), {0.0, NAN}, AllocationMode::kPriority), std::invalid_argument);
}

}  // namespace
}  // namespace sera::models
