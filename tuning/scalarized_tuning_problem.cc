#include "tuning/scalarized_tuning_problem.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "tuning/pid_gains.h"

namespace sera::tuning {
namespace {

// Positions of G1 and G2 among the tuning problem's objectives.
void FindObjectives(const PidTuningProblem& tuning, int* g1, int* g2) {
  const auto& objectives = tuning.options().objectives;
  const auto g1_at = std::find(objectives.begin(), objectives.end(), TuningObjective::kG1);
  const auto g2_at = std::find(objectives.begin(), objectives.end(), TuningObjective::kG2);
  if (g1_at == objectives.end() || g2_at == objectives.end()) {
    throw std::invalid_argument("scalarised tuning problem: the tuning problem's objectives must include g1 and g2");
  }
  *g1 = static_cast<int>(g1_at - objectives.begin());
  *g2 = static_cast<int>(g2_at - objectives.begin());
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
  const SimulationResult result = problem.Simulate(gains);
  if (result.status != SimulationStatus::kCompleted) {
    throw std::invalid_argument("objective scales: the reference gains diverge at t = " +
                                std::to_string(result.diverged_at_s.value_or(0.0)) + " s (" +
                                result.divergence_reason + "); pick gains that fly this scenario");
  }
  ObjectiveScales scales{result.metrics.g1, result.metrics.g2};
  std::string why;
  if (!scales.IsValid(&why)) throw std::invalid_argument("objective scales: " + why);
  return scales;
}

ObjectiveScales ObjectiveScales::FromManualSet4(const PidTuningProblem& problem) {
  return FromGains(problem, PidGains::Named("set4", problem.simulator().plant().num_links()).ToVector());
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
  } else {
    PenaltyIsValid(divergence_penalty, out);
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
  Eigen::VectorXd objectives(tuning_.NumObjectives());
  Eigen::VectorXd divergence(1);
  if (!tuning_.Evaluate(x, objectives, divergence)) return false;
  const double not_completed = divergence[0];
  if (not_completed > 0.0) {
    f[0] = options_.divergence_penalty * (1.0 + not_completed);
  } else {
    f[0] = options_.weight_g1 * objectives[g1_index_] / options_.scales.g1 +
           options_.weight_g2 * objectives[g2_index_] / options_.scales.g2;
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
  Eigen::VectorXd objectives(tuning_.NumObjectives());
  Eigen::VectorXd divergence(1);
  if (!tuning_.Evaluate(x, objectives, divergence)) return false;
  const double not_completed = divergence[0];
  f[0] = not_completed > 0.0 ? options_.divergence_penalty * (1.0 + not_completed)
                             : objectives[g1_index_] / options_.scales.g1;
  g[0] = (objectives[g2_index_] - options_.epsilon_g2) / options_.scales.g2;
  g[1] = not_completed;
  return std::isfinite(f[0]) && std::isfinite(g[0]);
}

}  // namespace sera::tuning
