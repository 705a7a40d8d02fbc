#include "sera/toolbox/study/study_statistics.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>

namespace sera::toolbox {
namespace {

void CheckSample(const std::vector<double>& s, const char* name) {
  if (s.empty()) throw std::invalid_argument(std::string(name) + ": empty sample");
  for (double v : s)
    if (std::isnan(v)) throw std::invalid_argument(std::string(name) + ": NaN in the sample");
}

// Type-7 quantile of a sorted sample.
double Quantile(const std::vector<double>& sorted, double p) {
  const double h = (sorted.size() - 1) * p;
  const auto lo = static_cast<size_t>(std::floor(h));
  const size_t hi = std::min(lo + 1, sorted.size() - 1);
  // An exact order statistic or equal neighbours need no interpolation; with
  // an infinite neighbour (an empty front's IGD) 0 * inf or inf - inf is NaN.
  if (h == static_cast<double>(lo) || sorted[hi] == sorted[lo]) return sorted[lo];
  return sorted[lo] + (h - lo) * (sorted[hi] - sorted[lo]);
}

// P(U <= u) and P(U >= u) under the null, given the pooled sample's
// mid-ranks (ties included: the exact conditional test): the number of
// nx-subsets of the N items with each doubled rank sum, by dynamic
// programming. Doubled mid-ranks are integers.
std::pair<double, double> ExactTails(const std::vector<int>& doubled_ranks, int nx, double u) {
  int max_sum = 0;
  for (int r : doubled_ranks) max_sum += r;
  // ways[j][s]: subsets of size j of the items seen so far with doubled sum s.
  std::vector<std::vector<double>> ways(nx + 1, std::vector<double>(max_sum + 1, 0.0));
  ways[0][0] = 1.0;
  int seen = 0;
  for (int r : doubled_ranks) {
    ++seen;
    for (int j = std::min(seen, nx); j >= 1; --j)
      for (int s = max_sum; s >= r; --s) ways[j][s] += ways[j - 1][s - r];
  }
  const double offset = nx * (nx + 1);  // doubled rank sum = 2 U + offset
  double total = 0, below = 0, above = 0;
  for (int s = 0; s <= max_sum; ++s) {
    const double w = ways[nx][s];
    if (w == 0.0) continue;
    total += w;
    if (s <= 2 * u + offset + 1e-9) below += w;
    if (s >= 2 * u + offset - 1e-9) above += w;
  }
  return {below / total, above / total};
}

double NormalCdf(double z) { return 0.5 * std::erfc(-z / std::sqrt(2.0)); }

}  // namespace

SampleSummary SummarizeSample(std::vector<double> sample) {
  CheckSample(sample, "SummarizeSample");
  std::sort(sample.begin(), sample.end());
  SampleSummary s;
  s.n = static_cast<int>(sample.size());
  s.mean = std::accumulate(sample.begin(), sample.end(), 0.0) / s.n;
  double ss = 0;
  for (double v : sample) ss += (v - s.mean) * (v - s.mean);
  s.sd = s.n > 1 ? std::sqrt(ss / (s.n - 1)) : 0.0;
  s.median = Quantile(sample, 0.5);
  s.q1 = Quantile(sample, 0.25);
  s.q3 = Quantile(sample, 0.75);
  s.min = sample.front();
  s.max = sample.back();
  return s;
}

RankSumTest WilcoxonRankSum(const std::vector<double>& x, const std::vector<double>& y) {
  CheckSample(x, "WilcoxonRankSum x");
  CheckSample(y, "WilcoxonRankSum y");
  const int nx = static_cast<int>(x.size()), ny = static_cast<int>(y.size()), n = nx + ny;
  // Mid-ranks of the pooled sample; tie groups for the variance correction.
  std::vector<std::pair<double, int>> pooled;  // value, 1 for x
  for (double v : x) pooled.push_back({v, 1});
  for (double v : y) pooled.push_back({v, 0});
  std::sort(pooled.begin(), pooled.end());
  double rank_sum_x = 0, tie_term = 0;
  std::vector<int> doubled_ranks;
  for (int i = 0; i < n;) {
    int j = i;
    while (j < n && pooled[j].first == pooled[i].first) ++j;
    const double t = j - i, mid_rank = (i + 1 + j) / 2.0;
    for (int k = i; k < j; ++k) {
      if (pooled[k].second) rank_sum_x += mid_rank;
      doubled_ranks.push_back(i + 1 + j);
    }
    tie_term += t * t * t - t;
    i = j;
  }
  RankSumTest r;
  r.rank_sum_x = rank_sum_x;
  r.u = rank_sum_x - nx * (nx + 1) / 2.0;
  if (nx <= 50 && ny <= 50) {
    const auto [below, above] = ExactTails(doubled_ranks, nx, r.u);
    r.exact = true;
    r.p_value = std::min(1.0, 2.0 * std::min(below, above));
    return r;
  }
  const double mean = nx * ny / 2.0;
  const double var = nx * ny / 12.0 * ((n + 1) - tie_term / (static_cast<double>(n) * (n - 1)));
  if (var <= 0) return r;  // every value equal: no evidence of a difference, p = 1
  const double d = r.u - mean;
  const double correction = d > 0 ? 0.5 : (d < 0 ? -0.5 : 0.0);
  r.z = (d - correction) / std::sqrt(var);
  r.p_value = std::min(1.0, 2.0 * NormalCdf(-std::abs(r.z)));
  return r;
}

std::vector<double> HolmAdjust(const std::vector<double>& p) {
  for (double v : p)
    if (!(v >= 0.0 && v <= 1.0))
      throw std::invalid_argument("HolmAdjust: expected p-values in [0, 1], got " + std::to_string(v));
  const size_t m = p.size();
  std::vector<size_t> order(m);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&p](size_t a, size_t b) { return p[a] < p[b]; });
  std::vector<double> adjusted(m);
  double running = 0.0;
  for (size_t i = 0; i < m; ++i) {
    running = std::max(running, std::min(1.0, (m - i) * p[order[i]]));
    adjusted[order[i]] = running;
  }
  return adjusted;
}

