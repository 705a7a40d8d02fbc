#pragma once
// The embedded default configuration: toolbox/config/default_config.yaml,
// compiled in. It names the sources of its parameters.
//
//   SimulationConfig config = DefaultSimulationConfig();  // what `sera tune` flies
//   std::cout << DefaultConfigYaml();

namespace sera::toolbox {

/// The YAML text of the embedded default (with its comments).
const char* DefaultConfigYaml();

}  // namespace sera::toolbox
