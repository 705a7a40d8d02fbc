#pragma once
// NLopt (Johnson, "The NLopt nonlinear-optimization package") behind sera's
// Solver interface, for single-objective problems with bounds and inequality
// constraints.

#include <atomic>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "sera/solvers/gradient_problem.h"
#include "sera/solvers/problem.h"
#include "sera/solvers/solver.h"

namespace sera::solvers {

/// Options of NloptSolver. Every stopping criterion that is met ends the run;
/// a criterion at 0 is off.
struct NloptOptions {
  /// NLopt's algorithm: its own name ("LN_BOBYQA", "LD_SLSQP", ..., any case)
  /// or a short alias: BOBYQA, COBYLA, NELDERMEAD, SBPLX, NEWUOA, PRAXIS
  /// (derivative-free local), CRS2, ISRES, DIRECT, DIRECT_L, ESCH (global,
  /// derivative-free, finite bounds needed), LBFGS, SLSQP, MMA, CCSAQ,
  /// TNEWTON, VAR2 (gradient-based local), AUGLAG, MLSL (need
  /// local_algorithm). NloptAlgorithmNames() lists all.
  std::string algorithm = "LN_BOBYQA";
  /// The subsidiary algorithm of AUGLAG and MLSL (same names); empty otherwise.
  std::string local_algorithm;
  /// Starting point (dim n, inside the bounds); empty: the middle of the box
  /// (finite bounds needed then).
  Eigen::VectorXd initial_point;
  /// Initial step of derivative-free algorithms (dim n, each > 0); empty:
  /// NLopt's heuristic (a quarter of the box, or 3/4 of the distance to a
  /// nearer bound) raised to at least 1% of the box, so that a variable
  /// resting just above a bound still moves.
  Eigen::VectorXd initial_step;
  /// Stop when an iteration changes f by less than relative_ftol |f|, in [0, 1).
  double relative_ftol = 1e-10;
  /// Stop when an iteration changes f by less than absolute_ftol, >= 0.
  double absolute_ftol = 0.0;
  /// Stop when an iteration changes every x_i by less than relative_xtol |x_i|, in [0, 1).
  double relative_xtol = 1e-8;
  /// Stop when an iteration changes every x_i by less than absolute_xtol, >= 0.
  double absolute_xtol = 0.0;
  /// Stop as soon as a feasible f <= stop_value is found; -inf: off.
  double stop_value = -std::numeric_limits<double>::infinity();
  /// Problem evaluations allowed, >= 1, finite-difference stencils included
  /// (a gradient by central differences costs 2n of them), so for a tuning
  /// problem this is the simulation budget. Enforced exactly: an evaluation
  /// (or a whole stencil) that would exceed it is not started.
  std::int64_t max_evaluations = 10000;
  /// Wall-clock limit (s), >= 0; 0: none. Reported as kMaxEvaluations (a
  /// budget) with a message naming the time limit.
  double max_time_s = 0.0;
  /// Tolerance of each inequality constraint g_j <= tol, >= 0; a point
  /// within it counts as feasible when the best point is chosen.
  double constraint_tolerance = 1e-8;
  /// Population of CRS2, ISRES, ESCH, MLSL, >= 0; 0: NLopt's default.
  int population = 0;
  /// Seed of NLopt's generator (nlopt_srand) for the stochastic algorithms
  /// (CRS2, ISRES, ESCH, MLSL): equal seeds give identical runs.
  std::uint64_t seed = 1;
  /// Derivatives of problems that are not GradientProblems (LD_ algorithms).
  FiniteDifferenceOptions finite_difference;
  /// Not owned; when it becomes true the run stops before the next evaluation.
  const std::atomic<bool>* stop_requested = nullptr;

  /// Checks every field alone (not against a problem); says which one and
  /// its allowed range.
  bool IsValid(std::string* why) const;
};

/// NloptSolver runs one of NLopt's algorithms (Johnson, NLopt; see each
/// algorithm's paper there: BOBYQA Powell 2009, COBYLA Powell 1994,
/// Nelder & Mead 1965, CRS2 Kaelo & Ali 2006, ISRES Runarsson & Yao 2005,
/// DIRECT Jones et al. 1993, L-BFGS Liu & Nocedal 1989, SLSQP Kraft 1988,
/// MMA Svanberg 2002) on a single-objective Problem with bounds and, where
/// the algorithm supports them (COBYLA, ISRES, SLSQP, MMA, CCSAQ, AUGLAG,
/// ORIG_DIRECT), inequality constraints g_j <= 0; an algorithm that does not
/// is refused with kInvalidInput naming the ones that do. Use it for cheap or
/// smooth single-objective problems, e.g. the weighted-sum and ε-constraint
/// scalarisations of the PID tuning problem (tuning/scalarized_tuning_problem.h).
///
/// Gradient-based algorithms take exact derivatives from a GradientProblem
/// and central differences (FiniteDifferenceOptions) otherwise. Every point
/// NLopt asks for is recorded: Summary::solutions holds the best one
/// (feasible within constraint_tolerance first, then lowest f), history one
/// entry per point, iterations the number of points (NLopt has no other
/// notion of an iteration), evaluations every Problem evaluation. NLopt's
/// result maps to the termination: success, stop_value, ftol, xtol ->
/// kConverged; maxeval or max_time_s -> kMaxEvaluations; round-off limited ->
/// kConverged with the best point kept (the result is usable; the message
/// says so); invalid arguments -> kInvalidInput; failure -> kFailure with
/// NLopt's own message; a converged run whose best point is infeasible ->
/// kFailure ("no feasible point"). An exception thrown by the problem never
/// crosses NLopt's C callback: it is caught, NLopt is forced to stop, and
/// Solve reports kFailure with the exception's message (counts and the best
/// point so far kept in the Summary).
///
///   sera::solvers::NloptOptions options;
///   options.algorithm = "SLSQP";
///   options.initial_point = x0;
///   options.max_evaluations = 2000;
///   sera::solvers::Summary s = sera::solvers::NloptSolver(options).Solve(problem);
///   if (s.IsSolutionUsable()) use(s.solutions[0].x);
class NloptSolver final : public Solver {
 public:
  explicit NloptSolver(NloptOptions options) : options_(std::move(options)) {}
  /// "nlopt/LN_BOBYQA" (the canonical name of the algorithm).
  std::string Name() const override;
  const NloptOptions& options() const { return options_; }
  /// NLopt's own result of the last Solve, e.g. "NLOPT_XTOL_REACHED"; empty
  /// when NLopt did not run.
  const std::string& last_result() const { return last_result_; }

 private:
  bool ValidateOptions(const Problem& problem, std::string* why) const override;
  void DoSolve(const Problem& problem, Summary* summary) override;

  NloptOptions options_;
  std::string last_result_;
};

/// Every algorithm name NLopt knows ("GN_DIRECT", ..., "LD_SLSQP", ...).
std::vector<std::string> NloptAlgorithmNames();
/// NLopt's canonical name for an algorithm name or alias (see
/// NloptOptions::algorithm), e.g. "bobyqa" -> "LN_BOBYQA". Throws
/// std::invalid_argument naming the unknown name and the aliases.
std::string ResolveNloptAlgorithm(const std::string& name);
/// Whether the (resolved) algorithm uses derivatives: LD_ and GD_ ones.
bool NloptAlgorithmUsesGradient(const std::string& canonical_name);
/// Whether it accepts inequality constraints (asked of NLopt itself).
bool NloptAlgorithmSupportsInequalities(const std::string& canonical_name);

}  // namespace sera::solvers
