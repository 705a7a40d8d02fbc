#include "sera/solvers/variation.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "sera/solvers/random_stream.h"

namespace sera::solvers {
namespace {

// Unbounded SBX distribution function of the spread factor (Deb & Agrawal
// 1995): F(b) = b^(eta+1)/2 for b <= 1, 1 - b^-(eta+1)/2 above.
double SbxCdf(double b, double eta) {
  return b <= 1.0 ? 0.5 * std::pow(b, eta + 1.0) : 1.0 - 0.5 * std::pow(b, -(eta + 1.0));
}

// Fraction of the (sorted) samples that are <= t.
double EmpiricalCdf(const std::vector<double>& sorted, double t) {
  const auto count = std::upper_bound(sorted.begin(), sorted.end(), t) - sorted.begin();
  return static_cast<double>(count) / static_cast<double>(sorted.size());
}

TEST(SbxVariable, SpreadFactorsFollowTheTruncatedSbxDistribution) {
  // Asymmetric parents so that both truncations differ: beta_max1 = 1.5,
  // beta_max2 = 3.5.
  const double y1 = 0.1, y2 = 0.5, lower = 0.0, upper = 1.0;
  for (double eta : {2.0, 20.0}) {
    RandomStream rng(11, static_cast<std::uint64_t>(eta), 0);
    std::vector<double> beta1, beta2;
    const int samples = 200000;
    for (int k = 0; k < samples; ++k) {
      const SbxPair c = SbxVariable(y1, y2, lower, upper, eta, rng.Uniform01());
      ASSERT_GE(c.low, lower);
      ASSERT_LE(c.high, upper);
      ASSERT_LE(c.low, c.high);
      beta1.push_back((y1 + y2 - 2.0 * c.low) / (y2 - y1));
      beta2.push_back((2.0 * c.high - y1 - y2) / (y2 - y1));
    }
    std::sort(beta1.begin(), beta1.end());
    std::sort(beta2.begin(), beta2.end());
    const double max1 = 1.0 + 2.0 * (y1 - lower) / (y2 - y1);
    const double max2 = 1.0 + 2.0 * (upper - y2) / (y2 - y1);
    for (double b : {0.2, 0.5, 0.8, 0.95, 1.0, 1.05, 1.2, 1.4, 2.0, 3.0}) {
      const double expected1 = std::min(1.0, SbxCdf(b, eta) / SbxCdf(max1, eta));
      const double expected2 = std::min(1.0, SbxCdf(b, eta) / SbxCdf(max2, eta));
      // 200 000 samples: the standard error is below 0.0012.
      EXPECT_NEAR(EmpiricalCdf(beta1, b), expected1, 0.005) << "eta " << eta << " b " << b;
      EXPECT_NEAR(EmpiricalCdf(beta2, b), expected2, 0.005) << "eta " << eta << " b " << b;
    }
    EXPECT_LE(beta1.back(), max1 + 1e-12);
    EXPECT_LE(beta2.back(), max2 + 1e-12);
  }
}

TEST(SbxCrossover, ChildrenStayInBoundsEvenWithParentsOnTheBounds) {
  RandomStream rng(3, 0, 0);
  const int n = 8;
  Eigen::VectorXd lower(n), upper(n);
  lower << 0, -5, -1e-3, 10, 0, 0, -100, 2;
  upper << 1, 5, 1e-3, 10.5, 50, 50, 100, 2;  // last variable fixed
  Eigen::VectorXd p1(n), p2(n), c1(n), c2(n);
  for (int trial = 0; trial < 20000; ++trial) {
    for (int i = 0; i < n; ++i) {
      const double u = rng.Uniform01();
      // A third of the parents sit exactly on a bound.
      p1[i] = u < 0.17 ? lower[i] : (u < 0.34 ? upper[i] : lower[i] + (upper[i] - lower[i]) * rng.Uniform01());
      p2[i] = lower[i] + (upper[i] - lower[i]) * rng.Uniform01();
    }
    const double eta = trial % 2 ? 0.5 : 20.0;
    SbxCrossover(p1, p2, lower, upper, 1.0, eta, &rng, c1, c2);
    ASSERT_TRUE((c1.array() >= lower.array()).all() && (c1.array() <= upper.array()).all());
    ASSERT_TRUE((c2.array() >= lower.array()).all() && (c2.array() <= upper.array()).all());
    ASSERT_TRUE(c1.allFinite() && c2.allFinite());
  }
}

TEST(SbxCrossover, CrossesEachVariableWithProbabilityOneHalfWhenPairCrosses) {
  RandomStream rng(5, 0, 0);
  const int n = 20;
  const Eigen::VectorXd lower = Eigen::VectorXd::Zero(n);
  const Eigen::VectorXd upper = Eigen::VectorXd::Ones(n);
  Eigen::VectorXd p1 = Eigen::VectorXd::Constant(n, 0.3);
  Eigen::VectorXd p2 = Eigen::VectorXd::Constant(n, 0.7);
  Eigen::VectorXd c1(n), c2(n);
  int changed = 0, total = 0;
  for (int trial = 0; trial < 5000; ++trial) {
    SbxCrossover(p1, p2, lower, upper, 0.9, 20.0, &rng, c1, c2);
    for (int i = 0; i < n; ++i) {
      changed += (c1[i] != p1[i] && c1[i] != p2[i]) ? 1 : 0;
      ++total;
    }
  }
  // Expected fraction 0.9 * 0.5 = 0.45.
  EXPECT_NEAR(static_cast<double>(changed) / total, 0.45, 0.01);
  SbxCrossover(p1, p2, lower, upper, 0.0, 20.0, &rng, c1, c2);
  EXPECT_EQ(c1, p1);
  EXPECT_EQ(c2, p2);
}

TEST(PolynomialMutationVariable, FollowsItsBoundedDistribution) {
  const double lower = -1.0, upper = 3.0, y = 0.2;  // delta1 = 0.3, delta2 = 0.7
  const double range = upper - lower;
  for (double eta : {5.0, 20.0}) {
    RandomStream rng(9, static_cast<std::uint64_t>(eta), 0);
    std::vector<double> values;
    for (int k = 0; k < 200000; ++k) {
      const double v = PolynomialMutationVariable(y, lower, upper, eta, rng.Uniform01());
      ASSERT_GE(v, lower);
      ASSERT_LE(v, upper);
      values.push_back(v);
    }
    std::sort(values.begin(), values.end());
    const double a = std::pow(1.0 - (y - lower) / range, eta + 1.0);
    const double b = std::pow(1.0 - (upper - y) / range, eta + 1.0);
    for (double t : {-0.9, -0.5, -0.2, 0.0, 0.1, 0.19}) {
      const double expected = (std::pow(1.0 - (y - t) / range, eta + 1.0) - a) / (2.0 * (1.0 - a));
      EXPECT_NEAR(EmpiricalCdf(values, t), expected, 0.005) << "eta " << eta << " t " << t;
    }
    for (double t : {0.21, 0.3, 0.6, 1.0, 2.0, 2.9}) {
      const double above = (std::pow(1.0 - (t - y) / range, eta + 1.0) - b) / (2.0 * (1.0 - b));
      EXPECT_NEAR(1.0 - EmpiricalCdf(values, t), above, 0.005) << "eta " << eta << " t " << t;
    }
  }
}

TEST(PolynomialMutation, MutatesEachVariableWithItsProbabilityAndStaysInBounds) {
  RandomStream rng(13, 0, 0);
  const int n = 27;
  const Eigen::VectorXd lower = Eigen::VectorXd::Zero(n);
  const Eigen::VectorXd upper = Eigen::VectorXd::Constant(n, 50.0);
  int changed = 0, total = 0;
  for (int trial = 0; trial < 4000; ++trial) {
    Eigen::VectorXd x(n);
    // Every third vector sits on the bounds, where half of the draws push
    // outwards and leave the value in place; count only interior vectors.
    const bool on_bounds = trial % 3 == 0;
    for (int i = 0; i < n; ++i) x[i] = on_bounds ? (i % 2 ? 50.0 : 0.0) : 50.0 * rng.Uniform01();
    const Eigen::VectorXd before = x;
    PolynomialMutation(lower, upper, 0.33, 20.0, &rng, x);
    ASSERT_TRUE((x.array() >= 0.0).all() && (x.array() <= 50.0).all());
    if (on_bounds) continue;
    for (int i = 0; i < n; ++i) changed += x[i] != before[i] ? 1 : 0;
    total += n;
  }
  EXPECT_NEAR(static_cast<double>(changed) / total, 0.33, 0.01);
  // A fixed variable (lower == upper) never moves.
  Eigen::VectorXd fixed = Eigen::VectorXd::Constant(1, 2.0);
  PolynomialMutation(fixed, fixed, 1.0, 20.0, &rng, fixed);
  EXPECT_EQ(fixed[0], 2.0);
}

TEST(RandomStream, SameKeysGiveSameNumbersAndUniformIntIsInRange) {
  RandomStream a(42, 3, 7), b(42, 3, 7), c(42, 3, 8), d(43, 3, 7);
  bool differs_c = false, differs_d = false;
  for (int k = 0; k < 100; ++k) {
    const std::uint64_t va = a.Next();
    EXPECT_EQ(va, b.Next());
    differs_c |= va != c.Next();
    differs_d |= va != d.Next();
  }
  EXPECT_TRUE(differs_c);
  EXPECT_TRUE(differs_d);
  std::vector<int> counts(7, 0);
  for (int k = 0; k < 70000; ++k) {
    const std::uint64_t i = a.UniformInt(7);
    ASSERT_LT(i, 7u);
    ++counts[i];
  }
  for (int count : counts) EXPECT_NEAR(count, 10000, 400);
  for (int k = 0; k < 1000; ++k) {
    const double u = a.Uniform01();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
  }
}

}  // namespace
}  // namespace sera::solvers