namespace {

void CheckFronts(const std::vector<Eigen::MatrixXd>& fronts, int k) {
  if (k < 1 || k > static_cast<int>(fronts.size()))
    throw std::invalid_argument("AttainmentSurface: k must be in [1, " + std::to_string(fronts.size()) + "], got " +
                                std::to_string(k));
  for (const auto& f : fronts) {
    if (f.rows() != 2 && f.cols() > 0)
      throw std::invalid_argument("AttainmentSurface: expected two-objective fronts, got " + std::to_string(f.rows()));
    if (f.hasNaN()) throw std::invalid_argument("AttainmentSurface: NaN in a front");
  }
}

// The k-th smallest, over runs, of the least f2 a run reaches with f1 <= x.
double KthBestF2(const std::vector<Eigen::MatrixXd>& fronts, double x, int k) {
  std::vector<double> best;
  for (const auto& f : fronts) {
    double b = INFINITY;
    for (int c = 0; c < f.cols(); ++c)
      if (f(0, c) <= x) b = std::min(b, f(1, c));
    best.push_back(b);
  }
  std::nth_element(best.begin(), best.begin() + (k - 1), best.end());
  return best[k - 1];
}

}  // namespace

bool AttainedByAtLeast(const std::vector<Eigen::MatrixXd>& fronts, const Eigen::Vector2d& z, int k) {
  CheckFronts(fronts, k);
  int attained = 0;
  for (const auto& f : fronts)
    for (int c = 0; c < f.cols(); ++c)
      if (f(0, c) <= z[0] && f(1, c) <= z[1]) {
        ++attained;
        break;
      }
  return attained >= k;
}

Eigen::MatrixXd AttainmentSurface(const std::vector<Eigen::MatrixXd>& fronts, int k) {
  CheckFronts(fronts, k);
  // The attained region is {z : KthBestF2(z1) <= z2}, a staircase whose
  // corners sit at the f1 values of the runs' points.
  std::vector<double> xs;
  for (const auto& f : fronts)
    for (int c = 0; c < f.cols(); ++c) xs.push_back(f(0, c));
  std::sort(xs.begin(), xs.end());
  xs.erase(std::unique(xs.begin(), xs.end()), xs.end());
  std::vector<Eigen::Vector2d> corners;
  double previous = INFINITY;
  for (double x : xs) {
    const double v = KthBestF2(fronts, x, k);
    if (v < previous) {
      corners.push_back({x, v});
      previous = v;
    }
  }
  Eigen::MatrixXd surface(2, corners.size());
  for (size_t i = 0; i < corners.size(); ++i) surface.col(i) = corners[i];
  return surface;
}

}  // namespace sera::toolbox
