#include "sera/learning/reset_tuning_problem.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

namespace sera::learning {

bool ResetTuningOptions::IsValid(std::string* why) const {
  auto fail = [why](const std::string& message) {
    if (why != nullptr) *why = message;
    return false;
  };
  if (method != ResetMethod::kMultiStateRecovery && method != ResetMethod::kSelfRecoverableReset) {
    return fail("method: expected msr or srr (the tuned N belongs to multi-state recovery), got " +
                std::string(MethodName(method)));
  }
  if (runs < 1 || runs > 100000) {
    return fail("runs: expected 1..100000, got " + std::to_string(runs));
  }
  if (min_recovery_limit < 1 || max_recovery_limit > ResetExperimentSettings::kMaxRecoveryLimit ||
      min_recovery_limit > max_recovery_limit) {
    return fail("recovery limit range: expected 1 <= min <= max <= " +
                std::to_string(ResetExperimentSettings::kMaxRecoveryLimit) + ", got " +
                std::to_string(min_recovery_limit) + ".." + std::to_string(max_recovery_limit));
  }
  if (min_max_steps < 1 || max_max_steps > 10'000'000 || min_max_steps > max_max_steps) {
    return fail("step limit range: expected 1 <= min <= max <= 10000000, got " +
                std::to_string(min_max_steps) + ".." + std::to_string(max_max_steps));
  }
  if (tune_epsilon && !(min_epsilon >= 0.0 && min_epsilon <= max_epsilon && max_epsilon <= 1.0)) {
    return fail("epsilon range: expected 0 <= min <= max <= 1");
  }
  ResetExperimentSettings probe = base;
  probe.recovery_limit = min_recovery_limit;
  probe.max_steps = min_max_steps;
  if (tune_epsilon) probe.learning.epsilon = min_epsilon;
  return probe.IsValid(why);
}

ResetTuningProblem::ResetTuningProblem(const models::DiscreteEnvironment& env,
                                       const ResetTuningOptions& options)
    : env_(env.Clone()), options_(options) {
  std::string why;
  if (!options_.IsValid(&why)) throw std::invalid_argument("ResetTuningOptions: " + why);
  if (models::ShortestPathLength(*env_) < 0) {
    throw std::invalid_argument(env_->name() + ": the goal cannot be reached from the start");
  }
}

Eigen::VectorXd ResetTuningProblem::LowerBounds() const {
  std::vector<double> lo = {options_.min_recovery_limit - 0.5, options_.min_max_steps - 0.5};
  if (options_.tune_epsilon) lo.push_back(options_.min_epsilon);
  return Eigen::Map<const Eigen::VectorXd>(lo.data(), static_cast<Eigen::Index>(lo.size()));
}

Eigen::VectorXd ResetTuningProblem::UpperBounds() const {
  std::vector<double> hi = {options_.max_recovery_limit + 0.5, options_.max_max_steps + 0.5};
  if (options_.tune_epsilon) hi.push_back(options_.max_epsilon);
  return Eigen::Map<const Eigen::VectorXd>(hi.data(), static_cast<Eigen::Index>(hi.size()));
}

int ResetTuningProblem::RoundToInteger(double x, int lo, int hi) {
  if (!std::isfinite(x)) return lo;
  const double r = std::floor(x + 0.5);
  if (r <= lo) return lo;
  if (r >= hi) return hi;
  return static_cast<int>(r);
}

ResetExperimentSettings ResetTuningProblem::Decode(solvers::ConstVectorRef x) const {
  ResetExperimentSettings s = options_.base;
  s.recovery_limit =
      RoundToInteger(x[0], options_.min_recovery_limit, options_.max_recovery_limit);
  s.max_steps = RoundToInteger(x[1], options_.min_max_steps, options_.max_max_steps);
  if (options_.tune_epsilon) {
    s.learning.epsilon = std::clamp(x[2], options_.min_epsilon, options_.max_epsilon);
  }
  return s;
}

bool ResetTuningProblem::Evaluate(solvers::ConstVectorRef x, solvers::VectorRef f,
                                  solvers::VectorRef) const {
  if (!x.allFinite()) return false;
  const ResetExperimentSettings settings = Decode(x);
  const std::vector<RunCounts> runs =
      RunResetMethodRepeated(*env_, options_.method, settings, options_.runs, options_.seed, 1);
  double resets = 0.0;
  double steps = 0.0;
  for (const RunCounts& c : runs) {
    resets += static_cast<double>(c.resets);
    steps += static_cast<double>(c.total_steps);
  }
  f[0] = resets / static_cast<double>(runs.size());
  f[1] = steps / static_cast<double>(runs.size());
  return true;
}

}  // namespace sera::learning
