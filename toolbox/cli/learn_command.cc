// `sera learn`: the learning experiments. `reset` compares the reset
// strategies of ch. 4 (Tables 4.1-4.4), `reset-sweep` sweeps the recovery
// limit N and the step limit (Figures 4.6, 4.7).
#include <iomanip>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "sera/learning/reset_experiment.h"
#include "sera/toolbox/cli/cli_checks.h"
#include "sera/toolbox/cli/commands.h"
#include "sera/toolbox/cli/learn_commands.h"
#include "sera/toolbox/cli/learn_reflect_command.h"
#include "sera/toolbox/io/learn_report.h"
#include "sera/toolbox/io/run_folder.h"
#include "sera/toolbox/jobs/learn_environment.h"
#include "sera/toolbox/jobs/learn_reset.h"
#include "sera/toolbox/jobs/learn_reset_sweep.h"

namespace sera::toolbox {
namespace {

struct ResetArgs {
  LearnCommonArgs common;
  std::string method = "all";
  std::optional<int> recovery_limit;
  std::optional<int> max_steps;
  std::string out_dir;
  bool overwrite = false;
};

struct ResetSweepArgs {
  LearnCommonArgs common;
  std::vector<std::string> envs = {"maze4", "maze11"};
  std::string method = "msr";
  std::vector<int> recovery_limits = {1, 2, 3, 4, 5, 6, 7};
  std::vector<int> step_limits = {100, 200, 300, 400, 500, 600, 700, 800, 900, 1000};
  std::string out_dir;  // default: a new runs/reset-sweep-<timestamp>
  bool overwrite = false;
};

void PrintResetHeader(const ResetComparison& c, const LearnEnvironment& e, const std::string& boundary) {
  const learning::ResetExperimentSettings& settings = c.settings;
  std::cout << "sera learn reset: " << e.spec << " (" << e.description << "), " << c.runs
            << " runs, seed " << c.seed << "\n"
            << "  epsilon " << settings.learning.epsilon << ", gamma " << settings.learning.gamma
            << ", alpha " << settings.learning.alpha << ", N " << settings.recovery_limit
            << ", max steps per episode " << settings.max_steps << ", max episodes "
            << settings.max_episodes << (e.is_maze ? ", boundary " + boundary : "")
            << "\n"
            << "  converged: the greedy policy follows a shortest path (" << c.shortest_path_length
            << " steps) at the end of " << settings.converge_window << " consecutive episodes\n";
}

void RunReset(const ResetArgs& a) {
  LearnEnvironment e = ResolveLearnEnvironment(a.common.env, a.common.boundary == "fail");
  CheckBoundaryApplies(a.common, e);
  std::optional<RunFolder> folder;  // claimed before any work
  if (!a.out_dir.empty()) folder = ClaimRunFolder(a.out_dir, "reset", "--out", ExistingOutputFor(a.overwrite));
  learning::ResetExperimentSettings settings = e.defaults;
  ApplyCommonArgs(a.common, settings);
  if (a.recovery_limit) settings.recovery_limit = *a.recovery_limit;
  if (a.max_steps) settings.max_steps = *a.max_steps;
  const int runs = a.common.runs.value_or(e.default_runs);
  CheckResetSettings(settings);

  ResetComparison c = PrepareResetComparison(e, settings, a.method, runs, a.common.seed, a.common.threads);
  PrintResetHeader(c, e, a.common.boundary);
  ComputeResetComparison(e, c);
  std::cout << "mean ± sd over " << runs << " runs:\n";
  PrintSummaryTable(c.results, std::cout);
  if (!c.skipped.empty()) std::cout << "note: " << c.skipped << "\n";
  if (folder) {
    WriteResetComparison(c, e, a.common.boundary, folder->path());
    std::cout << "wrote " << a.out_dir << "/results.json and runs.csv\n";
  }
}

// The table of mean resets, N by N, as the sweep reaches each point.
class SweepTablePrinter : public ResetSweepObserver {
 public:
  explicit SweepTablePrinter(const std::vector<int>& step_limits) : step_limits_(step_limits) {}
  void OnEnvironment(const ResetSweepCase& c) override {
    std::cout << c.environment->spec << " (" << c.environment->description << "), " << c.runs
              << " runs per point; mean resets:\n  N \\ steps";
    for (int steps : step_limits_) std::cout << " " << std::setw(6) << steps;
    std::cout << "\n";
  }
  void OnRecoveryLimit(int n) override { std::cout << "  " << std::left << std::setw(9) << n << std::right; }
  void OnPoint(const ResetSweepPoint& p) override {
    std::ostringstream mean;
    mean << std::fixed << std::setprecision(2) << p.summary.resets.mean;
    std::cout << " " << std::setw(6) << mean.str();
  }
  void OnRecoveryLimitDone(int) override { std::cout << "\n"; }

