#pragma once
// Dense box-constrained convex quadratic programming by projected Newton
// (Bertsekas 1982, "Projected Newton methods for optimization problems with
// simple constraints", SIAM J. Control Optim. 20(2)):
//
//   minimise 1/2 x^T H x + g^T x   subject to  lower <= x <= upper,
//
// H symmetric positive definite. Each iteration fixes the variables at a bound
// whose gradient pushes outward, takes the Newton step on the free ones
// (Cholesky of H_FF), and backtracks along the projected arc (Armijo). It is
// meant for small dense problems solved many times, like a condensed MPC
// step (70 variables at N = M = 10), with a warm start.
//
//   BoxQpOptions options;
//   BoxQpResult r = SolveBoxQp(H, g, lower, upper, warm_start, options);
//   if (r.status == BoxQpStatus::kConverged) apply(r.x);

#include <string>

#include <Eigen/Core>

namespace sera::solvers {

struct BoxQpOptions {
  int max_iterations = 50;
  /// Stop when the projected gradient's infinity norm is below this.
  double gradient_tolerance = 1e-8;
  /// Wall-clock cap on one solve (s); 0: none. When it is reached the
  /// iterate so far is returned with kTimeLimit: projected Newton only
  /// accepts decreasing, feasible steps, so that iterate is the best one
  /// found and inside the box. (A cap makes the result depend on the
  /// machine's speed: a tuning that must be reproducible leaves it at 0.)
  double max_time_s = 0.0;
  bool IsValid(std::string* why) const;
};

enum class BoxQpStatus { kConverged, kMaxIterations, kTimeLimit, kFailed };
const char* ToString(BoxQpStatus status);

struct BoxQpResult {
  Eigen::VectorXd x;
  BoxQpStatus status = BoxQpStatus::kFailed;
  int iterations = 0;
  double objective = 0.0;
  double projected_gradient_norm = 0.0;
  int active_bounds = 0;
};

/// x0 (may be empty) is projected onto the box and used as the start.
/// Throws std::invalid_argument on mismatched sizes or lower > upper.
BoxQpResult SolveBoxQp(const Eigen::MatrixXd& hessian, const Eigen::VectorXd& gradient,
                       const Eigen::VectorXd& lower, const Eigen::VectorXd& upper,
                       const Eigen::VectorXd& x0, const BoxQpOptions& options = {});

}  // namespace sera::solvers
