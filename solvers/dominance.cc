#include "sera/solvers/dominance.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <stdexcept>
#include <string>

namespace sera::solvers {
namespace {

void CheckInputs(const Eigen::MatrixXd& objectives, const Eigen::VectorXd& violations) {
  const Eigen::Index n = objectives.cols();
  if (violations.size() != 0 && violations.size() != n) {
    throw std::invalid_argument("non-dominated sort: expected " + std::to_string(n) +
                                " violations (one per point), got " +
                                std::to_string(violations.size()));
  }
  for (Eigen::Index i = 0; i < n; ++i) {
    const double violation = violations.size() == 0 ? 0.0 : violations[i];
    if (std::isnan(violation) || violation < 0.0) {
      throw std::invalid_argument("non-dominated sort: violation of point " + std::to_string(i) +
                                  " must be >= 0, got " + std::to_string(violation));
    }
    // Infeasible points are ranked by violation alone, so only feasible
    // points need comparable objectives.
    if (violation == 0.0 && objectives.col(i).hasNaN()) {
      throw std::invalid_argument("non-dominated sort: objectives of point " + std::to_string(i) +
                                  " contain NaN");
    }
  }
}

bool LexLess(const Eigen::MatrixXd& f, int a, int b) {
  for (Eigen::Index r = 0; r < f.rows(); ++r) {
    if (f(r, a) < f(r, b)) return true;
    if (f(r, b) < f(r, a)) return false;
  }
  return a < b;
}

bool SameColumn(const Eigen::MatrixXd& f, int a, int b) {
  for (Eigen::Index r = 0; r < f.rows(); ++r) {
    if (f(r, a) != f(r, b)) return false;
  }
  return true;
}

// Finds the first front in [0, count) for which dominated(front) is false;
// dominated() is monotone (true on a prefix), see the header.
template <typename Dominated>
int FirstNonDominatingFront(int count, Dominated dominated) {
  int low = 0;
  int high = count;
  while (low < high) {
    const int mid = low + (high - low) / 2;
    if (dominated(mid)) {
      low = mid + 1;
    } else {
      high = mid;
    }
  }
  return low;
}

// Ranks the feasible points `index` (Pareto dominance only). Returns the rank
// of each entry of index, in the same order, and the number of fronts used.
std::vector<int> RankFeasible(const Eigen::MatrixXd& f, const std::vector<int>& index,
                              int* num_fronts) {
  const int n = static_cast<int>(index.size());
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(),
            [&](int a, int b) { return LexLess(f, index[a], index[b]); });
  std::vector<int> rank(n, 0);
  const Eigen::Index m = f.rows();
  int fronts = 0;
  // Per-front state for the dominance test, by number of objectives.
  std::vector<double> last_value;                 // m = 1: front's value; m = 2: last f2
  std::vector<std::map<double, double>> stairs;   // m = 3: f2 -> f3 minima
  std::vector<std::vector<int>> members;          // m >= 4
  for (int pos = 0; pos < n; ++pos) {
    const int p = index[order[pos]];
    if (pos > 0 && SameColumn(f, p, index[order[pos - 1]])) {
      rank[order[pos]] = rank[order[pos - 1]];
      continue;
    }
    int k = 0;
    if (m == 1) {
      // Distinct values in increasing order each open a new front.
      k = fronts;
    } else if (m == 2) {
      const double f2 = f(1, p);
      k = FirstNonDominatingFront(fronts, [&](int front) { return last_value[front] <= f2; });
      if (k == fronts) last_value.push_back(f2); else last_value[k] = f2;
    } else if (m == 3) {
      const double f2 = f(1, p);
      const double f3 = f(2, p);
      k = FirstNonDominatingFront(fronts, [&](int front) {
        const auto& stair = stairs[front];
        auto it = stair.upper_bound(f2);
        if (it == stair.begin()) return false;
        --it;
        return it->second <= f3;
      });
      if (k == fronts) stairs.emplace_back();
      auto& stair = stairs[k];
      auto it = stair.lower_bound(f2);
      while (it != stair.end() && it->second >= f3) it = stair.erase(it);
      stair.emplace_hint(it, f2, f3);
    } else {
      k = FirstNonDominatingFront(fronts, [&](int front) {
        const auto& list = members[front];
        for (auto it = list.rbegin(); it != list.rend(); ++it) {
          if (Dominates(f.col(*it), f.col(p))) return true;
        }
        return false;
      });
      if (k == fronts) members.emplace_back();
      members[k].push_back(p);
    }
    if (k == fronts) ++fronts;
    rank[order[pos]] = k;
  }
  *num_fronts = fronts;
  return rank;
}

NonDominatedSorting BuildFronts(std::vector<int> rank) {
  NonDominatedSorting result;
  int max_rank = -1;
  for (int r : rank) max_rank = std::max(max_rank, r);
  result.fronts.resize(max_rank + 1);
  for (int i = 0; i < static_cast<int>(rank.size()); ++i) result.fronts[rank[i]].push_back(i);
  result.rank = std::move(rank);
  return result;
}

}  // namespace

