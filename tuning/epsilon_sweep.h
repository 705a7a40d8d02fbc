#pragma once
// The ε-constraint method (Haimes, Lasdon & Wismer 1971; Miettinen 1999,
// Sec. 3.2) on the PID tuning problem: a single-objective solver traces the
// (G1, G2) Pareto front one ε at a time, on a fixed simulation budget, so
// that its front can be compared with NSGA-II's at equal simulations.

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "sera/solvers/ipopt_solver.h"
#include "sera/solvers/nlopt_solver.h"
#include "sera/solvers/solver.h"
#include "sera/tuning/pid_tuning_problem.h"
#include "sera/tuning/scalarized_tuning_problem.h"

namespace sera::tuning {

/// Makes the solver of one scalarised solve: started at initial_point (dim
/// n), allowed at most max_evaluations problem evaluations (= simulations).
using ScalarSolverFactory = std::function<std::unique_ptr<solvers::Solver>(
    const Eigen::VectorXd& initial_point, std::int64_t max_evaluations)>;

/// A factory of NloptSolvers with these options, initial_point and
/// max_evaluations replaced per solve.
ScalarSolverFactory NloptSolverFactory(solvers::NloptOptions options);
/// A factory of IpoptSolvers with these options, initial_point and
/// max_evaluations replaced per solve.
ScalarSolverFactory IpoptSolverFactory(solvers::IpoptOptions options);

/// The Ipopt settings sera uses on the scalarised tuning problems: Ipopt's
/// defaults except mu_strategy = monotone with mu_init = 1e-3 and
/// nlp_scaling_method = none. Why: with a limited-memory Hessian Debian's
/// Ipopt 3.11 picks the adaptive barrier, whose mu of 1 to 10 outweighs a
/// normalised objective of order one, so from set 4 (its integral gains on
/// their lower bound 0) the first step chases the log barrier into a
/// diverging gain set (measured: F from 1.0 to 17 on the 32 s scenario,
/// then stuck at the divergence penalty; with these settings F = 0.055
/// after 385 simulations). Gradient-based scaling would spend a whole
/// finite-difference gradient (2n simulations) at the unpushed start, and our
/// normalised gradients are far below its threshold of 100 anyway.
solvers::IpoptOptions TuningIpoptOptions();

/// Options of RunEpsilonSweep.
struct EpsilonSweepOptions {
  /// ε-constraint solves between the two anchors, in [1, 1000].
  int num_epsilons = 4;
  /// Simulations for the whole sweep, the re-simulation of each solve's
  /// result included; at least 2 per solve: >= 2 (num_epsilons + 2).
  std::int64_t simulation_budget = 1000;
  /// Where the anchors start (dim 3 (6 + n), inside the bounds); empty:
  /// manual set 4 for the problem's arm.
  Eigen::VectorXd initial_point;
  /// Normalisation (ObjectiveScales::FromManualSet4); required.
  ObjectiveScales scales;
  /// As in WeightedSumTuningOptions, > 0.
  double divergence_penalty = 10.0;

  /// Checks every field; says which one and its allowed range.
  bool IsValid(std::string* why) const;
};

/// One solve of the sweep and the gain set it returned.
struct EpsilonSweepPoint {
  /// "min_g1" (anchor, weights (1, 0)), "min_g2" (anchor, weights (0, 1)) or
  /// "epsilon" (min G1 s.t. G2 <= epsilon_g2).
  std::string role;
  double epsilon_g2 = 0.0;  ///< the bound on G2 ("epsilon" only; 0 otherwise)
  solvers::Summary summary;
  Eigen::VectorXd gains;    ///< the solve's best point (dim n); empty if none
  /// The tuning problem's two objectives (ScalarisedObjectives: G1 and G2,
  /// or e.g. tracking and smoothness) of one evaluation of gains.
  double g1 = 0.0, g2 = 0.0;
  bool flew = false;              ///< that evaluation completed (every plant)
  bool meets_hard_goals = false;  ///< it flew and met every hard goal of the tuning problem
  std::int64_t simulations_after = 0;  ///< cumulative, this solve included
};

/// What RunEpsilonSweep returns.
struct EpsilonSweepResult {
  std::vector<EpsilonSweepPoint> points;  ///< anchors first, then ε from loose to tight
  /// The non-dominated (G1, G2) of the points that flew and met every hard
  /// goal, 2 x K, sorted by G1.
  Eigen::MatrixXd front;
  std::vector<Eigen::VectorXd> front_gains;  ///< K gain sets, front order
  std::int64_t simulations = 0;  ///< all simulations spent (<= simulation_budget)
  double wall_time_s = 0.0;      ///< (s)
  /// Why the sweep stopped short (anchors not ordered, a failed anchor);
  /// empty when every ε was solved.
  std::string note;

  /// The non-dominated (G1, G2) of the first k points (k = 1..points.size()),
  /// for hypervolume against points[k-1].simulations_after.
  Eigen::MatrixXd FrontAfter(std::size_t k) const;
};

/// Runs the ε-constraint method with the solvers that factory makes:
///  1. anchors (the payoff table's extremes): the weighted sum with weights
///     (1, 0) started from initial_point, then (0, 1) started from the first
///     anchor's gains (so that its G2 is at most the first anchor's);
///  2. num_epsilons bounds ε_k = G2_b (G2_a / G2_b)^(k / (K + 1)), k = K..1,
///     spaced geometrically between the anchors' control rates G2_a (min G1)
///     and G2_b (min G2), solved from the loosest to the tightest, each
///     started from the previous solve's gains;
///  3. each solve's gains are simulated once more for their (G1, G2).
/// Each solve gets an equal share of the simulations still left (a solve that
/// converges early leaves its rest to the later ones); the total never
/// exceeds simulation_budget. The factory's solver must take inequality
/// constraints for step 2 (NLopt COBYLA, SLSQP, ISRES, AUGLAG; Ipopt); one
/// that does not fails there with kInvalidInput, recorded in points.
///
///   EpsilonSweepOptions sweep;
///   sweep.scales = ObjectiveScales::FromManualSet4(tuning);
///   sweep.simulation_budget = 3060;                       // NSGA-II's Table 5.2 run
///   solvers::NloptOptions slsqp;
///   slsqp.algorithm = "SLSQP";
///   EpsilonSweepResult r = RunEpsilonSweep(tuning, NloptSolverFactory(slsqp), sweep);
///   double hv = solvers::Hypervolume(r.front, reference);
///
/// Throws std::invalid_argument for invalid options or a tuning problem
/// without G1 and G2; solver failures are reported in points, not thrown.
EpsilonSweepResult RunEpsilonSweep(const PidTuningProblem& tuning, const ScalarSolverFactory& factory,
                                   const EpsilonSweepOptions& options);

}  // namespace sera::tuning
