#include "tuning/pid_tuning_problem.h"

#include <cmath>
#include <stdexcept>

namespace sera::tuning {

const char* ObjectiveColumn(TuningObjective objective) {
  switch (objective) {
    case TuningObjective::kG1: return "g1";
    case TuningObjective::kG2: return "g2";
    case TuningObjective::kOvershootLink1: return "overshoot1_deg";
  }
  return "unknown";
}

std::vector<TuningObjective> ParseObjectives(const std::string& text) {
  if (text == "g1,g2") return {TuningObjective::kG1, TuningObjective::kG2};
  if (text == "g1,g2,overshoot1")
    return {TuningObjective::kG1, TuningObjective::kG2, TuningObjective::kOvershootLink1};
  throw std::invalid_argument("--objectives: expected g1,g2 or g1,g2,overshoot1, got '" + text + "'");
}

PidTuningProblem::PidTuningProblem(ClosedLoopSimulator simulator,
                                   models::AerialManipulatorParameters nominal_model,
                                   CascadedPidOptions controller_options, PidTuningOptions options)
    : simulator_(std::move(simulator)),
      nominal_model_(std::move(nominal_model)),
      controller_options_(controller_options),
      options_(std::move(options)) {
  const int n = 3 * simulator_.plant().dofs();
  lower_ = options_.lower_bounds.size() ? options_.lower_bounds : Eigen::VectorXd::Zero(n);
  upper_ = options_.upper_bounds.size() ? options_.upper_bounds : Eigen::VectorXd::Constant(n, 50.0);
  if (lower_.size() != n || upper_.size() != n)
    throw std::invalid_argument("tuning bounds: expected " + std::to_string(n) + " values per bound");
  const auto names = PidGains::GainNames(simulator_.plant().num_links());
  for (int i = 0; i < n; ++i) {
    if (!(std::isfinite(lower_[i]) && std::isfinite(upper_[i]) && lower_[i] >= 0.0 && lower_[i] <= upper_[i]))
      throw std::invalid_argument("tuning bounds of " + names[i] + ": expected 0 <= lower <= upper, got [" +
                                  std::to_string(lower_[i]) + ", " + std::to_string(upper_[i]) + "]");
  }
  if (options_.objectives.empty()) throw std::invalid_argument("tuning objectives: none given");
  // Fail now, not in a worker thread, when the nominal model is wrong.
  CascadedPidController probe(PidGains::FromVector(lower_), nominal_model_, controller_options_);
}

SimulationResult PidTuningProblem::Simulate(const Eigen::VectorXd& gains) const {
  CascadedPidController controller(PidGains::FromVector(gains), nominal_model_, controller_options_);
  return simulator_.Run(controller);
}

Eigen::VectorXd PidTuningProblem::Objectives(const SimulationResult& r) const {
  Eigen::VectorXd f(NumObjectives());
  for (int i = 0; i < f.size(); ++i) {
    switch (options_.objectives[i]) {
      case TuningObjective::kG1: f[i] = r.metrics.g1; break;
      case TuningObjective::kG2: f[i] = r.metrics.g2; break;
      case TuningObjective::kOvershootLink1: f[i] = r.metrics.overshoot_deg.at(0); break;
    }
  }
  return f;
}

bool PidTuningProblem::Evaluate(solvers::ConstVectorRef x, solvers::VectorRef f,
                                solvers::VectorRef g) const {
  // Only the metrics: no trajectory is recorded for an evaluation.
  CascadedPidController controller(PidGains::FromVector(x), nominal_model_, controller_options_);
  const SimulationResult r = simulator_.Run(controller, /*record_trajectory=*/false);
  f = Objectives(r);
  // Diverged, or the integrator gave up on these gains (too stiff to fly at
  // the set accuracy): infeasible by the fraction of the run not completed.
  const bool diverged = r.status != SimulationStatus::kCompleted;
  if (diverged) ++diverged_;
  g[0] = diverged ? std::max(r.fraction_not_completed, 1e-9) : 0.0;
  return f.allFinite();
}

}  // namespace sera::tuning
