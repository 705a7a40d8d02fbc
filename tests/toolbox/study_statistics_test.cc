// Statistics of a study against published values and hand computations.
#include "sera/toolbox/study/study_statistics.h"

#include <limits>
#include <stdexcept>

#include <cmath>

#include <gtest/gtest.h>

#include "sera/solvers/random_stream.h"

namespace sera::toolbox {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

TEST(SummarizeSample, HandComputedMomentsAndType7Quartiles) {
  // sd: sqrt((9 + 4 + 1 + 0 + 36) / 4); quartiles at order positions 1 and 3.
  const SampleSummary s = SummarizeSample({10, 2, 3, 1, 4});
  EXPECT_EQ(s.n, 5);
  EXPECT_DOUBLE_EQ(s.mean, 4.0);
  EXPECT_NEAR(s.sd, 3.5355339059327378, 1e-15);
  EXPECT_DOUBLE_EQ(s.median, 3.0);
  EXPECT_DOUBLE_EQ(s.q1, 2.0);
  EXPECT_DOUBLE_EQ(s.q3, 4.0);
  // R: quantile(1:4) = 1, 1.75, 2.5, 3.25, 4.
  const SampleSummary e = SummarizeSample({4, 3, 2, 1});
  EXPECT_DOUBLE_EQ(e.q1, 1.75);
  EXPECT_DOUBLE_EQ(e.median, 2.5);
  EXPECT_DOUBLE_EQ(e.q3, 3.25);
  EXPECT_DOUBLE_EQ(e.iqr(), 1.5);
  EXPECT_DOUBLE_EQ(SummarizeSample({7}).sd, 0.0);
}

TEST(SummarizeSample, InfiniteValuesKeepExactOrderStatistics) {
  // Two of three seeds with an empty front (IGD inf): the median is inf, not NaN.
  const SampleSummary s = SummarizeSample({0.5, kInf, kInf});
  EXPECT_EQ(s.median, kInf);
  EXPECT_EQ(s.q3, kInf);
  EXPECT_DOUBLE_EQ(s.min, 0.5);
  // Type 7: q1 = 0.5 + 0.5 (inf - 0.5) = inf.
  EXPECT_EQ(s.q1, kInf);
  const SampleSummary t = SummarizeSample({0.5, 0.7, kInf, kInf});
  EXPECT_DOUBLE_EQ(t.q1, 0.65);  // 0.5 + 0.75 * 0.2
  EXPECT_EQ(t.median, kInf);     // 0.7 + 0.5 (inf - 0.7)
  const SampleSummary u = SummarizeSample({0.5, 0.6, kInf});
  EXPECT_DOUBLE_EQ(u.median, 0.6);  // an order statistic: no 0 * inf
}

TEST(SummarizeSample, RejectsEmptyAndNaN) {
  EXPECT_THROW(SummarizeSample({}), std::invalid_argument);
  EXPECT_THROW(SummarizeSample({1.0, NAN}), std::invalid_argument);
}

TEST(WilcoxonRankSum, ExactMatchesRDocumentationExample) {
  // R's ?wilcox.test (Hollander & Wolfe 1973, p. 69): W = 35,
  // one-sided p = 0.1272 (alternative "greater"), so two-sided 0.2544.
  const std::vector<double> x{0.80, 0.83, 1.89, 1.04, 1.45, 1.38, 1.91, 1.64, 0.73, 1.46};
  const std::vector<double> y{1.15, 0.88, 0.90, 0.74, 1.21};
  const RankSumTest t = WilcoxonRankSum(x, y);
  EXPECT_TRUE(t.exact);
  EXPECT_DOUBLE_EQ(t.u, 35.0);
  EXPECT_DOUBLE_EQ(t.rank_sum_x, 90.0);
  // 382 of the C(15, 10) = 3003 rank sets have U >= 35 (counted by enumeration).
  EXPECT_NEAR(t.p_value, 2.0 * 382.0 / 3003.0, 1e-12);
  EXPECT_NEAR(t.p_value, 0.2544, 1e-4);
  // Swapping the samples mirrors u and keeps the two-sided p.
  const RankSumTest s = WilcoxonRankSum(y, x);
  EXPECT_DOUBLE_EQ(s.u, 50.0 - 35.0);
  EXPECT_NEAR(s.p_value, t.p_value, 1e-12);
}

TEST(WilcoxonRankSum, ExactSmallestCaseByHand) {
  // x below every y: U = 0, P(U <= 0) = 1 / C(4, 2) = 1/6, two-sided 1/3.
  const RankSumTest t = WilcoxonRankSum({1, 2}, {3, 4});
  EXPECT_TRUE(t.exact);
  EXPECT_DOUBLE_EQ(t.u, 0.0);
  EXPECT_NEAR(t.p_value, 1.0 / 3.0, 1e-15);
  // Three against three, fully separated: 2 / C(6, 3) = 0.1, the smallest
  // two-sided p that 3 seeds per method can give.
  EXPECT_NEAR(WilcoxonRankSum({1, 2, 3}, {4, 5, 6}).p_value, 0.1, 1e-15);
}

TEST(WilcoxonRankSum, ExactWithTiesCountsTheMidRankAssignments) {
  // Pooled 1 2 2 | 2 | 3 | 3 4 5 5 with mid-ranks 1, 3, 3, 3, 5.5, 5.5, 7,
  // 8.5, 8.5: R_x = 12.5, U = 2.5. Of the C(9, 4) = 126 ways to give x four
  // of these mid-ranks, 7 have U <= 2.5 (counted by enumeration, outside
  // sera), so p = 2 * 7 / 126 = 1/9. The normal approximation R's
  // wilcox.test uses here gives 0.07855, below what 4 against 5 can give
  // exactly.
  const RankSumTest t = WilcoxonRankSum({1, 2, 2, 3}, {2, 3, 4, 5, 5});
  EXPECT_TRUE(t.exact);
  EXPECT_DOUBLE_EQ(t.u, 2.5);
  EXPECT_NEAR(t.p_value, 1.0 / 9.0, 1e-12);
  // Fully separated with a tie inside one sample: still 2 / C(6, 3) = 0.1.
  EXPECT_NEAR(WilcoxonRankSum({1, 2, 3}, {4, 4, 5}).p_value, 0.1, 1e-15);
}

TEST(WilcoxonRankSum, LargeSamplesUseTheNormalApproximation) {
  // 51 against 51, fully separated, no ties: U = 0, E U = 51 * 51 / 2,
  // Var U = 51 * 51 * 103 / 12, z = (0 - E U + 1/2) / sd.
  std::vector<double> x, y;
  for (int k = 0; k < 51; ++k) {
    x.push_back(k);
    y.push_back(100 + k);
  }
  const RankSumTest t = WilcoxonRankSum(x, y);
  EXPECT_FALSE(t.exact);
  EXPECT_DOUBLE_EQ(t.u, 0.0);
  EXPECT_NEAR(t.z, (0.5 - 51.0 * 51.0 / 2.0) / std::sqrt(51.0 * 51.0 * 103.0 / 12.0), 1e-12);
  EXPECT_NEAR(t.p_value, std::erfc(-t.z / std::sqrt(2.0)), 1e-30);
}

TEST(WilcoxonRankSum, IdenticalSamplesGiveOne) {
  EXPECT_DOUBLE_EQ(WilcoxonRankSum({2, 2, 2}, {2, 2}).p_value, 1.0);
  EXPECT_THROW(WilcoxonRankSum({}, {1.0}), std::invalid_argument);
  EXPECT_THROW(WilcoxonRankSum({1.0}, {NAN}), std::invalid_argument);
}

TEST(HolmAdjust, HandExample) {
  // Sorted 0.005, 0.01, 0.03, 0.04 times 4, 3, 2, 1 = 0.02, 0.03, 0.06,
  // 0.04 -> running maximum 0.02, 0.03, 0.06, 0.06.
  const std::vector<double> a = HolmAdjust({0.01, 0.04, 0.03, 0.005});
  ASSERT_EQ(a.size(), 4u);
  EXPECT_NEAR(a[0], 0.03, 1e-15);
  EXPECT_NEAR(a[1], 0.06, 1e-15);
  EXPECT_NEAR(a[2], 0.06, 1e-15);
  EXPECT_NEAR(a[3], 0.02, 1e-15);
  // Capped at 1.
  const std::vector<double> c = HolmAdjust({0.5, 0.9});
  EXPECT_DOUBLE_EQ(c[0], 1.0);
  EXPECT_DOUBLE_EQ(c[1], 1.0);
  EXPECT_TRUE(HolmAdjust({}).empty());
  EXPECT_THROW(HolmAdjust({1.5}), std::invalid_argument);
  EXPECT_THROW(HolmAdjust({NAN}), std::invalid_argument);
}

Eigen::MatrixXd Front(std::initializer_list<std::pair<double, double>> points) {
  Eigen::MatrixXd f(2, points.size());
  int c = 0;
  for (const auto& [a, b] : points) f.col(c++) << a, b;
  return f;
}

void ExpectSurface(const Eigen::MatrixXd& got, const Eigen::MatrixXd& want) {
  ASSERT_EQ(got.cols(), want.cols()) << got;
  for (int c = 0; c < want.cols(); ++c) {
    EXPECT_DOUBLE_EQ(got(0, c), want(0, c)) << "corner " << c;
    EXPECT_DOUBLE_EQ(got(1, c), want(1, c)) << "corner " << c;
  }
}

TEST(AttainmentSurface, HandMadeFronts) {
  const std::vector<Eigen::MatrixXd> runs{Front({{1, 3}, {2, 2}, {3, 1}}), Front({{1.5, 2.5}, {2.5, 1.5}}),
                                          Front({{2, 4}, {4, 2}})};
  // Best (k = 1): the union's non-dominated points.
  ExpectSurface(AttainmentSurface(runs, 1), Front({{1, 3}, {1.5, 2.5}, {2, 2}, {2.5, 1.5}, {3, 1}}));
  // Median (k = 2 of 3), worked by hand from each run's best f2 at f1 <= x.
  ExpectSurface(AttainmentSurface(runs, 2), Front({{1.5, 3}, {2, 2.5}, {2.5, 2}, {3, 1.5}}));
  // Worst (k = 3): what every run reached.
  ExpectSurface(AttainmentSurface(runs, 3), Front({{2, 4}, {4, 2}}));
  EXPECT_THROW(AttainmentSurface(runs, 0), std::invalid_argument);
  EXPECT_THROW(AttainmentSurface(runs, 4), std::invalid_argument);
}

TEST(AttainmentSurface, EmptyRunsCount) {
  // Two of three runs found nothing: the median needs two runs, so it is empty.
  const std::vector<Eigen::MatrixXd> runs{Front({{1, 1}}), Eigen::MatrixXd(2, 0), Eigen::MatrixXd(2, 0)};
  EXPECT_EQ(AttainmentSurface(runs, 2).cols(), 0);
  ExpectSurface(AttainmentSurface(runs, 1), Front({{1, 1}}));
}

TEST(AttainmentSurface, CornersAreAttainedAndNothingBelowThem) {
  // Seeded random fronts: every corner is attained by k runs, and a point a
  // little left of or below a corner is not (the surface is the boundary).
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    solvers::RandomStream rng(seed, 0, 0);
    std::vector<Eigen::MatrixXd> runs(5);
    for (auto& r : runs) {
      r.resize(2, 1 + static_cast<int>(rng.UniformInt(6)));
      for (int c = 0; c < r.cols(); ++c) r.col(c) << rng.Uniform01(), rng.Uniform01();
    }
    for (int k = 1; k <= 5; ++k) {
      const Eigen::MatrixXd s = AttainmentSurface(runs, k);
      ASSERT_GT(s.cols(), 0);
      for (int c = 0; c < s.cols(); ++c) {
        const Eigen::Vector2d z = s.col(c);
        EXPECT_TRUE(AttainedByAtLeast(runs, z, k));
        EXPECT_FALSE(AttainedByAtLeast(runs, z - Eigen::Vector2d(1e-9, 0), k)) << "seed " << seed << " k " << k;
        EXPECT_FALSE(AttainedByAtLeast(runs, z - Eigen::Vector2d(0, 1e-9), k)) << "seed " << seed << " k " << k;
        if (c > 0) {
          EXPECT_GT(s(0, c), s(0, c - 1));
          EXPECT_LT(s(1, c), s(1, c - 1));
        }
      }
    }
  }
}

}  // namespace
}  // namespace sera::toolbox
