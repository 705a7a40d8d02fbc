#pragma once
// The solver abstraction: a Solver takes a Problem and its own Options and
// returns a Summary. Solve() validates, times and catches; DoSolve() works.

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "sera/solvers/problem.h"

namespace sera::solvers {

/// How a Solve() ended.
enum class TerminationType {
  kNotRun,          ///< Solve() has not been called.
  kMaxIterations,   ///< The iteration (generation) budget was used up.
  kMaxEvaluations,  ///< The evaluation budget was used up.
  kConverged,       ///< A convergence test of the solver was met.
  kUserRequested,   ///< An observer or the stop flag asked to stop.
  kInvalidInput,    ///< The options or the problem were invalid; nothing ran.
  kFailure,         ///< The solver or the problem failed (exception, backend error).
};

/// "max_iterations", "converged", ...: a stable name for reports and JSON.
const char* TerminationTypeName(TerminationType type);

/// One point a solver returns, with everything known about it.
struct Solution {
  Eigen::VectorXd x;  ///< Decision variables, dim n.
  Eigen::VectorXd f;  ///< Objectives, dim m.
  Eigen::VectorXd g;  ///< Inequality constraint values g_j(x) (feasible when <= 0), dim p.
  /// sum_j max(0, g_j); +inf when the evaluation failed.
  double constraint_violation = 0.0;
  /// False when Problem::Evaluate returned false or produced a non-finite value.
  bool evaluated_ok = true;
  bool feasible() const { return evaluated_ok && constraint_violation == 0.0; }
};

/// What happened in one iteration (a generation for NSGA-II). Counts are
/// cumulative from the start of the run, resumed runs included.
struct IterationSummary {
  int iteration = 0;                 ///< 0 = initial population / starting point.
  std::int64_t evaluations = 0;      ///< Problem evaluations so far.
  std::int64_t failed_evaluations = 0;  ///< Of which Evaluate failed.
  double wall_time_s = 0.0;          ///< Seconds since the run started (s).
  int feasible_count = 0;            ///< Feasible points in the current population.
  int front_size = 0;                ///< Points in the current best front.
  /// Hypervolume of the feasible non-dominated points against the solver's
  /// reference point; NaN when no reference point was given.
  double hypervolume = std::numeric_limits<double>::quiet_NaN();
  /// Smallest first objective among feasible points (the cost, for
  /// single-objective solvers); NaN when none is feasible.
  double best_objective = std::numeric_limits<double>::quiet_NaN();
  /// Smallest constraint violation in the population.
  double min_constraint_violation = std::numeric_limits<double>::quiet_NaN();
};

/// The result of Solver::Solve. It starts as "not run"; Solve fills it.
///
///   sera::solvers::Summary summary = solver.Solve(problem);
///   if (!summary.IsSolutionUsable()) throw std::runtime_error(summary.message);
///   std::cout << summary.BriefReport() << "\n";
struct Summary {
  std::string solver_name;
  std::string problem_name;
  TerminationType termination = TerminationType::kNotRun;
  std::string message = "Solve was not called.";
  /// Multi-objective solvers: the non-dominated points of the final
  /// population (feasible ones when any is feasible), sorted lexicographically
  /// by f, without duplicate x. Single-objective solvers: the best point.
  std::vector<Solution> solutions;
  std::int64_t evaluations = 0;         ///< Total, resumed runs included.
  std::int64_t failed_evaluations = 0;  ///< Evaluations where Evaluate failed.
  /// Per inequality constraint j: evaluations with g_j > 0, over every
  /// session of a resumed run (NSGA-II; empty for solvers that do not count).
  std::vector<std::int64_t> violating_evaluations;
  int iterations = 0;                   ///< Completed iterations (generations), total.
  double wall_time_s = 0.0;             ///< Seconds spent in this Solve() call (s).
  /// Of wall_time_s: inside the problem's evaluations, and in the observers
  /// (progress, checkpoints); the rest is the solver's own work. Solvers
  /// that do not measure it leave both 0 (NSGA-II measures).
  double evaluation_wall_time_s = 0.0;
  double observer_wall_time_s = 0.0;
  std::vector<IterationSummary> history;  ///< One entry per iteration, 0 first.

  /// True when the run ended normally (budget, convergence or a stop request)
  /// and returned at least one solution.
  bool IsSolutionUsable() const;
  /// One line: solver, problem, termination, counts, time.
  std::string BriefReport() const;
};

/// Solver is the base of every sera optimiser (NSGA-II here; NLopt, Ipopt
/// and Ceres adapters beside it). Its public Solve() checks the problem and
/// the options, times the run and turns exceptions into a kFailure summary;
/// subclasses implement the private DoSolve(). A solver never prints: progress
/// goes to observers given in its Options.
///
///   sera::solvers::Nsga2Options options;
///   options.generations = 100;
///   sera::solvers::Nsga2 solver(options);
///   sera::solvers::Summary summary = solver.Solve(problem);
class Solver {
 public:
  virtual ~Solver() = default;

  /// Runs the solver. Never throws for a bad problem, bad options or a failed
  /// run: those come back as kInvalidInput / kFailure with a message.
  Summary Solve(const Problem& problem);

  /// Short solver name for reports, e.g. "nsga2".
  virtual std::string Name() const = 0;

 private:
  /// Checks the options against the problem (sizes, objectives the solver
  /// supports). The problem has passed CheckProblem already.
  virtual bool ValidateOptions(const Problem& problem, std::string* why) const = 0;
  /// Does the work and fills summary (termination, message, solutions,
  /// counts, history). wall_time_s is set by Solve.
  virtual void DoSolve(const Problem& problem, Summary* summary) = 0;
};

}  // namespace sera::solvers
