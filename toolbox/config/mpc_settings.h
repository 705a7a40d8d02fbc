#pragma once
// The `mpc:` section of a configuration: the MPC comparator's horizons,
// weights, terminal cost, offset-free observer, relinearisation, real-time
// cap and whether `sera compare` tunes its weights (docs/mpc.md lists every
// key with its range). Unknown keys and values out of range are errors naming
// the field, its allowed range and its line.
//
//   mpc:
//     prediction_horizon: 10
//     weights: {position: 400, rotor_force_change: 4}   # the others keep theirs
//     offset_free: true
//     max_solve_ms: 15
//     tune: true

#include <yaml-cpp/yaml.h>

#include "sera/tuning/mpc_options.h"

namespace sera::toolbox {

struct MpcSettings {
  tuning::MpcOptions options;
  /// mpc.tune: `sera compare` tunes the weights with NSGA-II on sera tune's
  /// goals within --budget (toolbox/jobs/compare_mpc.h).
  bool tune = false;
  /// mpc.tune_decades: each tuned weight within 10^(+-decades) of its configured value.
  double tune_decades = 2.0;
};

/// Parses `mpc:` over `settings` (keys not given keep their value); throws
/// std::invalid_argument naming the field.
void ParseMpcSettings(const YAML::Node& node, MpcSettings& settings);
/// Every key of the section, as ParseMpcSettings reads it back bit for bit.
YAML::Node MpcSettingsYaml(const MpcSettings& settings);

}  // namespace sera::toolbox
