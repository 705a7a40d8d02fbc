#include "sera/tuning/scalarized_tuning_problem.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "sera/tuning/pid_gains.h"

namespace sera::tuning {
namespace {

// Positions of the two objectives: G1 and G2 when both are objectives, else
// the first two (e.g. tracking and smoothness).
void FindObjectives(const PidTuningProblem& tuning, int* g1, int* g2) {
  const auto& goals = tuning.goals();
  const auto& objectives = tuning.objective_goals();
  *g1 = *g2 = -1;
  for (size_t i = 0; i < objectives.size(); ++i) {
    if (goals[objectives[i]].type == GoalType::kG1) *g1 = static_cast<int>(i);
    if (goals[objectives[i]].type == GoalType::kG2) *g2 = static_cast<int>(i);
  }
  if (*g1 >= 0 && *g2 >= 0) return;
  if (objectives.size() < 2)
    throw std::invalid_argument("scalarised tuning problem: the tuning problem needs two objectives (g1 and g2, or two soft goals)");
  *g1 = 0;
  *g2 = 1;
}

// One evaluation: the two objectives, the fraction not completed and, per
// hard goal, min(v - 1, kGoalViolationCap) (the cap when diverged).
struct TwoObjectives {
  double f1 = 0.0, f2 = 0.0, not_completed = 0.0;
  Eigen::VectorXd hard_violation;
};

bool EvaluateTwo(const PidTuningProblem& tuning, solvers::ConstVectorRef x, int i1, int i2, TwoObjectives* out) {
  const GoalEvaluation e = tuning.EvaluateGoals(x);
  Eigen::VectorXd f(tuning.NumObjectives()), g(tuning.NumInequalityConstraints());
  tuning.Score(e, f, g);
  out->not_completed = e.diverged ? e.fraction_not_completed : 0.0;
  out->f1 = e.diverged ? e.goal_values[tuning.objective_goals()[i1]] : f[i1];
  out->f2 = e.diverged ? e.goal_values[tuning.objective_goals()[i2]] : f[i2];
  // Score leaves the goals' constraints at 0 for a diverged run: count them failed.
  if (e.diverged) {
    out->hard_violation = Eigen::VectorXd::Constant(g.size() - 1, kGoalViolationCap);
  } else {
    out->hard_violation = g.tail(g.size() - 1);
  }
  return std::isfinite(out->f1) && std::isfinite(out->f2);
}

bool PenaltyIsValid(double penalty, std::ostringstream& out) {
  if (penalty > 0.0 && std::isfinite(penalty)) return true;
  out << "divergence_penalty: expected a finite value > 0, got " << penalty;
  return false;
}

bool Finish(std::ostringstream& out, std::string* why) {
  if (out.str().empty()) return true;
  if (why != nullptr) *why = out.str();
  return false;
}

}  // namespace

std::pair<int, int> ScalarisedObjectives(const PidTuningProblem& tuning) {
  int g1 = 0, g2 = 1;
  FindObjectives(tuning, &g1, &g2);
  return {g1, g2};
}

bool ObjectiveScales::IsValid(std::string* why) const {
  std::ostringstream out;
  if (!(g1 > 0.0 && std::isfinite(g1))) {
    out << "scales.g1: expected a finite value > 0 (e.g. set 4's G1), got " << g1;
  } else if (!(g2 > 0.0 && std::isfinite(g2))) {
    out << "scales.g2: expected a finite value > 0 (e.g. set 4's G2), got " << g2;
  }
  return Finish(out, why);
}

ObjectiveScales ObjectiveScales::FromGains(const PidTuningProblem& problem, const Eigen::VectorXd& gains) {
  const GoalEvaluation e = problem.EvaluateGoals(gains);
  if (e.diverged) {
    const SimulationResult& result = e.runs[e.worst_plant];
    throw std::invalid_argument("objective scales: the reference gains diverge at t = " +
                                std::to_string(result.diverged_at_s.value_or(0.0)) + " s (" +
                                result.divergence_reason + "); pick gains that fly this scenario");
  }
  int i1 = 0, i2 = 1;
  FindObjectives(problem, &i1, &i2);
  ObjectiveScales scales{e.goal_values[problem.objective_goals()[i1]], e.goal_values[problem.objective_goals()[i2]]};
  std::string why;
  if (!scales.IsValid(&why)) throw std::invalid_argument("objective scales: " + why);
  return scales;
}

ObjectiveScales ObjectiveScales::FromManualSet4(const PidTuningProblem& problem) {
  return FromGains(problem, PidGains::Named("set4", problem.simulator().plant().num_links()).ToVector());
}

ReferenceScales ObjectiveScales::FromReferences(const PidTuningProblem& problem,
                                                const std::vector<std::pair<std::string, Eigen::VectorXd>>& candidates) {
  std::string tried;
  for (const auto& [name, gains] : candidates) {
    try {
      return {FromGains(problem, gains), name, ""};
    } catch (const std::invalid_argument& e) {
      tried += (tried.empty() ? "" : "; ") + name + ": " + e.what();
    }
  }
  return {ObjectiveScales{1.0, 1.0}, "unit scales (fallback)",
          "no reference gain set flies this case (" + tried + "); the objectives are used unscaled"};
}

bool WeightedSumTuningOptions::IsValid(std::string* why) const {
  std::ostringstream out;
  if (!(weight_g1 >= 0.0 && std::isfinite(weight_g1))) {
    out << "weight_g1: expected a finite value >= 0, got " << weight_g1;
  } else if (!(weight_g2 >= 0.0 && std::isfinite(weight_g2))) {
    out << "weight_g2: expected a finite value >= 0, got " << weight_g2;
  } else if (!(weight_g1 + weight_g2 > 0.0)) {
    out << "weight_g1, weight_g2: expected a positive sum, got both 0";
  } else if (std::string scale_why; !scales.IsValid(&scale_why)) {
    out << scale_why;
  } else if (PenaltyIsValid(divergence_penalty, out) && !(hard_goal_penalty >= 0.0 && std::isfinite(hard_goal_penalty))) {
    out << "hard_goal_penalty: expected a finite value >= 0, got " << hard_goal_penalty;
  }
  return Finish(out, why);
}

WeightedSumTuningProblem::WeightedSumTuningProblem(const PidTuningProblem& tuning,
                                                   WeightedSumTuningOptions options)
    : tuning_(tuning), options_(options) {
  std::string why;
  if (!options_.IsValid(&why)) throw std::invalid_argument("weighted-sum tuning: " + why);
  FindObjectives(tuning_, &g1_index_, &g2_index_);
}

bool WeightedSumTuningProblem::Evaluate(solvers::ConstVectorRef x, solvers::VectorRef f,
                                        solvers::VectorRef) const {
  TwoObjectives e;
  if (!EvaluateTwo(tuning_, x, g1_index_, g2_index_, &e)) return false;
  // The exact L1 penalty of the hard goals; every one capped when diverged.
  const double penalty = options_.hard_goal_penalty * e.hard_violation.cwiseMax(0.0).sum();
  if (e.not_completed > 0.0) {
    f[0] = options_.divergence_penalty * (1.0 + e.not_completed) + penalty;
  } else {
    f[0] = options_.weight_g1 * e.f1 / options_.scales.g1 + options_.weight_g2 * e.f2 / options_.scales.g2 + penalty;
  }
  return std::isfinite(f[0]);
}

bool EpsilonConstraintTuningOptions::IsValid(std::string* why) const {
  std::ostringstream out;
  if (!(epsilon_g2 > 0.0 && std::isfinite(epsilon_g2))) {
    out << "epsilon_g2: expected a finite value > 0 (a bound on G2 in its own units), got " << epsilon_g2;
  } else if (std::string scale_why; !scales.IsValid(&scale_why)) {
    out << scale_why;
  } else {
    PenaltyIsValid(divergence_penalty, out);
  }
  return Finish(out, why);
}

EpsilonConstraintTuningProblem::EpsilonConstraintTuningProblem(const PidTuningProblem& tuning,
                                                               EpsilonConstraintTuningOptions options)
    : tuning_(tuning), options_(options) {
  std::string why;
  if (!options_.IsValid(&why)) throw std::invalid_argument("epsilon-constraint tuning: " + why);
  FindObjectives(tuning_, &g1_index_, &g2_index_);
}

bool EpsilonConstraintTuningProblem::Evaluate(solvers::ConstVectorRef x, solvers::VectorRef f,
                                              solvers::VectorRef g) const {
  TwoObjectives e;
  if (!EvaluateTwo(tuning_, x, g1_index_, g2_index_, &e)) return false;
  f[0] = e.not_completed > 0.0 ? options_.divergence_penalty * (1.0 + e.not_completed) : e.f1 / options_.scales.g1;
  g[0] = (e.f2 - options_.epsilon_g2) / options_.scales.g2;
  g[1] = e.not_completed;
  g.tail(e.hard_violation.size()) = e.hard_violation;
  return std::isfinite(f[0]) && std::isfinite(g[0]);
}

}  // namespace sera::tuning
