#include "sera/solvers/indicators.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <numeric>
#include <stdexcept>
#include <string>

#include <Eigen/LU>

#include "sera/solvers/dominance.h"

namespace sera::solvers {
namespace {

using Point = std::vector<double>;

void CheckSet(const Eigen::MatrixXd& points, const char* what, bool allow_inf) {
  for (Eigen::Index c = 0; c < points.cols(); ++c) {
    for (Eigen::Index r = 0; r < points.rows(); ++r) {
      const double v = points(r, c);
      if (std::isnan(v) || (!allow_inf && std::isinf(v)) || v == -std::numeric_limits<double>::infinity()) {
        throw std::invalid_argument(std::string(what) + ": point " + std::to_string(c) +
                                    " has a non-finite objective " + std::to_string(r));
      }
    }
  }
}

// Points that strictly dominate the reference point, as rows.
std::vector<Point> Contributing(const Eigen::MatrixXd& points, const Eigen::VectorXd& reference,
                                const char* what) {
  if (reference.size() != points.rows() || reference.size() < 1) {
    throw std::invalid_argument(std::string(what) + ": expected a reference point of dim " +
                                std::to_string(points.rows()) + ", got dim " +
                                std::to_string(reference.size()));
  }
  if (!reference.allFinite()) {
    throw std::invalid_argument(std::string(what) + ": the reference point must be finite");
  }
  CheckSet(points, what, /*allow_inf=*/true);
  std::vector<Point> kept;
  for (Eigen::Index c = 0; c < points.cols(); ++c) {
    if ((points.col(c).array() < reference.array()).all()) {
      kept.emplace_back(points.col(c).data(), points.col(c).data() + points.rows());
    }
  }
  return kept;
}

double Hv2(std::vector<Point> pts, const double* ref) {
  std::sort(pts.begin(), pts.end(), [](const Point& a, const Point& b) {
    return a[0] < b[0] || (a[0] == b[0] && a[1] < b[1]);
  });
  double volume = 0.0;
  double last_f2 = ref[1];
  for (const Point& p : pts) {
    if (p[1] < last_f2) {
      volume += (ref[0] - p[0]) * (last_f2 - p[1]);
      last_f2 = p[1];
    }
  }
  return volume;
}

// 3-D sweep over f3 with the (f1, f2) staircase in a map (Beume et al. 2009).
double Hv3(std::vector<Point> pts, const double* ref) {
  std::sort(pts.begin(), pts.end(), [](const Point& a, const Point& b) { return a[2] < b[2]; });
  std::map<double, double> stair;  // f1 -> f2, f2 strictly decreasing in f1
  double area = 0.0;
  double volume = 0.0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const double x = pts[i][0];
    const double y = pts[i][1];
    auto above = stair.upper_bound(x);
    const bool dominated = above != stair.begin() && std::prev(above)->second <= y;
    if (!dominated) {
      auto it = stair.lower_bound(x);
      double height = it == stair.begin() ? ref[1] : std::prev(it)->second;
      double cur_x = x;
      double added = 0.0;
      while (it != stair.end() && it->second >= y) {
        added += (it->first - cur_x) * (height - y);
        cur_x = it->first;
        height = it->second;
        it = stair.erase(it);
      }
      const double right = it == stair.end() ? ref[0] : it->first;
      added += (right - cur_x) * (height - y);
      stair.emplace_hint(it, x, y);
      area += added;
    }
    const double next_z = i + 1 < pts.size() ? pts[i + 1][2] : ref[2];
    volume += area * (next_z - pts[i][2]);
  }
  return volume;
}

// Keeps the points of pts that no other point weakly dominates in the first
// d objectives (one copy of duplicates).
std::vector<Point> NonDominatedPrefix(const std::vector<Point>& pts, int d) {
  std::vector<Point> kept;
  std::vector<char> removed(pts.size(), 0);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    for (std::size_t j = 0; j < pts.size() && !removed[i]; ++j) {
      if (i == j || removed[j]) continue;
      bool weakly = true;
      bool equal = true;
      for (int k = 0; k < d; ++k) {
        if (pts[j][k] > pts[i][k]) { weakly = false; break; }
        if (pts[j][k] != pts[i][k]) equal = false;
      }
      // j weakly dominates i; of two equal points the later one goes.
      if (weakly && (!equal || j < i)) removed[i] = 1;
    }
    if (!removed[i]) kept.push_back(pts[i]);
  }
  return kept;
}

