// `sera compare`: the manual sets, NSGA-II's knee, gradient tuners and MPC on
// one scenario, in the layout of the seed's Table 5.6 and Figures 5.5–5.7.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <numbers>
#include <optional>
#include <sstream>

#include "sera/toolbox/cli/cli_checks.h"
#include "sera/toolbox/cli/commands.h"
#include "sera/toolbox/io/run_folder.h"
#include "sera/toolbox/jobs/compare_budget.h"
#include "sera/toolbox/jobs/compare_methods.h"
#include "sera/toolbox/jobs/compare_write.h"
#include "sera/toolbox/io/csv_table.h"
#include "sera/toolbox/config/simulation_config.h"
#include "sera/toolbox/io/simulation_report.h"
#include "sera/toolbox/study/compare_verdict.h"

namespace sera::toolbox {
namespace {

// More runs than this of a 600-simulation method are a study: `sera study`.
constexpr int kMaxCompareSeeds = 100;

struct CompareArgs {
  std::string config_path;
  std::string front_dir;
  std::string methods = "set1,set4,nsga2,nlopt,ipopt,mpc";
  std::optional<double> link_length_m, link_mass_kg, payload_kg;
  int budget = 600;
  int seeds = 1;
  int threads = 0;
  bool fronts = false;
  bool quiet = false;
  std::string out;
  bool overwrite = false;
};

// A value of a flight, or why it has none: a diverged flight says so, never a dash.
std::string Cell(const std::optional<double>& v, int precision, const char* none = "diverged") {
  if (!v) return none;
  char b[32];
  std::snprintf(b, sizeof b, "%.*f", precision, *v);
  return b;
}

void PrintTable(const std::vector<MethodOutcome>& outcomes, int links, std::ostream& out) {
  char line[512];
  std::snprintf(line, sizeof line, "%-8s %-10s", "method", "status");
  out << line;
  for (int i = 1; i <= links; ++i) {
    std::snprintf(line, sizeof line, " os%d_deg  ts%d_s   ", i, i);
    out << line;
  }
  out << " pos_dev_m att_dev_deg  rotor_demand_N      z_min_m  G1          G2         sims_spent time_s   "
         "mpc_solve_ms(med/p95/max)\n";
  for (const MethodOutcome& o : outcomes) {
    const auto& m = o.result.metrics;
    std::snprintf(line, sizeof line, "%-8s %-10s", o.name.c_str(), tuning::ToString(o.result.status));
    out << line;
    // A completed flight without the event missed it: a joint that never
    // settled, deviations never measured because it never entered the
    // tracking band; a diverged one has no value and says "diverged".
    const bool completed = o.result.status != tuning::SimulationStatus::kDiverged;
    auto missed = [&](const std::optional<double>& v, int precision, const char* word) {
      return !v && completed ? std::string(word) : Cell(v, precision);
    };
    for (int i = 0; i < links; ++i) {
      std::snprintf(line, sizeof line, " %8s %8s", (completed ? Cell(m.overshoot_deg[i], 2) : "diverged").c_str(),
                    missed(m.settling_time_s[i], 2, "never").c_str());
      out << line;
    }
    // The demanded rotor-force range, marked when it leaves the rotor band.
    const std::string rotors = Cell(m.min_demanded_rotor_force_n, 1) + ".." + Cell(m.max_demanded_rotor_force_n, 1) +
                               (m.within_rotor_limits && !*m.within_rotor_limits ? " OUT" : "");
    std::snprintf(line, sizeof line, "  %9s %11s  %-18s %-8s %-11.5g %-10.4g %-10lld %-8.2f",
                  missed(m.max_position_deviation_m, 3, "untracked").c_str(), missed(m.max_attitude_deviation_deg, 2, "untracked").c_str(),
                  rotors.c_str(), Cell(m.min_altitude_m, 2).c_str(), m.g1, m.g2,
                  static_cast<long long>(o.simulations_spent), o.seconds_spent);
    out << line;
    if (o.mpc_solve_ms) {
      const SolveTimes& t = *o.mpc_solve_ms;
      std::snprintf(line, sizeof line, " %.2f/%.2f/%.2f%s", t.median, t.p95, t.max,
                    t.over_sample_time > 0 ? " OVER T_s" : "");
      out << line;
    }
    out << "\n";
  }
}

// A --front folder's knee was paid for by its own tune, outside this budget.
void PrintBudgetWarnings(const std::vector<MethodOutcome>& outcomes, int budget) {
  for (const MethodOutcome& o : outcomes)
    if (o.simulations_spent > budget)
      std::cerr << "sera compare: warning: " << o.name << " spent " << o.simulations_spent
                << " simulations, above --budget " << budget << " (the sera tune run of --front had its own)\n";
}

// A method whose solves do not fit the sample time could not run on the vehicle at this rate.
void PrintRealTimeWarnings(const std::vector<MethodOutcome>& outcomes) {
  for (const MethodOutcome& o : outcomes) {
    if (!o.mpc_solve_ms || o.mpc_solve_ms->over_sample_time == 0) continue;
    const SolveTimes& t = *o.mpc_solve_ms;
    std::cerr << "sera compare: warning: " << o.name << ": " << t.over_sample_time << " of " << t.solves
              << " solves took longer than the " << FormatDouble(t.sample_time_ms) << " ms sample time (worst "
              << FormatDouble(t.max) << " ms, on this machine under its load): it would not run in real time here\n";
  }
}

SimulationConfig CompareConfig(const CompareArgs& a) {
  SimulationConfig config = a.config_path.empty() ? DefaultSimulationConfig() : LoadSimulationConfig(a.config_path);
  ApplyArmOverrides(config, a.link_length_m, a.link_mass_kg, a.payload_kg);
  if (a.budget < 1 || a.budget > 1000000)
    throw std::invalid_argument("--budget: expected 1..1000000 simulations, got " + std::to_string(a.budget));
  if (a.seeds < 1 || a.seeds > kMaxCompareSeeds)
    throw std::invalid_argument("--seeds: expected 1.." + std::to_string(kMaxCompareSeeds) +
                                " runs of every seeded method (nsga2, nlopt, ipopt; mpc with mpc.tune), got " + std::to_string(a.seeds));
  PrintInertiaWarning(ValidateSimulationConfig(config), std::cerr);
  return config;
}

void PrintFronts(const nlohmann::json& fronts) {
  std::cout << "fronts (hypervolume against " << fronts["hypervolume_reference_point"].dump() << "):\n";
  PrintFrontsSummary(fronts, std::cout);
  for (const char* key : {"nlopt_epsilon_sweep", "ipopt_epsilon_sweep"})
    if (fronts[key].contains("skipped"))
      std::cerr << "sera compare: warning: " << key << " skipped: " << fronts[key]["skipped"].get<std::string>() << "\n";
}

// What the budget holds for, and NSGA-II's size when a fresh run is made
// (for the table's nsga2 or for --fronts).
void PrintBudget(const CompareArgs& a, const SimulationConfig& config, const std::vector<std::string>& methods) {
  std::cout << "budget: " << a.budget << " simulations per method, every flight counted (the reference flights "
               "that set a tuner's scales, its evaluations, the flight of its result)\n";
  const bool nsga2 = std::find(methods.begin(), methods.end(), "nsga2") != methods.end();
  if ((nsga2 || a.fronts) && a.front_dir.empty())
    std::cout << DescribeNsga2Fit(FitNsga2ToBudget(a.budget, TuneNsga2Options(config, a.threads),
                                                   static_cast<int>(MakePlantCases(config).size())))
              << "\n";
}

// Every method's runs: a seeded one (nsga2, nlopt, ipopt, mpc with mpc.tune) at seeds
// tuning.seed + 0 .. K - 1, one after another (each seed its own generator,
// so the runs do not depend on the threads), the others once.
std::vector<MethodOutcome> RunEveryMethod(const CompareArgs& a, const std::vector<std::string>& methods,
                                          CompareContext context) {
  std::vector<MethodOutcome> runs;
  const std::uint64_t base = context.config.tuning.nsga2.seed;
  for (const auto& m : methods) {
    const bool seeded = RunsPerSeed(m, context);
    for (int k = 0; k < (seeded ? a.seeds : 1); ++k) {
      context.seed = base + static_cast<std::uint64_t>(k);
      if (!a.quiet) std::cerr << "sera compare: " << m << (seeded ? " seed " + std::to_string(base + k) : "") << "...\n";
      runs.push_back(RunMethod(m, context));
    }
  }
  return runs;
}

// The first run of each method: the table, the plots and compare.csv.
std::vector<MethodOutcome> FirstRuns(const std::vector<MethodOutcome>& runs) {
  std::vector<MethodOutcome> first;
  for (const MethodOutcome& o : runs)
    if (std::none_of(first.begin(), first.end(), [&](const MethodOutcome& f) { return f.name == o.name; }))
      first.push_back(o);
  return first;
}

// compare.json's runs per seed, their common hypervolume reference and the
// verdict, printed; each fresh NSGA-II run's front beside them.
nlohmann::json JudgeAndPrint(const std::vector<MethodOutcome>& outcomes, const tuning::PidTuningProblem& problem,
                             const std::filesystem::path& dir) {
  for (const MethodOutcome& o : outcomes)
    if (!o.final_front.empty()) WriteNsga2Front(o, problem, dir / ("nsga2_front_seed" + std::to_string(o.seed) + ".csv"));
  const CompareJudgement judged = JudgeCompareRuns(outcomes, problem);
  PrintCompareRuns(judged.runs, SoftGoalNames(problem), std::cout);
  PrintCompareVerdict(judged.verdict, std::cout);
  return judged.json;
}

void RunCompare(const CompareArgs& a) {
  const SimulationConfig config = CompareConfig(a);
  const std::vector<std::string> methods = CompareMethodList(a.methods);
  if (!a.front_dir.empty() && std::find(methods.begin(), methods.end(), "nsga2") == methods.end())
    throw std::invalid_argument("--front: only the nsga2 method uses it; add nsga2 to --methods or drop --front");
  CheckCompareBudget(methods, a.budget, config, a.fronts, !a.front_dir.empty());
  const RunFolder folder = ClaimRunFolder(a.out, "compare", "--out", ExistingOutputFor(a.overwrite));  // before any work: no result lost
  const std::filesystem::path& dir = folder.path();
  if (!a.front_dir.empty()) CheckFrontMatches(config, a.front_dir);
  CompareContext context{config, a.front_dir, a.budget, a.threads, !a.quiet, std::nullopt};
  PrintBudget(a, config, methods);
  const std::vector<MethodOutcome> runs = RunEveryMethod(a, methods, context);
  const std::vector<MethodOutcome> outcomes = FirstRuns(runs);
  std::optional<ComparedFronts> fronts;
  if (a.fronts) {
    const auto nsga2 = std::find_if(outcomes.begin(), outcomes.end(), [](const MethodOutcome& o) { return o.name == "nsga2"; });
    fronts = CompareFronts(context, nsga2 == outcomes.end() ? nullptr : &*nsga2);
    WriteFrontsPlot(*fronts, dir);
    PrintFronts(fronts->json);
  }
  const auto problem = CompareProblem(config);
  const int links = config.plant.num_links();
  PrintTable(outcomes, links, std::cout);
  const nlohmann::json judged = JudgeAndPrint(runs, *problem, dir);
  WriteCompareTables(context, outcomes, fronts ? &fronts->json : nullptr, judged, dir);
  PrintRealTimeWarnings(outcomes);
  PrintBudgetWarnings(outcomes, a.budget);
  std::string why;
  const bool plotted = WriteComparePlots(dir, outcomes, links, *problem, &why);
  if (!plotted) std::cout << "plots skipped: " << why << "\n";
  // The fronts' picture has its own outcome (WriteFrontsPlot), and its data
  // file is written either way.
  const bool fronts_drawn = fronts && fronts->json.value("plot", "") == "fronts.png";
  std::cout << "wrote " << dir.string() << "/{compare.csv,compare.json" << (plotted ? ",links.png,trajectory.png,bars.png" : "")
            << (fronts_drawn ? ",fronts.png" : "") << "}, the pictures' .gp scripts and *_plot.dat data"
            << (std::any_of(runs.begin(), runs.end(), [](const MethodOutcome& o) { return !o.final_front.empty(); })
                    ? ", and NSGA-II's front per seed (nsga2_front_seed<N>.csv)"
                    : "")
            << "\n";
}

}  // namespace

void AddCompareCommand(CLI::App& app) {
  auto a = std::make_shared<CompareArgs>();
  CLI::App* cmd = app.add_subcommand("compare",
                                     "Compare manual gains, NSGA-II, gradient tuners and MPC on one scenario (Table 5.6)");
  cmd->add_option("--config", a->config_path, "YAML configuration")->check(CLI::ExistingFile);
  cmd->add_option("--front", a->front_dir, "a `sera tune` output folder: its knee is the nsga2 method");
  cmd->add_option("--methods", a->methods, "comma-separated: set1..set6, nsga2, nlopt, ipopt, mpc");
  cmd->add_option("--link-length", a->link_length_m, "every link's length (m)")->check(Positive());
  cmd->add_option("--link-mass", a->link_mass_kg, "every link's mass (kg)")->check(Positive());
  cmd->add_option("--payload", a->payload_kg, "payload, plant only (kg)")->check(NonNegative());
  cmd->add_option("--budget", a->budget, "simulations for each method, every flight counted; NSGA-II's population x generations is fitted to it (600)");
  cmd->add_option("--seeds", a->seeds,
                  "runs of every seeded method (nsga2, nlopt, ipopt; mpc with mpc.tune) at seeds tuning.seed + 0..K-1, for the verdict (1)");
  cmd->add_option("--threads", a->threads, "OpenMP threads (0: all cores); results do not depend on it")
      ->check(ThreadCount());
  cmd->add_flag("--fronts", a->fronts, "also trace the epsilon-constraint fronts of NLopt and Ipopt beside NSGA-II's");
  cmd->add_flag("--quiet", a->quiet, "no progress on stderr");
  AddOutputOptions(cmd, &a->out, &a->overwrite, "output folder (runs/compare-<timestamp>)");
  cmd->callback([a]() { RunCompare(*a); });
}

}  // namespace sera::toolbox
