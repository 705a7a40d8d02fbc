#pragma once
// Single-objective scalarisations of the two-objective PID tuning problem
// (5.25) for gradient and single-objective tuners (NLopt, Ipopt): a weighted
// sum of normalised G1 and G2, and the ε-constraint problem min G1 subject to
// G2 <= ε (Haimes, Lasdon & Wismer 1971; Miettinen 1999, Sec. 3.2). "G1" and
// "G2" stand for the tuning problem's two objectives (its g1 and g2 goals,
// else its first two soft goals, e.g. tracking and smoothness).
//
// Hard goals of the tuning problem (v_j <= 1) are kept: the ε-constraint
// problem, already constrained, gets one constraint v_j - 1 <= 0 per hard
// goal; the weighted sum stays bound-constrained (so BOBYQA runs it) and adds
// the exact L1 penalty hard_goal_penalty * sum_j max(0, v_j - 1) (Fletcher
// 1987, §12.3), each term capped at kGoalViolationCap as in NSGA-II.
//
// Derivatives: each evaluation is one closed-loop simulation through a
// non-templated controller and integrator, so automatic differentiation
// through it is impractical; the gradient solvers difference these problems
// by central differences (solvers/gradient_problem.h, relative step
// 6.06e-6 by default), which tests/tuning/scalarized_tuning_problem_test.cc
// checks against Richardson extrapolation.

#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "sera/solvers/problem.h"
#include "sera/tuning/pid_tuning_problem.h"

namespace sera::tuning {

/// Indices (into the tuning problem's objectives) of "G1" and "G2": its g1
/// and g2 goals, else its first two soft goals. Throws std::invalid_argument
/// when it has fewer than two objectives.
std::pair<int, int> ScalarisedObjectives(const PidTuningProblem& tuning);

/// The values G1 and G2 are divided by, so that both scalarisations work
/// with numbers of order one whatever the arm and scenario. sera uses the
/// objectives of manual set 4 (seed Table 5.3, the experts' best) on the same
/// plant and scenario: a normalised objective of 1 means "as good as set 4".
///
///   ObjectiveScales scales = ObjectiveScales::FromManualSet4(problem);  // one simulation
struct ReferenceScales;

struct ObjectiveScales {
  double g1 = 0.0;  ///< > 0, finite (G1's units: m^2 and deg^2 summed over samples)
  double g2 = 0.0;  ///< > 0, finite (G2's units: N^2 and (N m)^2 summed over samples)

  /// Checks both fields; says which one and what is allowed.
  bool IsValid(std::string* why) const;
  /// G1 and G2 of one simulation of gains (dim 3 (6 + n)) on problem. Throws
  /// std::invalid_argument when that simulation diverges or gives a G <= 0.
  static ObjectiveScales FromGains(const PidTuningProblem& problem, const Eigen::VectorXd& gains);
  /// FromGains with manual set 4 for the problem's arm (one simulation).
  static ObjectiveScales FromManualSet4(const PidTuningProblem& problem);
  /// The scales of the first candidate (name, gains) that flies with both
  /// objectives > 0 (`tuning.reference_gains`: the config's gains, then set
  /// 4, set 3, set 2, set 1). The documented fallback when none flies: unit
  /// scales (1, 1), i.e. the objectives unscaled, which suits the
  /// Bryson-normalised tracking and smoothness (already of order one).
  static ReferenceScales FromReferences(const PidTuningProblem& problem,
                                        const std::vector<std::pair<std::string, Eigen::VectorXd>>& candidates);
};

/// Scales and where they came from.
struct ReferenceScales {
  ObjectiveScales scales;
  std::string source;  ///< the candidate's name, or "unit scales (fallback)"
  std::string note;    ///< why the fallback was used; empty otherwise
};

/// Options of WeightedSumTuningProblem.
struct WeightedSumTuningOptions {
  double weight_g1 = 0.5;  ///< >= 0; weight_g1 + weight_g2 > 0
  double weight_g2 = 0.5;  ///< >= 0
  ObjectiveScales scales;  ///< required (ObjectiveScales::FromManualSet4)
  /// A diverged simulation scores divergence_penalty (1 + fraction of the
  /// run not completed), > 0: a barrier above any gain set worth keeping
  /// (set 4 scores weight_g1 + weight_g2 = 1 with the default weights),
  /// larger the earlier the divergence, so a local tuner started from a
  /// flying gain set never accepts a diverging one.
  double divergence_penalty = 10.0;
  /// Weight of the hard goals' L1 penalty, >= 0 (0 ignores them): a gain
  /// set 10 % beyond one hard goal pays 1 by default, what set 4 scores in
  /// all with the default weights. Unused when the tuning problem has no
  /// hard goal.
  double hard_goal_penalty = 10.0;

