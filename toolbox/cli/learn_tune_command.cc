// `sera learn reset-tune`: NSGA-II over the recovery limit N, the step limit
// and ε of MSR/SRR, minimising mean resets and mean total steps (the
// optimisation the seed suggests after Table 4.5).
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

#include "sera/learning/reset_tuning_problem.h"
#include "sera/solvers/nsga2.h"
#include "sera/toolbox/io/run_folder.h"
#include "sera/toolbox/cli/cli_checks.h"
#include "sera/toolbox/io/atomic_file.h"
#include "sera/toolbox/io/csv_table.h"
#include "sera/toolbox/cli/learn_commands.h"
#include "sera/toolbox/jobs/learn_environment.h"
#include "sera/toolbox/io/learn_report.h"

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

// One decoded point of the front.
struct FrontPoint {
  int recovery_limit;
  int max_steps;
  double epsilon;
  double resets;
  double total_steps;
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

void RunResetTune(const TuneArgs& a) {
  CheckPair(a.recovery_limits, "--recovery-limits");
  CheckPair(a.step_range, "--step-range");
  CheckPair(a.epsilon_range, "--epsilon-range");
  if (a.fixed_epsilon && a.epsilon_range_given)
    throw std::invalid_argument("--epsilon-range: not with --fixed-epsilon (epsilon is then not tuned)");
  if (!a.fixed_epsilon && a.common.epsilon)
    throw std::invalid_argument("--epsilon: reset-tune tunes epsilon within --epsilon-range; add --fixed-epsilon to "
                                "keep it at --epsilon");
  LearnEnvironment e = ResolveLearnEnvironment(a.common.env, a.common.boundary == "fail");
  CheckBoundaryApplies(a.common, e);
  const RunFolder folder = ClaimRunFolder(a.out_dir, "reset-tune", "--out", ExistingOutputFor(a.overwrite));  // before any work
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
  std::string why;
  if (!o.IsValid(&why)) throw std::invalid_argument(why);
  CheckSettings(o.base);
  const learning::ResetTuningProblem problem(*e.env, o);

  solvers::Nsga2Options nsga;
  nsga.population_size = a.population;
  nsga.generations = a.generations;
  nsga.seed = a.common.seed;
  nsga.num_threads = a.common.threads;
  if (!nsga.IsValid(&why)) throw std::invalid_argument(why);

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

  const solvers::Summary summary = solvers::Nsga2(nsga).Solve(problem);
  if (!summary.IsSolutionUsable()) {
    throw std::runtime_error("NSGA-II: " + summary.message);
  }
  // Points that decode to the same settings are one point of the front.
  std::map<std::tuple<int, int, double>, FrontPoint> unique;
  for (const solvers::Solution& s : summary.solutions) {
    const learning::ResetExperimentSettings d = problem.Decode(s.x);
    unique.emplace(std::tuple{d.recovery_limit, d.max_steps, d.learning.epsilon},
                   FrontPoint{d.recovery_limit, d.max_steps, d.learning.epsilon, s.f[0], s.f[1]});
  }
  std::vector<FrontPoint> front;
  for (const auto& [key, p] : unique) front.push_back(p);
  std::sort(front.begin(), front.end(), [](const FrontPoint& x, const FrontPoint& y) {
    return std::tie(x.resets, x.total_steps, x.recovery_limit, x.max_steps) <
           std::tie(y.resets, y.total_steps, y.recovery_limit, y.max_steps);
  });
  // Settings with exactly the same outcome on the same seeds (e.g. step limits
  // that no episode reaches) are one point: keep the smallest N and limit.
  front.erase(std::unique(front.begin(), front.end(),
                          [](const FrontPoint& x, const FrontPoint& y) {
                            return x.resets == y.resets && x.total_steps == y.total_steps;
                          }),
              front.end());

  std::cout << summary.BriefReport() << "\n"
            << "front (" << front.size() << " settings):\n"
            << PadRight("N", 6) << PadRight("max steps", 12) << PadRight("epsilon", 10)
            << PadRight("resets", 10) << "total steps\n";
  CsvTable table({"recovery_limit", "max_steps", "epsilon", "resets_mean", "total_steps_mean"});
  for (const FrontPoint& p : front) {
    char eps[32], resets[32], steps[32];
    std::snprintf(eps, sizeof eps, "%.3f", p.epsilon);
    std::snprintf(resets, sizeof resets, "%.2f", p.resets);
    std::snprintf(steps, sizeof steps, "%.0f", p.total_steps);
    std::cout << PadRight(std::to_string(p.recovery_limit), 6)
              << PadRight(std::to_string(p.max_steps), 12) << PadRight(eps, 10)
              << PadRight(resets, 10) << steps << "\n";
    table.AddRow({std::to_string(p.recovery_limit), std::to_string(p.max_steps),
                  FormatDouble(p.epsilon), FormatDouble(p.resets), FormatDouble(p.total_steps)});
  }

  const std::filesystem::path out = folder.path();
  table.Write(out / "front.csv");
  nlohmann::json json = {
      {"command", "learn reset-tune"},
      {"env", e.spec},
      {"method", a.method},
      {"objectives", {"resets_mean", "total_steps_mean"}},
      {"variables",
       {{"recovery_limit", {o.min_recovery_limit, o.max_recovery_limit}},
        {"max_steps", {o.min_max_steps, o.max_max_steps}},
        {"epsilon", o.tune_epsilon ? nlohmann::json{o.min_epsilon, o.max_epsilon}
                                   : nlohmann::json(o.base.learning.epsilon)}}},
      {"integer_rounding",
       "bounds widened by 0.5 on each side; x -> clamp(floor(x + 0.5), lo, hi)"},
      {"nsga2",
       {{"population_size", a.population}, {"generations", a.generations}, {"seed", nsga.seed}}},
      {"settings", SettingsJson(o.base, o.runs, o.seed)},
      {"termination", solvers::TerminationTypeName(summary.termination)},
      {"evaluations", summary.evaluations},
      {"wall_time_s", summary.wall_time_s},
      {"front", nlohmann::json::array()}};
  for (const FrontPoint& p : front) {
    json["front"].push_back({{"recovery_limit", p.recovery_limit},
                             {"max_steps", p.max_steps},
                             {"epsilon", p.epsilon},
                             {"resets_mean", p.resets},
                             {"total_steps_mean", p.total_steps}});
  }
  ReplaceFileAtomically(out / "summary.json", json.dump(2) + "\n");
  std::cout << "wrote " << (out / "front.csv").string() << " and summary.json\n";

  std::ostringstream g;
  g << "set terminal pngcairo size 900,600 font ',10'\nset output " << GnuplotPath(out / "front.png")
    << "\nset grid\nset key off\nset title "
    << GnuplotString(e.spec + " " + a.method + ": NSGA-II front of (mean resets, mean total steps)") << "\n"
    << "set xlabel 'mean resets'\nset ylabel 'mean total steps'\n"
    << "$front << EOD\n";
  for (const FrontPoint& p : front) {
    g << FormatDouble(p.resets) << " " << FormatDouble(p.total_steps) << " \"N=" << p.recovery_limit
      << ", " << p.max_steps << "\"\n";
  }
  g << "EOD\nplot $front using 1:2 with linespoints pt 7, '' using 1:2:3 with labels offset 1,1 "
       "left font ',8'\n";
  if (RunGnuplot(g.str(), out / "front.png", &why)) {
    std::cout << "wrote " << (out / "front.png").string() << "\n";
  } else {
    std::cout << "note: front.png not drawn: " << why << "\n";
  }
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
