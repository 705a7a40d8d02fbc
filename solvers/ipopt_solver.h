#pragma once
// Ipopt (Wächter & Biegler 2006, "On the implementation of an interior-point
// filter line-search algorithm for large-scale nonlinear programming") behind
// sera's Solver interface, for single-objective problems with bounds and
// inequality constraints.

#include <atomic>
#include <cstdint>
#include <map>
#include <string>

#include <Eigen/Core>

#include "sera/solvers/gradient_problem.h"
#include "sera/solvers/problem.h"
#include "sera/solvers/solver.h"

namespace sera::solvers {

/// Options of IpoptSolver.
struct IpoptOptions {
  /// Starting point (dim n, inside the bounds); empty: the middle of the box
  /// (finite bounds needed then).
  Eigen::VectorXd initial_point;
  /// Ipopt's max_iter, >= 0.
  int max_iterations = 3000;
  /// Problem evaluations allowed, >= 0 (0: no limit), finite-difference
  /// stencils included (each gradient by central differences costs 2n), so
  /// for a tuning problem this is the simulation budget. Enforced exactly: an
  /// evaluation that would exceed it is refused and Ipopt stopped at its next
  /// iteration (a gradient that does not fit is never started).
  std::int64_t max_evaluations = 0;
  /// Wall-clock limit (s), >= 0; 0: none. Checked at every iteration and
  /// evaluation; reported as kMaxEvaluations with a message naming it.
  double max_time_s = 0.0;
  /// Ipopt's tol (scaled NLP error), > 0.
  double tolerance = 1e-8;
  /// Ipopt's constr_viol_tol, > 0; a point within it counts as feasible when
  /// sera picks the best point of a run stopped early.
  double constraint_tolerance = 1e-6;
  /// Any other Ipopt option by name, with its value as text; converted to
  /// the option's registered type (string, integer or number) and checked
  /// against its allowed values. An unknown name, a value of the wrong type
  /// or out of range is kInvalidInput naming the option. Applied after the
  /// defaults sera sets (hessian_approximation = limited-memory, no console
  /// output); tol, max_iter and constr_viol_tol must be set through the
  /// fields above, and hessian_approximation = exact is refused (sera's
  /// problems give no second derivatives).
  ///   options.ipopt_options["mu_strategy"] = "adaptive";
  ///   options.ipopt_options["limited_memory_max_history"] = "10";
  std::map<std::string, std::string> ipopt_options;
  /// Derivatives of problems that are not GradientProblems.
  FiniteDifferenceOptions finite_difference;
  /// Not owned; when it becomes true the run stops at the next iteration.
  const std::atomic<bool>* stop_requested = nullptr;

  /// Checks the fields that need no Ipopt instance; says which one and its
  /// allowed range. The named options are checked by the solver.
  bool IsValid(std::string* why) const;
};

/// IpoptSolver runs Ipopt's primal-dual interior-point method with a filter
/// line search (Wächter & Biegler 2006) on a single-objective Problem:
/// bounds become Ipopt's variable bounds, each g_j(x) <= 0 a constraint with
/// upper bound 0, and the Hessian of the Lagrangian is approximated by
/// limited-memory BFGS (Ipopt's hessian_approximation = limited-memory)
/// because sera's problems provide first derivatives at most. Derivatives
/// come from a GradientProblem when the problem is one, from central
/// differences (FiniteDifferenceOptions) otherwise. Use it for smooth
/// constrained problems, e.g. the ε-constraint scalarisation of the PID
/// tuning problem (tuning/scalarized_tuning_problem.h).
///
/// The TNLP lives in an Ipopt::SmartPtr and the IpoptApplication in another
/// (RAII; no option file is read and nothing is printed). Summary::solutions
/// holds Ipopt's final point when it converged, otherwise the best point it
/// evaluated (feasible within constraint_tolerance first, then lowest f);
/// iterations are Ipopt's, history has one entry per point evaluated,
/// evaluations count every Problem evaluation. Ipopt's status maps to the
/// termination: Solve_Succeeded, Solved_To_Acceptable_Level,
/// Feasible_Point_Found, Search_Direction_Becomes_Too_Small -> kConverged;
/// Maximum_Iterations_Exceeded -> kMaxIterations; the evaluation budget or
/// max_time_s -> kMaxEvaluations; Infeasible_Problem_Detected -> kFailure
/// ("infeasible"); invalid problem or options -> kInvalidInput; every other
/// error -> kFailure with Ipopt's status name. An exception thrown by the
/// problem is caught inside the callback, Ipopt is stopped, and Solve reports
/// kFailure with the exception's message.
///
///   sera::solvers::IpoptOptions options;
///   options.initial_point = x0;
///   options.ipopt_options["mu_strategy"] = "adaptive";
///   sera::solvers::Summary s = sera::solvers::IpoptSolver(options).Solve(problem);
///   if (s.IsSolutionUsable()) use(s.solutions[0].x);
class IpoptSolver final : public Solver {
 public:
  explicit IpoptSolver(IpoptOptions options) : options_(std::move(options)) {}
  std::string Name() const override { return "ipopt"; }
  const IpoptOptions& options() const { return options_; }
  /// Ipopt's status of the last Solve, e.g. "Solve_Succeeded"; empty when
  /// Ipopt did not run.
  const std::string& last_status() const { return last_status_; }

 private:
  bool ValidateOptions(const Problem& problem, std::string* why) const override;
  void DoSolve(const Problem& problem, Summary* summary) override;

  IpoptOptions options_;
  std::string last_status_;
};

}  // namespace sera::solvers