// WFG (While, Bradstreet & Barone 2012) over the first d objectives of pts,
// all of which strictly dominate ref. Points are sorted by f_d descending;
// point i contributes its slab (r_d - f_d) times its exclusive (d-1)-D
// hypervolume with respect to the points after it (better in f_d).
double Wfg(std::vector<Point> pts, int d, const double* ref, int base_dimension) {
  if (pts.empty()) return 0.0;
  if (d == 2) return Hv2(std::move(pts), ref);
  if (d == 3 && base_dimension == 3) return Hv3(std::move(pts), ref);
  std::sort(pts.begin(), pts.end(),
            [d](const Point& a, const Point& b) { return a[d - 1] > b[d - 1]; });
  double volume = 0.0;
  const int n = static_cast<int>(pts.size());
  for (int i = n - 1; i >= 0; --i) {
    double inclusive = 1.0;
    for (int k = 0; k < d - 1; ++k) inclusive *= ref[k] - pts[i][k];
    double exclusive = inclusive;
    if (i + 1 < n) {
      std::vector<Point> limit;
      limit.reserve(n - i - 1);
      for (int j = i + 1; j < n; ++j) {
        Point worse(pts[j].begin(), pts[j].begin() + (d - 1));
        for (int k = 0; k < d - 1; ++k) worse[k] = std::max(pts[i][k], pts[j][k]);
        limit.push_back(std::move(worse));
      }
      exclusive -= Wfg(NonDominatedPrefix(limit, d - 1), d - 1, ref, base_dimension);
    }
    volume += (ref[d - 1] - pts[i][d - 1]) * exclusive;
  }
  return volume;
}

double Distance(const Eigen::MatrixXd& a, Eigen::Index i, const Eigen::MatrixXd& b,
                Eigen::Index j) {
  return (a.col(i) - b.col(j)).norm();
}

double DistanceToSet(const Eigen::MatrixXd& a, Eigen::Index i, const Eigen::MatrixXd& set) {
  double best = std::numeric_limits<double>::infinity();
  for (Eigen::Index j = 0; j < set.cols(); ++j) best = std::min(best, Distance(a, i, set, j));
  return best;
}

void CheckPair(const Eigen::MatrixXd& approximation, const Eigen::MatrixXd& reference_front,
               const char* what, Eigen::Index min_points) {
  if (approximation.cols() < min_points) {
    throw std::invalid_argument(std::string(what) + ": expected at least " +
                                std::to_string(min_points) + " point(s) in the approximation, got " +
                                std::to_string(approximation.cols()));
  }
  if (reference_front.cols() < 1) {
    throw std::invalid_argument(std::string(what) + ": the reference front is empty");
  }
  if (approximation.rows() != reference_front.rows()) {
    throw std::invalid_argument(std::string(what) + ": approximation has " +
                                std::to_string(approximation.rows()) +
                                " objectives but the reference front has " +
                                std::to_string(reference_front.rows()));
  }
  CheckSet(approximation, what, false);
  CheckSet(reference_front, what, false);
}

// Index of the point with minimal f_j; ties by smaller sum, then index.
Eigen::Index ExtremeIndex(const Eigen::MatrixXd& set, Eigen::Index j) {
  Eigen::Index best = 0;
  for (Eigen::Index c = 1; c < set.cols(); ++c) {
    const double v = set(j, c);
    const double b = set(j, best);
    if (v < b || (v == b && set.col(c).sum() < set.col(best).sum())) best = c;
  }
  return best;
}

}  // namespace

double Hypervolume(const Eigen::MatrixXd& points, const Eigen::VectorXd& reference) {
  std::vector<Point> pts = Contributing(points, reference, "hypervolume");
  const int m = static_cast<int>(reference.size());
  if (pts.empty()) return 0.0;
  if (m == 1) {
    double best = pts[0][0];
    for (const Point& p : pts) best = std::min(best, p[0]);
    return reference[0] - best;
  }
  if (m == 2) return Hv2(std::move(pts), reference.data());
  if (m == 3) return Hv3(std::move(pts), reference.data());
  return Wfg(NonDominatedPrefix(pts, m), m, reference.data(), /*base_dimension=*/3);
}

double HypervolumeWfg(const Eigen::MatrixXd& points, const Eigen::VectorXd& reference) {
  std::vector<Point> pts = Contributing(points, reference, "hypervolume (WFG)");
  const int m = static_cast<int>(reference.size());
  if (m < 2) throw std::invalid_argument("hypervolume (WFG): expected >= 2 objectives, got 1");
  return Wfg(NonDominatedPrefix(pts, m), m, reference.data(), /*base_dimension=*/2);
}

double InvertedGenerationalDistance(const Eigen::MatrixXd& approximation,
                                    const Eigen::MatrixXd& reference_front) {
  CheckPair(approximation, reference_front, "IGD", 1);
  double total = 0.0;
  for (Eigen::Index i = 0; i < reference_front.cols(); ++i) {
    total += DistanceToSet(reference_front, i, approximation);
  }
  return total / static_cast<double>(reference_front.cols());
}

