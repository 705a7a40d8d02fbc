#pragma once
// Gradients for gradient-based single-objective solvers (NLopt's LD_*
// algorithms, Ipopt): an optional interface for problems that know their
// derivatives, and central finite differences for problems that do not.

#include <cstdint>
#include <string>

#include <Eigen/Core>

#include "sera/solvers/problem.h"

namespace sera::solvers {

/// A writable view of a matrix (an Eigen::MatrixXd or a block of one).
using MatrixRef = Eigen::Ref<Eigen::MatrixXd>;

/// GradientProblem is a single-objective Problem that also evaluates exact
/// first derivatives: the gradient of its objective f_0 and the Jacobian of
/// its inequality constraints. Derive from it when derivatives are cheap and
/// exact (an analytic function, automatic differentiation); gradient-based
/// solvers (NloptSolver with an LD_ algorithm, IpoptSolver) then use them.
/// Every other Problem still works with those solvers: they fall back to
/// CentralDifferences() below. Existing Problems need no change.
///
///   class Sphere final : public sera::solvers::GradientProblem {
///    public:
///     int NumObjectives() const override { return 1; }
///     Eigen::VectorXd LowerBounds() const override { return Eigen::VectorXd::Constant(3, -5.0); }
///     Eigen::VectorXd UpperBounds() const override { return Eigen::VectorXd::Constant(3, 5.0); }
///     bool Evaluate(ConstVectorRef x, VectorRef f, VectorRef) const override {
///       f[0] = x.squaredNorm(); return true; }
///     bool Gradient(ConstVectorRef x, VectorRef grad_f, MatrixRef) const override {
///       grad_f = 2.0 * x; return true; }
///   };
///
/// Like Evaluate, Gradient must be thread-safe and deterministic.
class GradientProblem : public Problem {
 public:
  /// Derivatives at x (dim n): grad_f (dim n) receives df_0/dx and
  /// jacobian_g (p x n, already sized) row j the gradient of g_j. Returns
  /// false on a numerical failure, like Evaluate.
  virtual bool Gradient(ConstVectorRef x, VectorRef grad_f, MatrixRef jacobian_g) const = 0;
};

/// How CentralDifferences() differentiates.
enum class DifferenceScheme {
  /// (f(x + h e_i) - f(x - h e_i)) / 2h: 2 evaluations per variable, error O(h^2).
  kCentral,
  /// Richardson extrapolation of the central difference, (4 D(h/2) - D(h)) / 3
  /// (Richardson 1911; Nocedal & Wright 2006, Sec. 8.1): 4 evaluations per
  /// variable, error O(h^4). For checking kCentral, or for noisy-free but
  /// strongly curved objectives.
  kRichardson,
};

/// Options of CentralDifferences().
struct FiniteDifferenceOptions {
  /// Relative step r: variable i moves by h_i = r max(1, |x_i|). The default
  /// is the cube root of the machine epsilon, 2^(-52/3) = 6.06e-6, which
  /// balances the O(h^2) truncation error of a central difference against the
  /// O(eps / h) round-off error (Nocedal & Wright 2006, Sec. 8.1). In (0, 0.1].
  double relative_step = 6.0554544523933395e-06;
  DifferenceScheme scheme = DifferenceScheme::kCentral;
  /// OpenMP threads for the stencil evaluations (Problem::EvaluateBatch), in
  /// [0, 4096]; 0 = OpenMP's default. The result does not depend on it.
  int num_threads = 1;

  /// Checks every field; says which one and its allowed range.
  bool IsValid(std::string* why) const;
};

/// A point with its value and first derivatives, as CentralDifferences() and
/// EvaluateWithGradient() return it.
struct GradientEvaluation {
  PointEvaluation value;     ///< f, g at x (solvers/problem.h)
  Eigen::VectorXd gradient;  ///< dim n: df_0/dx
  Eigen::MatrixXd jacobian;  ///< p x n: row j = dg_j/dx
  /// The value and every stencil point evaluated successfully (finite).
  bool ok = false;
  /// Problem::Evaluate calls spent (the point itself included unless it was
  /// passed in as known). For a closed-loop tuning problem: simulations.
  std::int64_t evaluations = 0;
  /// Of those, the evaluations that failed (Evaluate false or non-finite).
  std::int64_t failed_evaluations = 0;
};

/// Evaluations CentralDifferences() spends on the stencil of an n-variable
/// problem: 2n (kCentral) or 4n (kRichardson), plus one for the point itself
/// when its value is not known.
std::int64_t StencilEvaluations(int num_variables, DifferenceScheme scheme);

/// Value, gradient of f_0 and Jacobian of g at x (dim n, inside the bounds) by
/// finite differences, all points evaluated as one Problem::EvaluateBatch on
/// options.num_threads threads (so the result is identical for every thread
/// count). Variable i uses h_i = relative_step max(1, |x_i|), rounded so that
/// x_i + h_i - x_i == h_i exactly. Bounds are respected: where x_i - h_i or
/// x_i + h_i leaves [lower_i, upper_i] the second-order one-sided formula
/// (-3 f(x) + 4 f(x + h) - f(x + 2h)) / 2h (or its mirror) replaces the
/// central one, with h shrunk to fit when the box is narrower than 2h; a fixed
/// variable (lower == upper) gets a zero derivative. known_value, when given,
/// is the value at x and saves one evaluation (it is then only needed for the
/// one-sided formula). For problems without exact gradients: the
/// closed-loop tuning objectives are simulations through a non-templated
/// controller and integrator, so sera differentiates them this way.
///
///   sera::solvers::FiniteDifferenceOptions fd;
///   fd.num_threads = 0;
///   sera::solvers::GradientEvaluation d = sera::solvers::CentralDifferences(problem, x, fd);
///   if (d.ok) std::cout << d.gradient.transpose() << "\n";
///
/// Throws std::invalid_argument for invalid options or an x of the wrong size
/// or outside the bounds; rethrows what Evaluate throws.
GradientEvaluation CentralDifferences(const Problem& problem, const Eigen::VectorXd& x,
                                      const FiniteDifferenceOptions& options,
                                      const PointEvaluation* known_value = nullptr);

/// The value and derivatives of a single-objective problem at x: exact
/// (Evaluate + Gradient, one evaluation) when problem is a GradientProblem,
/// CentralDifferences() otherwise. What gradient-based solvers call.
GradientEvaluation EvaluateWithGradient(const Problem& problem, const Eigen::VectorXd& x,
                                        const FiniteDifferenceOptions& options,
                                        const PointEvaluation* known_value = nullptr);

}  // namespace sera::solvers
