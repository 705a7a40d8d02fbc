#pragma once
// The environments of `sera learn` by name (maze4, maze11, blocks) or maze
// file, with the seed's per-environment settings.

#include <memory>
#include <string>

#include "sera/learning/reset_experiment.h"
#include "sera/models/discrete_environment.h"

namespace sera::toolbox {

// An environment of the ch. 4 experiments with the settings the seed uses
// for it (§4.6.1, Tables 4.1-4.4): mazes α 0.5, blocks α 0.2, both ε 0.1 and
// γ 0.9, N = 3; step limits 200 (4x4 maze and maze files), 600 (11x11 maze;
// the seed does not state it, see docs/learning.md) and 50 (blocks); 50 runs for
// mazes, 20 for blocks.
//
//   LearnEnvironment e = ResolveLearnEnvironment("maze4", true);
//   auto runs = learning::RunResetMethodRepeated(*e.env, method, e.defaults, e.default_runs, 1);
struct LearnEnvironment {
  std::unique_ptr<models::DiscreteEnvironment> env;
  std::string spec;         // what the user gave (maze4, a path, ...)
  std::string description;  // "4x4 maze, 4 walls", "block stacking A-D"
  bool is_maze = false;
  learning::ResetExperimentSettings defaults;
  int default_runs = 50;
};

// `spec` is maze4, maze11, blocks or the path of a maze file (format in
// models/maze.h). `boundary_is_failure` applies to mazes. Throws
// std::invalid_argument naming --env, or the file with line and column.
LearnEnvironment ResolveLearnEnvironment(const std::string& spec, bool boundary_is_failure);

// Throws std::invalid_argument naming the option of `sera learn` when
// `settings` is invalid (e.g. --converge-window larger than --max-episodes).
void CheckResetSettings(const learning::ResetExperimentSettings& settings);

}  // namespace sera::toolbox
