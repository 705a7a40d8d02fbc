#pragma once
// The fully resolved configuration of a run as YAML (config.yaml in every run
// folder): every default filled in, the plant and the controller's model with
// every link, the gains as numbers, the goals, scales and plants of a tuning.
// ParseSimulationConfig reads it back to the same configuration, bit for bit
// (angles are written as the shortest degrees that convert back exactly), so
// a run folder alone reproduces its run.
//
//   WriteFileAtomically(dir / "config.yaml", ResolvedConfigYaml(config));
//   SimulationConfig again = LoadSimulationConfig((dir / "config.yaml").string());

#include <string>

#include "sera/toolbox/config/simulation_config.h"

namespace sera::toolbox {

std::string ResolvedConfigYaml(const SimulationConfig& config);

}  // namespace sera::toolbox
