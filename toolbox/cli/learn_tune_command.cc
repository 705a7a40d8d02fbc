// `sera learn reset-tune`: NSGA-II over the recovery limit N, the step limit
// and ε of MSR/SRR, minimising mean resets and mean total steps (the
// optimisation the seed suggests after Table 4.5).
#include <cstdio>
#include <iostream>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "sera/learning/reset_tuning_problem.h"
#include "sera/solvers/nsga2.h"
#include "sera/toolbox/cli/cli_checks.h"
#include "sera/toolbox/cli/learn_commands.h"
#include "sera/toolbox/io/learn_report.h"
#include "sera/toolbox/io/run_folder.h"
#include "sera/toolbox/jobs/learn_environment.h"
#include "sera/toolbox/jobs/learn_reset_tune.h"

namespace sera::toolbox {
namespace {

struct TuneArgs {
  LearnCommonArgs common;
  std::string method = "srr";
  int population = 40;
  int generations = 25;
  std::vector<int> recovery_limits;  // {lo, hi}
  std::vector<int> step_range;       // {lo, hi}
  std::vector<double> epsilon_range = {0.01, 0.3};
  bool fixed_epsilon = false;
  std::string out_dir;  // default: a new runs/reset-tune-<timestamp>
  bool overwrite = false;
  bool epsilon_range_given = false;
};

// LO HI pairs must be ordered (CLI11 checks each value's range).
template <class T>
void CheckPair(const std::vector<T>& pair, const char* option) {
  if (pair.size() == 2 && !(pair[0] <= pair[1])) {
    std::ostringstream why;
    why << option << ": expected LO <= HI, got " << pair[0] << " " << pair[1];
    throw std::invalid_argument(why.str());
  }
}

void CheckTuneArgs(const TuneArgs& a) {
  CheckPair(a.recovery_limits, "--recovery-limits");
  CheckPair(a.step_range, "--step-range");
  CheckPair(a.epsilon_range, "--epsilon-range");
  if (a.fixed_epsilon && a.epsilon_range_given)
    throw std::invalid_argument("--epsilon-range: not with --fixed-epsilon (epsilon is then not tuned)");
  if (!a.fixed_epsilon && a.common.epsilon)
    throw std::invalid_argument("--epsilon: reset-tune tunes epsilon within --epsilon-range; add --fixed-epsilon to "
                                "keep it at --epsilon");
}

// The ranges default by environment: blocks episodes are short.
learning::ResetTuningOptions TuningOptionsFrom(const TuneArgs& a, const LearnEnvironment& e) {
  learning::ResetTuningOptions o;
  o.method = *learning::ParseResetMethod(a.method);
  o.base = e.defaults;
  ApplyCommonArgs(a.common, o.base);
  o.runs = a.common.runs.value_or(e.default_runs);
  o.seed = a.common.seed;
  const bool blocks = !e.is_maze;
  o.min_recovery_limit = a.recovery_limits.empty() ? 1 : a.recovery_limits[0];
  o.max_recovery_limit = a.recovery_limits.empty() ? (blocks ? 5 : 7) : a.recovery_limits[1];
  o.min_max_steps = a.step_range.empty() ? (blocks ? 10 : 100) : a.step_range[0];
  o.max_max_steps = a.step_range.empty() ? (blocks ? 100 : 1000) : a.step_range[1];
  o.tune_epsilon = !a.fixed_epsilon;
  o.min_epsilon = a.epsilon_range[0];
  o.max_epsilon = a.epsilon_range[1];
  return o;
}

void PrintTuneHeader(const TuneArgs& a, const LearnEnvironment& e, const learning::ResetTuningOptions& o) {
  std::cout << "sera learn reset-tune: " << e.spec << " (" << e.description << "), method "
            << a.method << ", " << o.runs << " seeded runs per point\n"
            << "  variables: N " << o.min_recovery_limit << ".." << o.max_recovery_limit
            << ", max steps " << o.min_max_steps << ".." << o.max_max_steps;
  if (o.tune_epsilon) {
    std::cout << ", epsilon " << o.min_epsilon << ".." << o.max_epsilon;
  } else {
    std::cout << " (epsilon fixed at " << o.base.learning.epsilon << ")";
  }
  std::cout << "\n  objectives: mean resets, mean total steps (both minimised); NSGA-II "
            << a.population << " x " << a.generations << " generations\n";
}

void PrintFront(const ResetTuneResult& r) {
  std::cout << r.summary.BriefReport() << "\n"
            << "front (" << r.front.size() << " settings):\n"
            << PadRight("N", 6) << PadRight("max steps", 12) << PadRight("epsilon", 10)
            << PadRight("resets", 10) << "total steps\n";
  for (const ResetTunePoint& p : r.front) {
    char eps[32], resets[32], steps[32];
    std::snprintf(eps, sizeof eps, "%.3f", p.epsilon);
    std::snprintf(resets, sizeof resets, "%.2f", p.resets);
    std::snprintf(steps, sizeof steps, "%.0f", p.total_steps);
    std::cout << PadRight(std::to_string(p.recovery_limit), 6)
              << PadRight(std::to_string(p.max_steps), 12) << PadRight(eps, 10)
              << PadRight(resets, 10) << steps << "\n";
  }
}

void RunResetTune(const TuneArgs& a) {
  CheckTuneArgs(a);
  LearnEnvironment e = ResolveLearnEnvironment(a.common.env, a.common.boundary == "fail");
  CheckBoundaryApplies(a.common, e);
  const RunFolder folder = ClaimRunFolder(a.out_dir, "reset-tune", "--out", ExistingOutputFor(a.overwrite));  // before any work
  const learning::ResetTuningOptions o = TuningOptionsFrom(a, e);
  solvers::Nsga2Options nsga;
  nsga.population_size = a.population;
  nsga.generations = a.generations;
  nsga.seed = a.common.seed;
  nsga.num_threads = a.common.threads;
  const ResetTuneJob job(*e.env, o, nsga);
  PrintTuneHeader(a, e, o);
  const ResetTuneResult result = job.Compute();
  PrintFront(result);
  const PlotOutcome plot = WriteResetTune(result, e.spec, folder.path());
  std::cout << "wrote " << (folder.path() / "front.csv").string() << " and summary.json\n";
  PrintPlot(plot);
}

}  // namespace

void AddResetTuneCommand(CLI::App* learn) {
  auto args = std::make_shared<TuneArgs>();
  CLI::App* cmd = learn->add_subcommand(
      "reset-tune",
      "NSGA-II over the recovery limit N, the step limit and epsilon of MSR/SRR: a front of "
      "mean resets against mean total steps");
  AddCommonOptions(cmd, args->common);
  cmd->add_option("--method", args->method, "msr|srr (default srr)")
      ->check(CLI::IsMember({"msr", "srr"}));
  cmd->add_option("--population", args->population, "NSGA-II population (default 40)")
      ->check(IntegerWithin(4, 100000));
  cmd->add_option("--generations", args->generations, "NSGA-II generations (default 25)")
      ->check(IntegerWithin(0, 100000));
  cmd->add_option("--recovery-limits", args->recovery_limits,
                  "LO HI range of N (default 1 7 for mazes, 1 5 for blocks)")
      ->expected(2)
      ->check(IntegerWithin(1, learning::ResetExperimentSettings::kMaxRecoveryLimit));
  cmd->add_option("--step-range", args->step_range,
                  "LO HI range of the step limit (default 100 1000 for mazes, 10 100 for blocks)")
      ->expected(2)
      ->check(IntegerWithin(1, 10'000'000));
  cmd->add_option("--epsilon-range", args->epsilon_range, "LO HI range of epsilon (default 0.01 0.3)")
      ->expected(2)
      ->check(Within(0.0, 1.0))
      ->each([args](const std::string&) { args->epsilon_range_given = true; });
  cmd->add_flag("--fixed-epsilon", args->fixed_epsilon,
                "keep epsilon at --epsilon (default 0.1) instead of tuning it");
  AddOutputOptions(cmd, &args->out_dir, &args->overwrite, "output folder (default: a new runs/reset-tune-<timestamp>)");
  cmd->callback([args]() { RunResetTune(*args); });
}

}  // namespace sera::toolbox
