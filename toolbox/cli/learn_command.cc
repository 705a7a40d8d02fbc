// `sera learn`: the learning experiments. `reset` compares the reset
// strategies of ch. 4 (Tables 4.1-4.4), `reset-sweep` sweeps the recovery
// limit N and the step limit (Figures 4.6, 4.7).
#include <algorithm>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "sera/learning/reset_experiment.h"
#include "sera/models/discrete_environment.h"
#include "sera/toolbox/io/run_folder.h"
#include "sera/toolbox/cli/cli_checks.h"
#include "sera/toolbox/io/atomic_file.h"
#include "sera/toolbox/cli/commands.h"
#include "sera/toolbox/io/csv_table.h"
#include "sera/toolbox/cli/learn_reflect_command.h"
#include "sera/toolbox/cli/learn_commands.h"
#include "sera/toolbox/jobs/learn_environment.h"
#include "sera/toolbox/io/learn_report.h"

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

struct SweepArgs {
  LearnCommonArgs common;
  std::vector<std::string> envs = {"maze4", "maze11"};
  std::string method = "msr";
  std::vector<int> recovery_limits = {1, 2, 3, 4, 5, 6, 7};
  std::vector<int> step_limits = {100, 200, 300, 400, 500, 600, 700, 800, 900, 1000};
  std::string out_dir;  // default: a new runs/reset-sweep-<timestamp>
  bool overwrite = false;
};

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
  CheckSettings(settings);

  std::vector<learning::ResetMethod> methods;
  std::string skipped;
  if (a.method == "all") {
    for (learning::ResetMethod m : learning::kAllResetMethods) {
      if (m == learning::ResetMethod::kResetPolicy &&
          !learning::StartReachableFromEverywhere(*e.env)) {
        skipped = "reset-policy skipped: " + e.env->name() +
                  " has no action that brings the robot back to the start";
        continue;
      }
      methods.push_back(m);
    }
  } else {
    methods.push_back(*learning::ParseResetMethod(a.method));
  }

  const int shortest = models::ShortestPathLength(*e.env);
  std::cout << "sera learn reset: " << e.spec << " (" << e.description << "), " << runs
            << " runs, seed " << a.common.seed << "\n"
            << "  epsilon " << settings.learning.epsilon << ", gamma " << settings.learning.gamma
            << ", alpha " << settings.learning.alpha << ", N " << settings.recovery_limit
            << ", max steps per episode " << settings.max_steps << ", max episodes "
            << settings.max_episodes << (e.is_maze ? ", boundary " + a.common.boundary : "")
            << "\n"
            << "  converged: the greedy policy follows a shortest path (" << shortest
            << " steps) at the end of " << settings.converge_window << " consecutive episodes\n";

  std::vector<MethodResult> results;
  for (learning::ResetMethod m : methods) {
    MethodResult r{m, learning::RunResetMethodRepeated(*e.env, m, settings, runs, a.common.seed,
                                                       a.common.threads),
                   {}};
    r.summary = learning::SummarizeRuns(m, r.runs, shortest);
    results.push_back(std::move(r));
  }
  std::cout << "mean ± sd over " << runs << " runs:\n";
  PrintSummaryTable(results, std::cout);
  if (!skipped.empty()) std::cout << "note: " << skipped << "\n";

  if (folder) {
    nlohmann::json json = {{"command", "learn reset"},
                           {"env", {{"spec", e.spec},
                                    {"description", e.description},
                                    {"states", e.env->num_states()},
                                    {"actions", e.env->num_actions()},
                                    {"shortest_path_length", shortest}}},
                           {"boundary", e.is_maze ? a.common.boundary : "n/a"},
                           {"convergence",
                            "greedy policy on a shortest path, unique argmax in every state on "
                            "the way, at the end of converge_window consecutive episodes"},
                           {"methods", nlohmann::json::object()}};
    for (const MethodResult& r : results) {
      json["methods"][std::string(learning::MethodName(r.method))] =
          MethodJson(r, settings, runs, a.common.seed);
    }
    ReplaceFileAtomically(std::filesystem::path(a.out_dir) / "results.json", json.dump(2) + "\n");
    WriteRunsCsv(results, a.common.seed, std::filesystem::path(a.out_dir) / "runs.csv");
    std::cout << "wrote " << a.out_dir << "/results.json and runs.csv\n";
  }
}

// One sweep point: mean resets at (N, step limit).
struct SweepPoint {
  int recovery_limit;
  int max_steps;
  double resets;
};