bool Dominates(ConstVectorRef a, ConstVectorRef b) {
  bool strictly_better = false;
  for (Eigen::Index i = 0; i < a.size(); ++i) {
    if (a[i] > b[i]) return false;
    if (a[i] < b[i]) strictly_better = true;
  }
  return strictly_better;
}

bool ConstrainedDominates(ConstVectorRef fa, double violation_a, ConstVectorRef fb,
                          double violation_b) {
  const bool feasible_a = violation_a == 0.0;
  const bool feasible_b = violation_b == 0.0;
  if (feasible_a && !feasible_b) return true;
  if (!feasible_a && feasible_b) return false;
  if (!feasible_a && !feasible_b) return violation_a < violation_b;
  return Dominates(fa, fb);
}

NonDominatedSorting NonDominatedSort(const Eigen::MatrixXd& objectives,
                                     const Eigen::VectorXd& violations) {
  CheckInputs(objectives, violations);
  const int n = static_cast<int>(objectives.cols());
  std::vector<int> feasible;
  std::vector<int> infeasible;
  for (int i = 0; i < n; ++i) {
    if (violations.size() == 0 || violations[i] == 0.0) {
      feasible.push_back(i);
    } else {
      infeasible.push_back(i);
    }
  }
  std::vector<int> rank(n, 0);
  int fronts = 0;
  if (!feasible.empty()) {
    const std::vector<int> local = RankFeasible(objectives, feasible, &fronts);
    for (std::size_t k = 0; k < feasible.size(); ++k) rank[feasible[k]] = local[k];
  }
  std::sort(infeasible.begin(), infeasible.end(), [&](int a, int b) {
    return violations[a] < violations[b] || (violations[a] == violations[b] && a < b);
  });
  for (std::size_t k = 0; k < infeasible.size(); ++k) {
    // Equal violations share a front; +inf (failed evaluations) forms the last.
    if (k == 0 || violations[infeasible[k]] != violations[infeasible[k - 1]]) ++fronts;
    rank[infeasible[k]] = fronts - 1;
  }
  return BuildFronts(std::move(rank));
}

NonDominatedSorting DebNonDominatedSort(const Eigen::MatrixXd& objectives,
                                        const Eigen::VectorXd& violations) {
  CheckInputs(objectives, violations);
  const int n = static_cast<int>(objectives.cols());
  auto violation = [&](int i) { return violations.size() == 0 ? 0.0 : violations[i]; };
  std::vector<std::vector<int>> dominated_by(n);  // S_p: points p dominates
  std::vector<int> domination_count(n, 0);        // n_p: points dominating p
  for (int p = 0; p < n; ++p) {
    for (int q = p + 1; q < n; ++q) {
      if (ConstrainedDominates(objectives.col(p), violation(p), objectives.col(q), violation(q))) {
        dominated_by[p].push_back(q);
        ++domination_count[q];
      } else if (ConstrainedDominates(objectives.col(q), violation(q), objectives.col(p),
                                      violation(p))) {
        dominated_by[q].push_back(p);
        ++domination_count[p];
      }
    }
  }
  std::vector<int> rank(n, 0);
  std::vector<int> current;
  for (int p = 0; p < n; ++p) {
    if (domination_count[p] == 0) current.push_back(p);
  }
  int front = 0;
  while (!current.empty()) {
    std::vector<int> next;
    for (int p : current) {
      rank[p] = front;
      for (int q : dominated_by[p]) {
        if (--domination_count[q] == 0) next.push_back(q);
      }
    }
    current = std::move(next);
    ++front;
  }
  return BuildFronts(std::move(rank));
}

Eigen::VectorXd CrowdingDistance(const Eigen::MatrixXd& objectives, const std::vector<int>& front) {
  const int size = static_cast<int>(front.size());
  const double infinity = std::numeric_limits<double>::infinity();
  Eigen::VectorXd distance = Eigen::VectorXd::Zero(size);
  if (size <= 2) {
    distance.setConstant(infinity);
    return distance;
  }
  std::vector<int> order(size);
  for (Eigen::Index r = 0; r < objectives.rows(); ++r) {
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](int a, int b) {
      const double fa = objectives(r, front[a]);
      const double fb = objectives(r, front[b]);
      return fa < fb || (fa == fb && front[a] < front[b]);
    });
    distance[order.front()] = infinity;
    distance[order.back()] = infinity;
    const double range = objectives(r, front[order.back()]) - objectives(r, front[order.front()]);
    if (!(range > 0.0) || !std::isfinite(range)) continue;
    for (int k = 1; k + 1 < size; ++k) {
      distance[order[k]] +=
          (objectives(r, front[order[k + 1]]) - objectives(r, front[order[k - 1]])) / range;
    }
  }
  return distance;
}

}  // namespace sera::solvers
