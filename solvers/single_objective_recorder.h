#pragma once
// Bookkeeping shared by the single-objective adapters (NloptSolver,
// IpoptSolver): evaluation with an exact budget, a cache of the last point,
// the best point so far, the history, and why a run was stopped from inside
// a backend callback.

#include <atomic>
#include <chrono>
#include <cstdint>
#include <deque>
#include <exception>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "sera/solvers/gradient_problem.h"
#include "sera/solvers/problem.h"
#include "sera/solvers/solver.h"

namespace sera::solvers {

/// Why a backend was stopped from one of sera's callbacks.
enum class CallbackStop {
  kNone,             ///< Not stopped by sera; the backend ended on its own.
  kEvaluationBudget, ///< The next evaluation would exceed max_evaluations.
  kTimeLimit,        ///< max_time_s passed.
  kUserRequested,    ///< The stop flag became true.
  kException,        ///< Evaluate (or Gradient) threw; see exception().
  /// The point evaluated but its derivatives did not (a stencil point failed
  /// or Gradient returned false), so a gradient-based backend cannot go on.
  kGradientFailure,
};

/// SingleObjectiveRecorder is what a backend's C or C++ callback calls to
/// evaluate a single-objective Problem: it enforces the evaluation budget
/// exactly (finite-difference stencils included, so for a tuning problem it
/// counts simulations), the time limit and the stop flag, caches the last
/// point (backends ask for f, g and their derivatives at the same x in
/// separate calls), keeps the best point under constraint-domination with a
/// tolerance (feasible within constraint_tolerance first, then lowest f; else
/// lowest violation) and one IterationSummary per new point. It is for
/// adapter authors; users see only the Summary.
///
///   SingleObjectiveRecorder recorder(problem, settings);
///   const GradientEvaluation* e = recorder.Evaluate(x, /*need_gradient=*/true);
///   if (e == nullptr) { /* stop the backend: recorder.stop() says why */ }
///   recorder.Fill(&summary);
class SingleObjectiveRecorder {
 public:
  struct Settings {
    FiniteDifferenceOptions finite_difference;
    std::int64_t max_evaluations = 0;  ///< 0: unlimited
    double max_time_s = 0.0;           ///< 0: unlimited (s)
    const std::atomic<bool>* stop_requested = nullptr;
    double constraint_tolerance = 0.0;
  };

  SingleObjectiveRecorder(const Problem& problem, Settings settings);

  /// The value (and derivatives when need_gradient) at x, or nullptr when
  /// the run must stop (budget, time, stop flag, or an exception, which is
  /// caught and kept). x is first clamped into the bounds (backends may step
  /// outside by rounding; a tuning problem must never see a negative gain).
  /// Never throws. The pointer is valid until the next call.
  const GradientEvaluation* Evaluate(const Eigen::VectorXd& x, bool need_gradient);
  /// Looks x up among the most recent points; nullptr when not there.
  const GradientEvaluation* Find(const Eigen::VectorXd& x) const;

  CallbackStop stop() const { return stop_; }
  /// "evaluation budget of 100 used up", ...; empty when stop() == kNone.
  std::string StopMessage() const;
  std::exception_ptr exception() const { return exception_; }
  /// For a callback's own catch block: keeps the exception and stops.
  void SetException(std::exception_ptr error);
  /// For a callback that got an evaluation without usable derivatives.
  void SetGradientFailure(const Eigen::VectorXd& x);
  /// For a backend's per-iteration callback that sees the next iteration
  /// would not fit in the evaluation budget.
  void SetBudgetStop();
  /// Checks the stop flag and the time limit (setting stop() when one is
  /// hit); true when the run may go on.
  bool CheckLimits();

  std::int64_t evaluations() const { return evaluations_; }
  /// New points evaluated at the backend's request (stencils not counted).
  int points() const { return points_; }
  bool has_best() const { return best_.has_value(); }
  /// The best point so far; requires has_best().
  const Solution& best() const { return *best_; }
  /// True when a point is within the constraint tolerance and evaluated ok.
  bool IsFeasibleWithinTolerance(const Solution& solution) const;
  static Solution ToSolution(const PointEvaluation& value);

  /// Writes solutions (solution when given, else the best point), counts and
  /// history into summary; termination and message are the caller's.
  void Fill(Summary* summary, const std::optional<Solution>& solution = std::nullopt) const;

 private:
  bool Better(const Solution& a, const Solution& b) const;
  void Record(const GradientEvaluation& evaluation);
  double Elapsed() const;

  const Problem& problem_;
  Settings settings_;
  bool exact_gradient_ = false;
  std::chrono::steady_clock::time_point start_;
  std::int64_t evaluations_ = 0;
  std::int64_t failed_evaluations_ = 0;
  int points_ = 0;
  // The newest last; a handful is enough for backends that come back to
  // the current iterate after a few trial points.
  std::deque<GradientEvaluation> recent_;
  std::deque<bool> recent_has_gradient_;
  std::optional<Solution> best_;
  std::vector<IterationSummary> history_;
  CallbackStop stop_ = CallbackStop::kNone;
  std::exception_ptr exception_;
  Eigen::VectorXd gradient_failure_x_;
  Eigen::VectorXd lower_, upper_;
};

}  // namespace sera::solvers
