#include "sera/tuning/mpc_tuning_problem.h"

#include <cmath>
#include <stdexcept>

namespace sera::tuning {

MpcTuningProblem::MpcTuningProblem(const PidTuningProblem& goals, MpcOptions configured, double decades)
    : goals_(goals), configured_(std::move(configured)), decades_(decades) {
  std::string why;
  if (!configured_.IsValid(&why)) throw std::invalid_argument(why);
  if (!(decades > 0.0) || !std::isfinite(decades))
    throw std::invalid_argument("mpc.tune_decades: expected > 0, got " + std::to_string(decades));
  const Eigen::VectorXd w = MpcWeightsVector(configured_.weights);
  for (int i = 0; i < w.size(); ++i)
    if (w[i] > 0.0) tuned_.push_back(i);
  centre_.resize(static_cast<Eigen::Index>(tuned_.size()));
  for (size_t k = 0; k < tuned_.size(); ++k) centre_[static_cast<Eigen::Index>(k)] = std::log10(w[tuned_[k]]);
}

std::vector<std::string> MpcTuningProblem::VariableNames() const {
  std::vector<std::string> names;
  for (int i : tuned_) names.push_back(MpcWeightNames()[i]);
  return names;
}

MpcOptions MpcTuningProblem::OptionsAt(const Eigen::VectorXd& x) const {
  if (x.size() != centre_.size())
    throw std::invalid_argument("MPC tuning: expected " + std::to_string(centre_.size()) + " variables, got " +
                                std::to_string(x.size()));
  Eigen::VectorXd w = MpcWeightsVector(configured_.weights);
  for (size_t k = 0; k < tuned_.size(); ++k) w[tuned_[k]] = std::pow(10.0, x[static_cast<Eigen::Index>(k)]);
  MpcOptions options = configured_;
  options.weights = MpcWeightsFromVector(w);
  return options;
}

std::vector<SimulationResult> MpcTuningProblem::Fly(const Eigen::VectorXd& x) const {
  const MpcOptions options = OptionsAt(x);
  const CascadedPidOptions& actuation = goals_.controller_options();
  std::vector<SimulationResult> runs;
  runs.reserve(goals_.num_plants());
  for (int p = 0; p < goals_.num_plants(); ++p) {
    const PlantCase& plant = goals_.plant(p);
    MpcController mpc(plant.nominal_model, plant.simulator.scenario(), actuation.rotor_band, actuation.allocation,
                      options);
    runs.push_back(plant.simulator.Run(mpc, /*record_trajectory=*/false));
  }
  return runs;
}

bool MpcTuningProblem::Evaluate(solvers::ConstVectorRef x, solvers::VectorRef f, solvers::VectorRef g) const {
  const GoalEvaluation e = goals_.Combine(Fly(x));
  goals_.Score(e, f, g);
  return true;
}

}  // namespace sera::tuning
