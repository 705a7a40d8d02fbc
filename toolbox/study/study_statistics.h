#pragma once
// Statistics of a batch study across independent runs (seeds), as the
// experiment labs of jMetal and PlatEMO report them: summary statistics of an
// indicator, the Wilcoxon rank-sum test between two methods, Holm's
// correction over a family of such tests, and empirical attainment surfaces
// of two-objective fronts.
//
//   SampleSummary s = SummarizeSample({0.71, 0.74, 0.69});     // mean, sd, median, IQR
//   RankSumTest t = WilcoxonRankSum(hv_nsga2, hv_nlopt);        // two-sided p
//   std::vector<double> adjusted = HolmAdjust({t.p_value, ...});
//   Eigen::MatrixXd median = AttainmentSurface(fronts, (fronts.size() + 1) / 2);

#include <vector>

#include <Eigen/Core>

namespace sera::toolbox {

/// Mean, sample standard deviation (n - 1 in the denominator; 0 for n = 1),
/// median and quartiles of a sample. Quartiles interpolate linearly between
/// order statistics (Hyndman & Fan 1996 type 7, R's and NumPy's default).
struct SampleSummary {
  int n = 0;
  double mean = 0.0, sd = 0.0, median = 0.0, q1 = 0.0, q3 = 0.0, min = 0.0, max = 0.0;
  double iqr() const { return q3 - q1; }
};

/// Throws std::invalid_argument for an empty sample or a NaN in it.
SampleSummary SummarizeSample(std::vector<double> sample);

/// The Wilcoxon rank-sum (Mann-Whitney) test of two independent samples,
/// two-sided (Wilcoxon 1945; Mann & Whitney 1947; Hollander & Wolfe 1999,
/// ch. 4). u is the Mann-Whitney statistic of x, the number of pairs with
/// x_i > y_j plus half the ties (R's W); rank_sum_x = u + n_x (n_x + 1) / 2.
/// With n_x, n_y <= 50 the p-value is exact, ties included: the null
/// distribution of u counted over all C(n_x + n_y, n_x) assignments of the
/// pooled mid-ranks (the conditional test of Hollander & Wolfe ch. 4; R's
/// coin::wilcox_test(distribution = "exact")), so no p falls below what the
/// sample sizes allow. Larger samples get the normal approximation with the
/// tie correction of the variance and a continuity correction of 1/2, as R's
/// wilcox.test does.
/// p_value = min(1, 2 min(P(U <= u), P(U >= u))).
struct RankSumTest {
  double u = 0.0;
  double rank_sum_x = 0.0;
  double p_value = 1.0;
  bool exact = false;
  /// The normal approximation's z (continuity-corrected); 0 when exact.
  double z = 0.0;
};

/// Throws std::invalid_argument when a sample is empty or holds a NaN.
RankSumTest WilcoxonRankSum(const std::vector<double>& x, const std::vector<double>& y);

/// Holm's step-down adjustment of m p-values for the family-wise error rate
/// (Holm 1979): with p_(1) <= ... <= p_(m), adjusted p_(i) =
/// max_{j <= i} min(1, (m - j + 1) p_(j)); returned in the input order, so
/// that test i is rejected at level alpha iff adjusted[i] <= alpha. Equals
/// R's p.adjust(p, "holm"). Throws std::invalid_argument for a p outside
/// [0, 1] or NaN.
std::vector<double> HolmAdjust(const std::vector<double>& p_values);

/// The k-th empirical attainment surface of n two-objective fronts (Fonseca
/// & Fleming 1996; Grunert da Fonseca, Fonseca & Hall 2001): the boundary of
/// the objective vectors that at least k of the n runs attain (a run attains
/// z when one of its points weakly dominates z). k = 1 is the union of the
/// fronts' best, k = n what every run reached, k = ceil(n / 2) the median
/// attainment surface. Returns the surface's minimal points (2 x K, sorted
/// by f1 ascending, f2 strictly descending); empty (2 x 0) when fewer than k
/// runs have a point. Each front is 2 x N_r (N_r may be 0); throws
/// std::invalid_argument for k outside [1, n], a NaN or a front that is not
/// two-objective.
Eigen::MatrixXd AttainmentSurface(const std::vector<Eigen::MatrixXd>& fronts, int k);

/// Whether the point z (dim 2) is attained by at least k of the fronts, the
/// defining property of AttainmentSurface (kept public for tests).
bool AttainedByAtLeast(const std::vector<Eigen::MatrixXd>& fronts, const Eigen::Vector2d& z, int k);

}  // namespace sera::toolbox