 private:
  const std::vector<int>& step_limits_;
};

void RunResetSweep(const ResetSweepArgs& a) {
  ResetSweepSettings settings;
  settings.method = *learning::ParseResetMethod(a.method);
  if (settings.method != learning::ResetMethod::kMultiStateRecovery &&
      settings.method != learning::ResetMethod::kSelfRecoverableReset) {
    throw std::invalid_argument("--method: the sweep varies N, so expected msr or srr, got " + a.method);
  }
  std::vector<LearnEnvironment> environments;
  for (const std::string& spec : a.envs) {
    environments.push_back(ResolveLearnEnvironment(spec, a.common.boundary == "fail"));
    CheckBoundaryApplies(a.common, environments.back());
  }
  const RunFolder folder = ClaimRunFolder(a.out_dir, "reset-sweep", "--out", ExistingOutputFor(a.overwrite));  // before any work
  settings.recovery_limits = a.recovery_limits;
  settings.step_limits = a.step_limits;
  settings.seed = a.common.seed;
  settings.threads = a.common.threads;
  std::vector<ResetSweepCase> cases;
  for (const LearnEnvironment& e : environments) {
    cases.push_back({&e, e.defaults, a.common.runs.value_or(e.default_runs)});
    ApplyCommonArgs(a.common, cases.back().base);
  }
  std::cout << "sera learn reset-sweep: method " << a.method << ", N " << a.recovery_limits.front()
            << ".." << a.recovery_limits.back() << ", max steps " << a.step_limits.front() << ".."
            << a.step_limits.back() << ", seed " << a.common.seed << "\n";
  SweepTablePrinter printer(a.step_limits);
  const ResetSweep sweep = SweepReset(settings, cases, &printer);
  const PlotOutcome plot = WriteResetSweep(sweep, folder.path());
  std::cout << "wrote " << (folder.path() / "sweep.csv").string() << "\n";
  PrintPlot(plot);
}

}  // namespace

void AddLearnCommand(CLI::App& app) {
  CLI::App* learn = app.add_subcommand(
      "learn", "Learning experiments: self-recoverable reset strategies (ch. 4), value of "
               "learning (ch. 3)");
  learn->require_subcommand(1);

  auto reset = std::make_shared<ResetArgs>();
  CLI::App* cmd = learn->add_subcommand(
      "reset", "Compare standard Q-learning, FP, MSR, SRR and the reset-policy baseline "
               "(seed Tables 4.1-4.4)");
  AddCommonOptions(cmd, reset->common);
  cmd->add_option("--method", reset->method, "standard|fp|msr|srr|reset-policy|all (default all)")
      ->check(CLI::IsMember({"standard", "fp", "msr", "srr", "reset-policy", "all"}));
  cmd->add_option("--recovery-limit", reset->recovery_limit,
                  "N, states kept for multi-state recovery (default 3)")
      ->check(IntegerWithin(1, learning::ResetExperimentSettings::kMaxRecoveryLimit));
  cmd->add_option("--max-steps", reset->max_steps,
                  "step limit per episode, recovery moves included (default: maze4 and maze "
                  "files 200, maze11 600, blocks 50)")
      ->check(IntegerWithin(1, 10'000'000));
  AddOutputOptions(cmd, &reset->out_dir, &reset->overwrite, "write results.json and runs.csv into this folder");
  cmd->callback([reset]() { RunReset(*reset); });

  auto sweep = std::make_shared<ResetSweepArgs>();
  CLI::App* sw = learn->add_subcommand(
      "reset-sweep",
      "Sweep the recovery limit N and the step limit (seed Figures 4.6, 4.7) into sweep.csv "
      "and sweep.png");
  AddCommonOptions(sw, sweep->common, /*with_env=*/false);
  sw->add_option("--env", sweep->envs, "environments, repeatable (default maze4 maze11)");
  sw->add_option("--method", sweep->method, "msr|srr (default msr)")
      ->check(CLI::IsMember({"msr", "srr"}));
  sw->add_option("--recovery-limits", sweep->recovery_limits, "values of N (default 1..7)")
      ->check(IntegerWithin(1, learning::ResetExperimentSettings::kMaxRecoveryLimit));
  sw->add_option("--step-limits", sweep->step_limits,
                 "values of the step limit (default 100..1000 in steps of 100)")
      ->check(IntegerWithin(1, 10'000'000));
  AddOutputOptions(sw, &sweep->out_dir, &sweep->overwrite, "output folder (default: a new runs/reset-sweep-<timestamp>)");
  sw->callback([sweep]() { RunResetSweep(*sweep); });

  AddResetTuneCommand(learn);
  AddVolCommands(learn);
  AddReflectCommand(learn);
}

}  // namespace sera::toolbox