double Spread(const Eigen::MatrixXd& approximation, const Eigen::MatrixXd& reference_front) {
  CheckPair(approximation, reference_front, "spread", 2);
  const Eigen::Index m = approximation.rows();
  const Eigen::Index n = approximation.cols();
  if (m == 2) {
    std::vector<Eigen::Index> order(n);
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](Eigen::Index a, Eigen::Index b) {
      return approximation(0, a) < approximation(0, b) ||
             (approximation(0, a) == approximation(0, b) && approximation(1, a) < approximation(1, b));
    });
    std::vector<double> gaps;
    for (Eigen::Index k = 0; k + 1 < n; ++k) {
      gaps.push_back(Distance(approximation, order[k], approximation, order[k + 1]));
    }
    const double mean = std::accumulate(gaps.begin(), gaps.end(), 0.0) / gaps.size();
    const double d_f =
        Distance(reference_front, ExtremeIndex(reference_front, 0), approximation, order.front());
    const double d_l =
        Distance(reference_front, ExtremeIndex(reference_front, 1), approximation, order.back());
    double deviation = 0.0;
    for (double gap : gaps) deviation += std::abs(gap - mean);
    const double denominator = d_f + d_l + (n - 1) * mean;
    return denominator > 0.0 ? (d_f + d_l + deviation) / denominator : 0.0;
  }
  std::vector<double> nearest(n, std::numeric_limits<double>::infinity());
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = 0; j < n; ++j) {
      if (i != j) nearest[i] = std::min(nearest[i], Distance(approximation, i, approximation, j));
    }
  }
  const double mean = std::accumulate(nearest.begin(), nearest.end(), 0.0) / n;
  double extremes = 0.0;
  for (Eigen::Index j = 0; j < m; ++j) {
    extremes += DistanceToSet(reference_front, ExtremeIndex(reference_front, j), approximation);
  }
  double deviation = 0.0;
  for (double d : nearest) deviation += std::abs(d - mean);
  const double denominator = extremes + n * mean;
  return denominator > 0.0 ? (extremes + deviation) / denominator : 0.0;
}

std::vector<int> NonDominatedIndices(const Eigen::MatrixXd& points) {
  if (points.cols() == 0) return {};
  CheckSet(points, "non-dominated filter", true);
  return NonDominatedSort(points).fronts.front();
}

int KneePointIndex(const Eigen::MatrixXd& front) {
  if (front.cols() < 1) throw std::invalid_argument("knee point: the front is empty");
  CheckSet(front, "knee point", false);
  const Eigen::Index m = front.rows();
  const Eigen::Index n = front.cols();
  if (n == 1) return 0;
  const Eigen::VectorXd ideal = front.rowwise().minCoeff();
  const Eigen::VectorXd range = front.rowwise().maxCoeff() - ideal;
  Eigen::MatrixXd normalised(m, n);
  for (Eigen::Index r = 0; r < m; ++r) {
    for (Eigen::Index c = 0; c < n; ++c) {
      normalised(r, c) = range[r] > 0.0 ? (front(r, c) - ideal[r]) / range[r] : 0.0;
    }
  }
  if (m == 1) return static_cast<int>(ExtremeIndex(normalised, 0));
  // Extreme point of axis j: the minimiser of the achievement scalarising
  // function max_k f_k / w_k with w = e_j and 1e-6 elsewhere (Deb & Jain
  // 2014), i.e. the front's corner on axis j; ties to the lowest index.
  Eigen::MatrixXd extremes(m, m);
  for (Eigen::Index j = 0; j < m; ++j) {
    Eigen::Index best = 0;
    double best_value = std::numeric_limits<double>::infinity();
    for (Eigen::Index c = 0; c < n; ++c) {
      double value = 0.0;
      for (Eigen::Index k = 0; k < m; ++k) {
        value = std::max(value, normalised(k, c) / (k == j ? 1.0 : 1e-6));
      }
      if (value < best_value) {
        best_value = value;
        best = c;
      }
    }
    extremes.row(j) = normalised.col(best).transpose();
  }
  // Hyperplane a . f = 1 through the m extreme points.
  Eigen::VectorXd normal = Eigen::VectorXd::Ones(m);
  Eigen::FullPivLU<Eigen::MatrixXd> lu(extremes);
  if (lu.rank() == m) {
    const Eigen::VectorXd a = lu.solve(Eigen::VectorXd::Ones(m));
    if (a.allFinite() && (a.array() > 0.0).all()) normal = a;
  }
  const double norm = normal.norm();
  int best = 0;
  double best_distance = -std::numeric_limits<double>::infinity();
  for (Eigen::Index c = 0; c < n; ++c) {
    const double distance = (1.0 - normal.dot(normalised.col(c))) / norm;
    if (distance > best_distance) {
      best_distance = distance;
      best = static_cast<int>(c);
    }
  }
  return best;
}

}  // namespace sera::solvers
