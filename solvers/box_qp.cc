#include "sera/solvers/box_qp.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include <Eigen/Cholesky>

namespace sera::solvers {

bool BoxQpOptions::IsValid(std::string* why) const {
  if (max_iterations < 1) {
    if (why) *why = "box QP max_iterations: expected >= 1";
    return false;
  }
  if (!(gradient_tolerance > 0.0)) {
    if (why) *why = "box QP gradient_tolerance: expected > 0";
    return false;
  }
  if (!(max_time_s >= 0.0) || !std::isfinite(max_time_s)) {
    if (why) *why = "box QP max_time_s: expected >= 0 (0: no cap)";
    return false;
  }
  return true;
}

const char* ToString(BoxQpStatus status) {
  switch (status) {
    case BoxQpStatus::kConverged: return "converged";
    case BoxQpStatus::kMaxIterations: return "max_iterations";
    case BoxQpStatus::kTimeLimit: return "time_limit";
    case BoxQpStatus::kFailed: return "failed";
  }
  return "unknown";
}

BoxQpResult SolveBoxQp(const Eigen::MatrixXd& h, const Eigen::VectorXd& g, const Eigen::VectorXd& lower,
                       const Eigen::VectorXd& upper, const Eigen::VectorXd& x0, const BoxQpOptions& options) {
  const int n = static_cast<int>(g.size());
  if (h.rows() != n || h.cols() != n || lower.size() != n || upper.size() != n || (x0.size() != 0 && x0.size() != n))
    throw std::invalid_argument("box QP: mismatched sizes");
  if ((lower.array() > upper.array()).any()) throw std::invalid_argument("box QP: lower > upper");
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument(why);

  auto objective = [&](const Eigen::VectorXd& x) { return 0.5 * x.dot(h * x) + g.dot(x); };
  BoxQpResult r;
  r.x = (x0.size() ? x0 : Eigen::VectorXd::Zero(n)).cwiseMax(lower).cwiseMin(upper);
  // NaN data would read as a zero projected gradient (max ignores NaN), so
  // "converged" at the start point: refuse it as failed instead.
  if (!h.allFinite() || !g.allFinite()) {
    r.status = BoxQpStatus::kFailed;
    r.objective = std::numeric_limits<double>::quiet_NaN();
    return r;
  }
  double f = objective(r.x);
  std::vector<int> free;
  free.reserve(n);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(options.max_time_s);
  for (r.iterations = 0; r.iterations < options.max_iterations; ++r.iterations) {
    const Eigen::VectorXd grad = h * r.x + g;
    // Projected gradient: zero where a bound blocks the descent direction.
    double pg = 0.0;
    free.clear();
    for (int i = 0; i < n; ++i) {
      const bool at_lower = r.x[i] <= lower[i] && grad[i] > 0.0;
      const bool at_upper = r.x[i] >= upper[i] && grad[i] < 0.0;
      if (!at_lower && !at_upper) {
        free.push_back(i);
        pg = std::max(pg, std::abs(grad[i]));
      }
    }
    r.projected_gradient_norm = pg;
    r.active_bounds = n - static_cast<int>(free.size());
    if (pg < options.gradient_tolerance) {
      r.status = BoxQpStatus::kConverged;
      r.objective = f;
      return r;
    }
    if (options.max_time_s > 0.0 && std::chrono::steady_clock::now() >= deadline) {
      r.status = BoxQpStatus::kTimeLimit;  // the iterate so far: the best, and feasible
      r.objective = f;
      return r;
    }
    const int m = static_cast<int>(free.size());
    Eigen::MatrixXd hff(m, m);
    Eigen::VectorXd gf(m);
    for (int a = 0; a < m; ++a) {
      gf[a] = grad[free[a]];
      for (int b = 0; b < m; ++b) hff(a, b) = h(free[a], free[b]);
    }
    const Eigen::LLT<Eigen::MatrixXd> llt(hff);
    if (llt.info() != Eigen::Success) {
      r.status = BoxQpStatus::kFailed;
      r.objective = f;
      return r;
    }
    const Eigen::VectorXd step = llt.solve(-gf);
    // Backtracking along the projected arc x(a) = P(x + a d).
    double alpha = 1.0;
    bool accepted = false;
    Eigen::VectorXd trial(n);
    for (int ls = 0; ls < 40; ++ls, alpha *= 0.5) {
      trial = r.x;
      for (int a = 0; a < m; ++a) {
        const int i = free[a];
        trial[i] = std::clamp(r.x[i] + alpha * step[a], lower[i], upper[i]);
      }
      const double f_trial = objective(trial);
      if (f_trial <= f + 1e-4 * grad.dot(trial - r.x)) {
        accepted = true;
        r.x = trial;
        f = f_trial;
        break;
      }
    }
    if (!accepted) {
      // No decrease left at machine precision: optimal when the projected
      // gradient is negligible against the problem's scale, failed otherwise.
      r.status = pg <= 1e-6 * (1.0 + g.lpNorm<Eigen::Infinity>()) ? BoxQpStatus::kConverged
                                                                    : BoxQpStatus::kFailed;
      r.objective = f;
      return r;
    }
  }
  r.status = BoxQpStatus::kMaxIterations;
  r.objective = f;
  return r;
}

}  // namespace sera::solvers