  /// Checks every field; says which one and its allowed range.
  bool IsValid(std::string* why) const;
};

/// WeightedSumTuningProblem is the single-objective problem
///   min_K  F(K) = w1 G1(K) / s1 + w2 G2(K) / s2 + P sum_j min(max(0, v_j(K) - 1), C)
/// over LB <= K <= UB, with the 27 gains and bounds of a PidTuningProblem
/// (whose objectives must include G1 and G2, or two soft goals), s =
/// ObjectiveScales, v_j its hard goals' values, P = hard_goal_penalty, C =
/// kGoalViolationCap. When the simulation diverges, F = divergence_penalty
/// (1 + fraction not completed) + P C (number of hard goals): above the
/// penalty of any flying gain set. Unconstrained
/// (bounds only), so every NLopt algorithm runs it, BOBYQA included. Use it
/// to tune one gain set with a single-objective solver for a fixed
/// trade-off; weights (1, 0) and (0, 1) give the anchors of the front.
///
///   PidTuningProblem tuning(simulator, nominal, controller_options, {});
///   WeightedSumTuningOptions ws;
///   ws.scales = ObjectiveScales::FromManualSet4(tuning);
///   WeightedSumTuningProblem problem(tuning, ws);
///   solvers::NloptOptions o;
///   o.algorithm = "BOBYQA";
///   o.initial_point = PidGains::Named("set4", 3).ToVector();
///   o.max_evaluations = 500;                       // simulations
///   solvers::Summary s = solvers::NloptSolver(o).Solve(problem);
///
/// It keeps a reference to the tuning problem, which must outlive it.
/// Thread-safe like the tuning problem (parallel finite differences).
class WeightedSumTuningProblem final : public solvers::Problem {
 public:
  /// Throws std::invalid_argument for invalid options or a tuning problem
  /// without G1 or G2.
  WeightedSumTuningProblem(const PidTuningProblem& tuning, WeightedSumTuningOptions options);

  std::string Name() const override { return "pid_tuning_weighted_sum"; }
  int NumObjectives() const override { return 1; }
  Eigen::VectorXd LowerBounds() const override { return tuning_.LowerBounds(); }
  Eigen::VectorXd UpperBounds() const override { return tuning_.UpperBounds(); }
  bool Evaluate(solvers::ConstVectorRef x, solvers::VectorRef f, solvers::VectorRef g) const override;

  const WeightedSumTuningOptions& options() const { return options_; }
  const PidTuningProblem& tuning() const { return tuning_; }

 private:
  const PidTuningProblem& tuning_;
  WeightedSumTuningOptions options_;
  int g1_index_ = 0, g2_index_ = 1;
};

/// Options of EpsilonConstraintTuningProblem.
struct EpsilonConstraintTuningOptions {
  /// The bound ε on G2, in G2's own units (not normalised), > 0 and finite.
  double epsilon_g2 = 0.0;
  ObjectiveScales scales;  ///< required
  /// As in WeightedSumTuningOptions: F = divergence_penalty (1 + fraction
  /// not completed) on divergence, > 0.
  double divergence_penalty = 10.0;

  bool IsValid(std::string* why) const;
};

/// EpsilonConstraintTuningProblem is the ε-constraint problem
///   min_K  G1(K) / s1
///   s.t.   g0 = (G2(K) - ε) / s2 <= 0          (control rate bounded by ε)
///          g1 = fraction of the run not completed <= 0   (the simulation flies)
///          g(2+j) = min(v_j(K) - 1, kGoalViolationCap) <= 0   (hard goal j met)
/// over the gains and bounds of a PidTuningProblem; the objective is
/// divergence_penalty (1 + fraction not completed) when the simulation
/// diverges (g1 > 0 then too; g0 is computed from the partial run; every
/// hard goal's constraint is kGoalViolationCap).
/// Constrained: run it with a solver that takes inequality constraints
/// (NLopt COBYLA, SLSQP, ISRES, AUGLAG; Ipopt). Solving it for a sequence of
/// ε traces the Pareto front, its non-convex parts included (RunEpsilonSweep
/// in tuning/epsilon_sweep.h).
///
///   EpsilonConstraintTuningOptions ec;
///   ec.epsilon_g2 = 0.5 * scales.g2;      // half set 4's control rate
///   ec.scales = scales;
///   EpsilonConstraintTuningProblem problem(tuning, ec);
///   solvers::Summary s = solvers::IpoptSolver(ipopt_options).Solve(problem);
///
/// It keeps a reference to the tuning problem, which must outlive it.
class EpsilonConstraintTuningProblem final : public solvers::Problem {
 public:
  /// Throws std::invalid_argument for invalid options or a tuning problem
  /// without G1 or G2.
  EpsilonConstraintTuningProblem(const PidTuningProblem& tuning, EpsilonConstraintTuningOptions options);

  std::string Name() const override { return "pid_tuning_epsilon_constraint"; }
  int NumObjectives() const override { return 1; }
  /// 2 + the tuning problem's hard goals.
  int NumInequalityConstraints() const override {
    return 2 + static_cast<int>(tuning_.constraint_goals().size());
  }
  Eigen::VectorXd LowerBounds() const override { return tuning_.LowerBounds(); }
  Eigen::VectorXd UpperBounds() const override { return tuning_.UpperBounds(); }
  bool Evaluate(solvers::ConstVectorRef x, solvers::VectorRef f, solvers::VectorRef g) const override;

  const EpsilonConstraintTuningOptions& options() const { return options_; }

 private:
  const PidTuningProblem& tuning_;
  EpsilonConstraintTuningOptions options_;
  int g1_index_ = 0, g2_index_ = 1;
};

}  // namespace sera::tuning
