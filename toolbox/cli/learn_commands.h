#pragma once
// Options shared by the `sera learn` subcommands (reset, reset-sweep,
// reset-tune) and how they all report a plot; internal to
// toolbox/cli/learn_*.cc.

#include <cstdint>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "sera/learning/reset_experiment.h"
#include "sera/toolbox/jobs/plot_outcome.h"

namespace sera::toolbox {

struct LearnCommonArgs {
  std::string env = "maze4";
  std::optional<int> runs;
  std::uint64_t seed = 1;
  std::optional<int> max_episodes;
  std::optional<int> converge_window;
  std::optional<double> epsilon;
  std::optional<double> alpha;
  std::optional<double> gamma;
  std::optional<double> q_min;
  std::string boundary = "fail";
  bool boundary_given = false;  // --boundary on the command line (refused for blocks)
  int threads = 0;
};

// --env (unless with_env is false), --runs, --seed, --max-episodes,
// --converge-window, --epsilon, --alpha, --gamma, --q-min, --boundary,
// --threads, each with its range check.
void AddCommonOptions(CLI::App* cmd, LearnCommonArgs& args, bool with_env = true);

struct LearnEnvironment;
// Throws std::invalid_argument when --boundary was given for an environment
// that is not a maze (it would be ignored).
void CheckBoundaryApplies(const LearnCommonArgs& args, const LearnEnvironment& environment);

// Copies the options that were given into `settings`.
void ApplyCommonArgs(const LearnCommonArgs& args, learning::ResetExperimentSettings& settings);

// "wrote <png>", or "note: <name> not drawn: <why>".
void PrintPlot(const PlotOutcome& plot);

// `sera learn reset-tune` (toolbox/cli/learn_tune_command.cc).
void AddResetTuneCommand(CLI::App* learn);

// `sera learn vol`, `vol-sweep`, `vol-estimate` (toolbox/cli/learn_vol_command.cc).
void AddVolCommands(CLI::App* learn);

}  // namespace sera::toolbox
