// `sera tune`: NSGA-II auto-tuning of the 3 (6 + n) PID gains (seed §5.4–5.5).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <limits>
#include <optional>
#include <sstream>

#include "solvers/indicators.h"
#include "solvers/nsga2.h"
#include "toolbox/cli_checks.h"
#include "toolbox/checkpoint.h"
#include "toolbox/commands.h"
#include "toolbox/run_folder.h"
#include "toolbox/csv_table.h"
#include "toolbox/interrupt.h"
#include "toolbox/gnuplot.h"
#include "toolbox/progress.h"
#include "toolbox/simulation_config.h"
#include "toolbox/simulation_report.h"
#include "toolbox/solver_json.h"
#include "toolbox/tuning_fingerprint.h"
#include "toolbox/tuning_plots.h"
#include "tuning/pid_tuning_problem.h"

namespace sera::toolbox {
namespace {

struct TuneArgs {
  std::string config_path;
  std::optional<int> population, generations, threads;
  std::optional<std::string> objectives;
  std::optional<double> link_length_m, link_mass_kg, payload_kg;
  std::optional<std::uint64_t> seed;
  std::string checkpoint;
  bool resume = false;
  bool overwrite = false;
  bool quiet = false;
  bool strict = false;
  std::string out;
};

// A gain set evaluated the way the tuner scores it.
struct Scored {
  std::string name;
  Eigen::VectorXd gains;
  Eigen::VectorXd objectives;
  tuning::SimulationResult result;
};

Scored Score(const tuning::PidTuningProblem& problem, const std::string& name, const Eigen::VectorXd& gains) {
  Scored s{name, gains, {}, problem.Simulate(gains)};
  s.objectives = problem.Objectives(s.result);
  return s;
}

nlohmann::json ScoredJson(const Scored& s, const std::vector<std::string>& gain_names,
                          const std::vector<tuning::TuningObjective>& objectives) {
  nlohmann::json gains, f;
  for (size_t i = 0; i < gain_names.size(); ++i) gains[gain_names[i]] = s.gains[i];
  for (size_t i = 0; i < objectives.size(); ++i) f[tuning::ObjectiveColumn(objectives[i])] = s.objectives[i];
  return {{"name", s.name}, {"gains", gains}, {"objectives", f}, {"metrics", MetricsJson(s.result)}};
}

// Hypervolume reference: 10x the objectives of the first manual set that
// flies (set 4, the seed's expert set, first), so that every generation's
// hypervolume is measured against one fixed point known before the run.
Eigen::VectorXd ReferencePoint(const std::vector<Scored>& manual) {
  for (const auto& s : manual) {
    if (s.result.status != tuning::SimulationStatus::kCompleted) continue;
    Eigen::VectorXd r = 10.0 * s.objectives;
    for (int i = 0; i < r.size(); ++i) r[i] = std::max(r[i], i == 2 ? 90.0 : 1e-6);
    return r;
  }
  return {};
}

void RunTune(const TuneArgs& a) {
  SimulationConfig config = a.config_path.empty() ? SimulationConfig{} : LoadSimulationConfig(a.config_path);
  if (a.strict) config.strict = true;
  ApplyArmOverrides(config, a.link_length_m, a.link_mass_kg, a.payload_kg);
  TuningSettings& t = config.tuning;
  if (a.population) t.population = *a.population;
  if (a.generations) t.generations = *a.generations;
  if (a.objectives) t.objectives = *a.objectives;
  if (a.seed) t.seed = *a.seed;
  const int threads = a.threads.value_or(0);
  if (t.population < 4 || t.population > 100000)
    throw std::invalid_argument("--population: expected 4..100000, got " + std::to_string(t.population));
  if (t.generations < 0 || t.generations > 1000000)
    throw std::invalid_argument("--generations: expected 0..1000000, got " + std::to_string(t.generations));
  if (threads < 0 || threads > 4096) throw std::invalid_argument("--threads: expected 0..4096 (0: all cores)");
  if (config.controller != ControllerType::kCascadedPid)
    throw std::invalid_argument("controller.type: sera tune tunes the cascaded PID; 'none' has no gains");
  PrintInertiaWarning(ValidateSimulationConfig(config), std::cerr);

  const int n = config.plant.num_links();
  const auto gain_names = tuning::PidGains::GainNames(n);
  tuning::PidTuningOptions tuning_options;
  tuning_options.objectives = tuning::ParseObjectives(t.objectives);
  tuning_options.lower_bounds = t.gain_lower_bounds;
  tuning_options.upper_bounds = t.gain_upper_bounds;
  const tuning::PidTuningProblem problem(config.MakeSimulator(), config.nominal_model,
                                         config.controller_options, tuning_options);
  const auto& objectives = problem.options().objectives;

  std::vector<Scored> manual;
  for (const char* set : {"set4", "set3", "set2", "set1"})
    manual.push_back(Score(problem, set, tuning::PidGains::Named(set, n).ToVector()));

  solvers::Nsga2Options options;
  options.population_size = t.population;
  options.generations = t.generations;
  options.crossover_probability = t.crossover_probability;
  options.mutation_probability = t.mutation_probability;
  options.crossover_eta = t.crossover_eta;
  options.mutation_eta = t.mutation_eta;
  options.seed = t.seed;
  options.num_threads = threads;
  options.hypervolume_reference = ReferencePoint(manual);

  // Output folder and checkpoint claimed before the run (no result lost).
  std::vector<std::pair<std::string, Eigen::VectorXd>> manual_objectives;
  for (const Scored& s : manual) manual_objectives.push_back({s.name, s.objectives});
  const CheckpointGuard checkpoint(a.checkpoint, a.resume, a.overwrite,
                                   TuningFingerprint(a.config_path, config, problem, Nsga2FingerprintJson(options),
                                                     manual_objectives));
  options.resume_from = checkpoint.resume_state();
  if (checkpoint.writer() != nullptr) options.observers.push_back(checkpoint.writer());
  const RunFolder folder = ClaimRunFolder(a.out, "tune");
  const std::filesystem::path& out_dir = folder.path();
  std::unique_ptr<Nsga2ProgressObserver> progress;
  if (!a.quiet && StderrIsTerminal()) {
    progress = std::make_unique<Nsga2ProgressObserver>(std::cerr, t.generations, [&problem](const solvers::Nsga2State&) {
      return "diverged " + std::to_string(problem.diverged_evaluations());
    });
    options.observers.push_back(progress.get());
  }
  InterruptFlag interrupt;
  options.stop_requested = interrupt.flag();
  const solvers::Summary summary = solvers::Nsga2(options).Solve(problem);
  if (progress) progress->Finish();
  if (summary.termination == solvers::TerminationType::kInvalidInput)
    throw std::invalid_argument(summary.message + (a.resume ? " (resume with the options of the interrupted run)" : ""));
  if (!summary.IsSolutionUsable()) throw std::runtime_error(summary.BriefReport());

  // Re-fly each front point once for its metrics (a front is at most one
  // population: cheap next to the run).
  std::vector<Scored> front;
  for (size_t k = 0; k < summary.solutions.size(); ++k)
    front.push_back(Score(problem, "front" + std::to_string(k), summary.solutions[k].x));
  const bool any_feasible = std::any_of(front.begin(), front.end(), [](const Scored& s) {
    return s.result.status == tuning::SimulationStatus::kCompleted;
  });

  std::vector<std::string> header = gain_names;
  for (auto o : objectives) header.push_back(tuning::ObjectiveColumn(o));
  for (int i = 1; i <= n; ++i) header.push_back("overshoot" + std::to_string(i) + "_deg_metric");
  for (int i = 1; i <= n; ++i) header.push_back("settling" + std::to_string(i) + "_s");
  for (const char* c : {"tracking_starts_s", "max_position_deviation_m", "max_attitude_deviation_deg", "status"})
    header.push_back(c);
  CsvTable table(header);
  auto optional_cell = [](const std::optional<double>& v) { return v ? FormatDouble(*v) : std::string(""); };
  for (const Scored& s : front) {
    std::vector<std::string> cells;
    for (int i = 0; i < s.gains.size(); ++i) cells.push_back(FormatDouble(s.gains[i]));
    for (int i = 0; i < s.objectives.size(); ++i) cells.push_back(FormatDouble(s.objectives[i]));
    const auto& m = s.result.metrics;
    for (double v : m.overshoot_deg) cells.push_back(FormatDouble(v));
    for (const auto& v : m.settling_time_s) cells.push_back(optional_cell(v));
    cells.push_back(optional_cell(m.tracking_starts_s));
    cells.push_back(optional_cell(m.max_position_deviation_m));
    cells.push_back(optional_cell(m.max_attitude_deviation_deg));
    cells.push_back(tuning::ToString(s.result.status));
    table.AddRow(cells);
  }
  table.Write(out_dir / "pareto.csv");

  // Points A (min G1) and B (min G2) of Figure 5.4, and the knee.
  Eigen::MatrixXd f(objectives.size(), front.size());
  for (size_t k = 0; k < front.size(); ++k) f.col(k) = front[k].objectives;
  int a_index = 0, b_index = 0;
  for (int k = 0; k < f.cols(); ++k) {
    if (f(0, k) < f(0, a_index)) a_index = k;
    if (f(1, k) < f(1, b_index)) b_index = k;
  }
  const int knee = front.size() >= 2 ? solvers::KneePointIndex(f) : 0;
  const Scored& set4 = manual[0];
  const Scored& set1 = manual[3];
  nlohmann::json dominating = nlohmann::json::array();
  for (size_t k = 0; k < front.size(); ++k) {
    if (front[k].result.status == tuning::SimulationStatus::kCompleted &&
        front[k].objectives[0] < set4.objectives[0] && front[k].objectives[1] < set4.objectives[1])
      dominating.push_back(k);
  }

  nlohmann::json json;
  json["command"] = "tune";
  json["config"] = config.source;
  json["plant"] = {{"links", n},
                   {"link_length_m", config.plant.links[0].length_m},
                   {"link_mass_kg", config.plant.links[0].mass_kg},
                   {"payload_kg", config.plant.payload_kg},
                   {"rotor_force_limits", config.plant_options.rotor_limits.enabled}};
  json["integrator"] = tuning::ToString(config.simulation.integrator);
  json["rk4_steps_per_sample"] = config.simulation.rk4.steps_per_interval;
  json["objectives"] = t.objectives;
  json["settings"] = Nsga2OptionsJson(options);
  json["seed"] = t.seed;
  json["threads"] = threads;
  json["gain_bounds"] = {{"lower", VectorJson(problem.LowerBounds())}, {"upper", VectorJson(problem.UpperBounds())}};
  json["resumed_from_generation"] = a.resume ? nlohmann::json(checkpoint.resume_state()->generation) : nlohmann::json(nullptr);
  json["termination"] = solvers::TerminationTypeName(summary.termination);
  json["generations_completed"] = summary.iterations;
  json["evaluations"] = summary.evaluations;
  json["diverged_evaluations"] = problem.diverged_evaluations();
  json["diverged_evaluations_note"] = "simulations that diverged in this session (a resumed run counts from its resume)";
  json["wall_time_s"] = summary.wall_time_s;
  json["total_wall_time_s"] = summary.history.empty() ? 0.0 : summary.history.back().wall_time_s;
  json["front_size"] = front.size();
  json["front_has_a_flying_solution"] = any_feasible;
  json["hypervolume_reference_point"] = VectorJson(options.hypervolume_reference);
  json["hypervolume_reference_rule"] = "10 x the objectives of the first manual set that flies (set4, set3, set2, set1)";
  json["history"] = HistoryJson(summary.history);
  json["point_a_min_g1"] = ScoredJson(front[a_index], gain_names, objectives);
  json["point_b_min_g2"] = ScoredJson(front[b_index], gain_names, objectives);
  json["knee"] = ScoredJson(front[knee], gain_names, objectives);
  json["knee"]["method"] = "largest normalised distance to the hyperplane through the extreme points (Das 1999)";
  json["knee"]["front_index"] = knee;
  json["manual_set1"] = ScoredJson(set1, gain_names, objectives);
  json["manual_set4"] = ScoredJson(set4, gain_names, objectives);
  json["front_indices_dominating_set4_in_g1_and_g2"] = dominating;
  WriteJsonFile(out_dir / "summary.json", json);

  std::string plot_note;
  TuningPlotInput plot{out_dir, f, a_index, b_index, knee, {}, {}};
  plot.marks = {{"set 1", set1.objectives}, {"set 4", set4.objectives}};
  plot.responses = {{"knee", &front[knee].result}, {"set 1", &set1.result}, {"set 4", &set4.result}};
  const bool plotted = WriteTuningPlots(plot, &plot_note);

  std::printf("NSGA-II on %d gains: %zu points on the front after %d generations, %lld simulations "
              "(%lld diverged), %.2f s\n",
              static_cast<int>(gain_names.size()), front.size(), summary.iterations,
              static_cast<long long>(summary.evaluations), static_cast<long long>(problem.diverged_evaluations()),
              summary.wall_time_s);
  auto line = [&](const char* label, const Scored& s) {
    std::printf("  %-14s G1 %-12.6g G2 %-10.4g %s\n", label, s.objectives[0], s.objectives[1],
                tuning::ToString(s.result.status));
  };
  line("A (min G1)", front[a_index]);
  line("B (min G2)", front[b_index]);
  line("knee", front[knee]);
  line("manual set 4", set4);
  line("manual set 1", set1);
  std::printf("  %zu front points dominate manual set 4 in both G1 and G2\n", dominating.size());
  if (interrupt.requested())
    std::printf("interrupted after generation %d of %d%s\n", summary.iterations, t.generations,
                a.checkpoint.empty() ? "" : "; continue with the same options and --resume");
  if (!plotted) std::printf("plots skipped: %s\n", plot_note.c_str());
  std::printf("wrote %s/{pareto.csv,summary.json%s}\n", out_dir.c_str(), plotted ? ",pareto.png,responses.png" : "");
  std::fflush(stdout);
  checkpoint.ThrowIfWriteFailed(out_dir);
}

}  // namespace

void AddTuneCommand(CLI::App& app) {
  auto a = std::make_shared<TuneArgs>();
  CLI::App* cmd = app.add_subcommand(
      "tune", "Auto-tune the PID gains with NSGA-II (seed ch. 5); no arguments: the seed's case");
  cmd->add_option("--config", a->config_path, "YAML configuration (plant, scenario, tuning: ...)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--population", a->population, "individuals per generation (60)");
  cmd->add_option("--generations", a->generations, "generations (50)");
  cmd->add_option("--objectives", a->objectives, "g1,g2 or g1,g2,overshoot1")
      ->check(CLI::IsMember({"g1,g2", "g1,g2,overshoot1"}));
  cmd->add_option("--link-length", a->link_length_m, "every link's length (m)")->check(Positive());
  cmd->add_option("--link-mass", a->link_mass_kg, "every link's mass (kg)")->check(Positive());
  cmd->add_option("--payload", a->payload_kg, "payload at the end effector, plant only (kg)")
      ->check(NonNegative());
  cmd->add_option("--threads", a->threads, "OpenMP threads (0: all cores; results do not depend on it)");
  cmd->add_option("--seed", a->seed, "seed of every random choice (1)")->check(SeedValue());
  cmd->add_option("--checkpoint", a->checkpoint, "write the whole state here after each generation");
  cmd->add_flag("--resume", a->resume, "continue from --checkpoint FILE (same problem and settings)");
  cmd->add_flag("--overwrite", a->overwrite, "replace an existing --checkpoint FILE instead of refusing");
  cmd->add_flag("--quiet", a->quiet, "no progress line");
  cmd->add_flag("--strict", a->strict, "refuse inertias that break the triangle inequality");
  cmd->add_option("--out", a->out, "output folder (runs/tune-<timestamp>)");
  cmd->callback([a]() { RunTune(*a); });
}

}  // namespace sera::toolbox
