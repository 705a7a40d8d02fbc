#pragma once
// The fingerprint of a PID tuning problem for its NSGA-II checkpoint (see
// toolbox/io/checkpoint.h): what a resumed `sera tune` must share with the run
// that wrote the checkpoint.

#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "sera/toolbox/config/simulation_config.h"
#include "sera/tuning/pid_tuning_problem.h"

namespace sera::toolbox {

/// A JSON object of: the configuration file's content (canonical YAML, so
/// layout and comments do not matter; not its path), the configuration as
/// built after the command-line overrides (plant, nominal model, scenario
/// timing, integrator, divergence limits, objectives, gain bounds), the
/// solver settings `nsga2` and, as a catch-all for anything the fields above
/// miss (goals, metrics options, controller options), the objectives of the
/// manual gain sets under this problem (bit-exact: the simulation is
/// deterministic), so any change that alters how a gain set is scored is
/// seen. Throws std::invalid_argument when the config file cannot be read.
nlohmann::json TuningFingerprint(const std::string& config_path, const SimulationConfig& config,
                                 const tuning::PidTuningProblem& problem, const nlohmann::json& nsga2,
                                 const std::vector<std::pair<std::string, Eigen::VectorXd>>& manual_objectives);

}  // namespace sera::toolbox