// Figures 4.6 and 4.7 as a gnuplot script with the data inline (one block
// per line, so that each line is drawn through its own points).
std::string SweepPlotScript(const std::vector<std::string>& envs,
                            const std::vector<std::vector<SweepPoint>>& points,
                            const std::vector<int>& recovery_limits,
                            const std::vector<int>& step_limits, const std::string& png) {
  std::ostringstream g;
  const int rows = static_cast<int>(envs.size());
  g << "set terminal pngcairo size 1400," << 420 * rows << " font ',10'\n"
    << "set output " << GnuplotPath(png) << "\n"
    << "set key outside right top\nset grid\n";
  for (std::size_t e = 0; e < envs.size(); ++e) {
    for (int steps : step_limits) {
      g << "$" << "e" << e << "s" << steps << " << EOD\n";
      for (const SweepPoint& p : points[e]) {
        if (p.max_steps == steps) g << p.recovery_limit << " " << FormatDouble(p.resets) << "\n";
      }
      g << "EOD\n";
    }
    for (int n : recovery_limits) {
      g << "$" << "e" << e << "n" << n << " << EOD\n";
      for (const SweepPoint& p : points[e]) {
        if (p.recovery_limit == n) g << p.max_steps << " " << FormatDouble(p.resets) << "\n";
      }
      g << "EOD\n";
    }
  }
  g << "set multiplot layout " << rows << ",2\n";
  for (std::size_t e = 0; e < envs.size(); ++e) {
    double top = 0.0;
    for (const SweepPoint& p : points[e]) top = std::max(top, p.resets);
    g << "set yrange [0:" << FormatDouble(std::max(1.0, 1.1 * top)) << "]\n";
    // Figure 4.6: resets against N, one line per step limit.
    g << "set title " << GnuplotString(envs[e] + ": resets vs recovery limit N (Figure 4.6)") << "\n"
      << "set xlabel 'recovery limit N'\nset ylabel 'resets (mean over runs)'\nplot ";
    for (std::size_t k = 0; k < step_limits.size(); ++k) {
      g << (k ? ", " : "") << "$e" << e << "s" << step_limits[k]
        << " using 1:2 with linespoints title '" << step_limits[k] << " steps'";
    }
    g << "\n";
    // Figure 4.7: resets against the step limit, one line per N.
    g << "set title " << GnuplotString(envs[e] + ": resets vs max steps per episode (Figure 4.7)") << "\n"
      << "set xlabel 'max steps per episode'\nset ylabel 'resets (mean over runs)'\nplot ";
    for (std::size_t k = 0; k < recovery_limits.size(); ++k) {
      g << (k ? ", " : "") << "$e" << e << "n" << recovery_limits[k]
        << " using 1:2 with linespoints title 'N = " << recovery_limits[k] << "'";
    }
    g << "\n";
  }
  g << "unset multiplot\n";
  return g.str();
}

void RunResetSweep(const SweepArgs& a) {
  const learning::ResetMethod method = *learning::ParseResetMethod(a.method);
  if (method != learning::ResetMethod::kMultiStateRecovery &&
      method != learning::ResetMethod::kSelfRecoverableReset) {
    throw std::invalid_argument("--method: the sweep varies N, so expected msr or srr, got " +
                                a.method);
  }
  std::vector<LearnEnvironment> environments;
  for (const std::string& spec : a.envs) {
    environments.push_back(ResolveLearnEnvironment(spec, a.common.boundary == "fail"));
    CheckBoundaryApplies(a.common, environments.back());
  }
  const RunFolder folder = ClaimRunFolder(a.out_dir, "reset-sweep", "--out", ExistingOutputFor(a.overwrite));  // before any work
  CsvTable table({"env", "method", "recovery_limit", "max_steps", "runs", "resets_mean",
                  "resets_sd", "failures_mean", "failures_sd", "episodes_mean", "episodes_sd",
                  "total_steps_mean", "total_steps_sd", "converged_runs"});
  std::cout << "sera learn reset-sweep: method " << a.method << ", N " << a.recovery_limits.front()
            << ".." << a.recovery_limits.back() << ", max steps " << a.step_limits.front() << ".."
            << a.step_limits.back() << ", seed " << a.common.seed << "\n";
  std::vector<std::vector<SweepPoint>> points;
  for (const LearnEnvironment& e : environments) {
    const std::string& spec = e.spec;
    points.emplace_back();
    const int runs = a.common.runs.value_or(e.default_runs);
    const int shortest = models::ShortestPathLength(*e.env);
    std::cout << spec << " (" << e.description << "), " << runs
              << " runs per point; mean resets:\n  N \\ steps";
    for (int steps : a.step_limits) std::cout << " " << std::setw(6) << steps;
    std::cout << "\n";
    for (int n : a.recovery_limits) {
      std::cout << "  " << std::left << std::setw(9) << n << std::right;
      for (int steps : a.step_limits) {
        learning::ResetExperimentSettings settings = e.defaults;
        ApplyCommonArgs(a.common, settings);
        settings.recovery_limit = n;
        settings.max_steps = steps;
        CheckSettings(settings);
        const std::vector<learning::RunCounts> result = learning::RunResetMethodRepeated(
            *e.env, method, settings, runs, a.common.seed, a.common.threads);
        const learning::ResetMethodSummary s = learning::SummarizeRuns(method, result, shortest);
        table.AddRow({spec, a.method, std::to_string(n), std::to_string(steps),
                      std::to_string(runs), FormatDouble(s.resets.mean),
                      FormatDouble(s.resets.sd), FormatDouble(s.failures.mean),
                      FormatDouble(s.failures.sd), FormatDouble(s.episodes.mean),
                      FormatDouble(s.episodes.sd), FormatDouble(s.total_steps.mean),
                      FormatDouble(s.total_steps.sd), std::to_string(s.converged_runs)});
        points.back().push_back({n, steps, s.resets.mean});
        std::ostringstream mean;
        mean << std::fixed << std::setprecision(2) << s.resets.mean;
        std::cout << " " << std::setw(6) << mean.str();
      }
      std::cout << "\n";
    }
  }
  const std::filesystem::path csv = folder.path() / "sweep.csv";
  const std::filesystem::path png = folder.path() / "sweep.png";
  table.Write(csv);
  std::cout << "wrote " << csv.string() << "\n";
  std::string why;
  if (RunGnuplot(SweepPlotScript(a.envs, points, a.recovery_limits, a.step_limits, png.string()),
                 png, &why)) {
    std::cout << "wrote " << png.string() << "\n";
  } else {
    std::cout << "note: sweep.png not drawn: " << why << "\n";
  }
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

  auto sweep = std::make_shared<SweepArgs>();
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
