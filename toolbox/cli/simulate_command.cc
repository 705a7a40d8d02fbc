// `sera simulate`: one closed-loop run, a metrics table, optional files; with
// --run DIR --row K|knee|A|B, a front row of a `sera tune` folder flown on
// that run's own plant and scenario (its config.yaml).
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <optional>
#include <sstream>

#include <nlohmann/json.hpp>

#include "sera/toolbox/io/atomic_file.h"
#include "sera/toolbox/cli/cli_checks.h"
#include "sera/toolbox/io/run_folder.h"
#include "sera/toolbox/cli/commands.h"
#include "sera/toolbox/io/csv_table.h"
#include "sera/toolbox/io/front_table.h"
#include "sera/toolbox/io/gains_csv.h"
#include "sera/toolbox/config/simulation_config.h"
#include "sera/toolbox/io/simulation_report.h"
#include "sera/toolbox/jobs/tune_case.h"
#include "sera/toolbox/io/tuning_plots.h"

namespace sera::toolbox {
namespace {

struct SimulateArgs {
  std::string config_path;
  std::string gains;
  std::string run_dir;
  std::optional<std::string> row;
  int plant = 0;
  std::optional<double> link_length_m, link_mass_kg, payload_kg;
  std::string integrator;
  std::string out_dir;
  bool overwrite = false;
  bool accept_modified = false;
  bool strict = false;
};

// The front row named by --row: a number, or knee / A / B from summary.json.
int ResolveRow(const std::string& dir, const std::string& row) {
  const char* keys[][2] = {{"knee", "knee"}, {"A", "point_a"}, {"B", "point_b"}};
  for (const auto& [name, key] : keys) {
    if (row != name) continue;
    const auto path = std::filesystem::path(dir) / "summary.json";
    if (!std::filesystem::exists(path)) throw std::invalid_argument("--run: '" + path.string() + "' does not exist");
    const nlohmann::json summary = ReadJsonFile(path);
    if (!summary.contains(key) || summary[key].is_null())
      throw std::invalid_argument("--row " + row + ": " + path.string() + " has no " + key + " (no front row flies)");
    const nlohmann::json& point = summary[key];
    if (!point.is_object() || !point.contains("front_row") || !point["front_row"].is_number_integer())
      throw std::invalid_argument("--row " + row + ": " + path.string() + ": " + key + ".front_row is not a row number");
    return point["front_row"].get<int>();
  }
  char* end = nullptr;
  const long v = std::strtol(row.c_str(), &end, 10);
  if (row.empty() || *end != '\0' || v < 0)
    throw std::invalid_argument("--row: expected a row number >= 0, knee, A or B, got '" + row + "'");
  return static_cast<int>(v);
}

// Every tuning goal of the configuration on this run (v <= 1: met), beside
// the front row's stored value when there is one; returns them as JSON.
nlohmann::json PrintGoals(const tuning::PidTuningProblem& problem, const tuning::SimulationResult& result,
                          const FrontTable* front, int row) {
  nlohmann::json goals;
  const tuning::GoalEvaluation e = problem.Combine({result});
  std::cout << "goal                       value     " << (front ? "front row  " : "") << "met\n";
  for (size_t i = 0; i < problem.goals().size(); ++i) {
    const auto& g = problem.goals()[i];
    const std::string name = g.Name();
    goals[name] = e.diverged ? nlohmann::json(nullptr) : nlohmann::json(e.goal_values[i]);
    // Rounded to 4 significant digits (never cut off mid-number).
    auto rounded = [](double v) {
      char text[32];
      std::snprintf(text, sizeof text, "%.4g", v);
      return std::string(text);
    };
    std::cout << std::left << std::setw(26) << name << " " << std::setw(9)
              << (e.diverged ? std::string("-") : rounded(e.goal_values[i])) << " ";
    if (front) {
      const int c = front->Column(name);
      const auto stored = c >= 0 ? ParseCsvNumber(front->rows[row][c]) : std::nullopt;
      std::cout << std::setw(10) << (stored ? rounded(*stored) : std::string("")) << " ";
    }
    std::cout << (e.diverged ? "-" : e.goal_values[i] <= 1.0 ? "yes" : "NO") << (g.hard ? " (hard)" : " (soft)") << "\n";
  }
  std::cout << std::right;
  return goals;
}

void RunSimulate(const SimulateArgs& a) {
  if (!a.run_dir.empty() && (!a.config_path.empty() || !a.gains.empty()))
    throw std::invalid_argument("--run: flies a row of a tune folder with its own config.yaml; drop --config and --gains");
  SimulationConfig config;
  std::optional<FrontTable> front;
  int row = 0;
  if (!a.run_dir.empty()) {
    const auto config_path = std::filesystem::path(a.run_dir) / "config.yaml";
    if (!std::filesystem::exists(config_path))
      throw std::invalid_argument("--run: '" + config_path.string() + "' does not exist (expected a sera tune folder)");
    CheckRunFolderDigests(a.run_dir, a.accept_modified, "--accept-modified", std::cerr);
    if (a.link_length_m || a.link_mass_kg || a.payload_kg)
      throw std::invalid_argument(std::string(a.link_length_m ? "--link-length" : a.link_mass_kg ? "--link-mass" : "--payload") +
                                  ": --run flies the run's own plant; change the plant with --config " +
                                  (std::filesystem::path(a.run_dir) / "selected.yaml").string() +
                                  " (from sera select) instead");
    config = LoadResolvedConfig(config_path.string());
    front = ReadFrontTable((std::filesystem::path(a.run_dir) / "pareto.csv").string());
    row = ResolveRow(a.run_dir, a.row.value_or("0"));
    if (row >= front->num_rows())
      throw std::invalid_argument("--row: " + front->path + " has " + std::to_string(front->num_rows()) + " rows, row " +
                                  std::to_string(row) + " does not exist");
    config.gains = tuning::PidGains::FromVector(front->Gains(config.plant.num_links()).col(row));
    config.gains_name = a.run_dir + " row " + std::to_string(row);
    config.controller = ControllerType::kCascadedPid;
  } else {
    config = a.config_path.empty() ? DefaultSimulationConfig() : LoadSimulationConfig(a.config_path);
  }
  if (a.plant < 0 || (a.plant > 0 && a.plant >= static_cast<int>(config.tuning.plants.size())))
    throw std::invalid_argument("--plant: expected 0.." + std::to_string(std::max<int>(0, config.tuning.plants.size() - 1)) +
                                " (the config's tuning.plants), got " + std::to_string(a.plant));
  if (!config.tuning.plants.empty()) {
    config = ApplyPlantOverride(config, config.tuning.plants[a.plant]);
    config.tuning.plants.clear();
  }
  if (a.strict) config.strict = true;
  ApplyArmOverrides(config, a.link_length_m, a.link_mass_kg, a.payload_kg);
  if (!a.integrator.empty()) config.simulation.integrator = tuning::ParseIntegratorKind(a.integrator);
  if (a.row && a.gains.empty() && a.run_dir.empty()) throw std::invalid_argument("--row: only with --gains FILE.csv or --run DIR");
  if (!a.gains.empty()) {
    std::optional<int> csv_row;
    if (a.row) {
      char* end = nullptr;
      const long v = std::strtol(a.row->c_str(), &end, 10);
      if (a.row->empty() || *end != '\0' || v < 0)
        throw std::invalid_argument("--row: with --gains FILE expected a row number >= 0, got '" + *a.row + "'");
      csv_row = static_cast<int>(v);
    }
    config.gains = ResolveGains(a.gains, csv_row, config.plant.num_links());
    config.gains_name = a.gains;
    config.controller = ControllerType::kCascadedPid;
  }
  PrintInertiaWarning(ValidateSimulationConfig(config), std::cerr);

  std::optional<RunFolder> folder;  // claimed (created, writable, locked) before the run
  if (!a.out_dir.empty()) folder = ClaimRunFolder(a.out_dir, "simulate", "--out", ExistingOutputFor(a.overwrite));
  const auto simulator = config.MakeSimulator();
  auto controller = config.MakeController();
  const tuning::SimulationResult result = simulator.Run(*controller);

  std::cout << "config: " << config.source << "; controller: " << controller->Name();
  if (config.controller == ControllerType::kCascadedPid) std::cout << " (gains " << config.gains_name << ")";
  std::cout << "; integrator: " << tuning::ToString(config.simulation.integrator) << "\n";
  PrintMetricsTable(result, std::cout);
  if (!config.plant_options.rotor_limits.enabled) {
    const models::RotorBand band = tuning::AirframeRotorBand(config.plant, config.plant_options);
    const std::string violation = RotorBandViolation(result.metrics, band.min_n, band.max_n);
    if (!violation.empty())
      std::cerr << "sera simulate: warning: " << (a.run_dir.empty() ? config.gains_name : "row " + std::to_string(row))
                << " " << violation << ": the plant's rotors are idealised (plant.rotor_force_limits.enabled: "
                << "false), a real airframe cannot fly these gains\n";
  }

  nlohmann::json goals;
  if (config.controller == ControllerType::kCascadedPid) {
    // The goals' normalisation comes from the plant (hover thrust, ...): a
    // plant that flies but has none (gravity 0) is flown, its goals not scored.
    try {
      goals = PrintGoals(MakeTuningProblem(config), result, front ? &*front : nullptr, row);
    } catch (const std::invalid_argument& e) {
      std::cout << "goals not scored: " << e.what() << "\n";
    }
  }

  if (folder) {
    std::ostringstream csv;
    WriteTrajectoryCsv(result, config.plant.num_links(), csv);
    ReplaceFileAtomically(a.out_dir + "/trajectory.csv", csv.str());
    nlohmann::json metrics = MetricsJson(result);
    metrics["config"] = config.source;
    metrics["gains"] = config.controller == ControllerType::kCascadedPid ? config.gains_name : "none";
    if (!a.run_dir.empty()) metrics["front_row"] = row;
    metrics["goals"] = goals;
    metrics["integrator"] = tuning::ToString(config.simulation.integrator);
    metrics["settling_band"] = {{"fraction_of_step", config.simulation.metrics.settling_fraction},
                                {"min_deg", config.simulation.metrics.settling_min_band_deg}};
    metrics["tracking_threshold_m"] = config.simulation.metrics.tracking_threshold_m;
    ReplaceFileAtomically(a.out_dir + "/metrics.json", metrics.dump(2) + "\n");
    std::string why;
    const models::RotorBand band = tuning::AirframeRotorBand(config.plant, config.plant_options);
    const bool plotted = WriteResponsesPlot(std::filesystem::path(a.out_dir) / "responses.png",
                                            {{config.gains_name == "set4" ? "set 4" : config.gains_name == "config" ? "config gains" : "flown", &result}}, &why,
                                            std::pair{band.min_n, band.max_n});
    std::cout << "wrote " << a.out_dir << "/trajectory.csv, metrics.json" << (plotted ? ", responses.png" : "") << "\n";
    if (!plotted) std::cout << "plot skipped: " << why << "\n";
  }
  if (result.status == tuning::SimulationStatus::kDiverged) {
    std::cout << "note: the closed loop diverged; metrics cover the samples before it\n";
  }
}

}  // namespace

void AddSimulateCommand(CLI::App& app) {
  auto args = std::make_shared<SimulateArgs>();
  CLI::App* cmd = app.add_subcommand("simulate", "Fly one closed-loop run and print its metrics and goals");
  cmd->add_option("--config", args->config_path, "YAML configuration, read over the embedded default (the x500 airframe; the seed's: examples/configs/seed_case.yaml; a selected.yaml)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--gains", args->gains, "set1|set2|set3|set4|set5|set6 or a gains CSV file");
  cmd->add_option("--run", args->run_dir, "a sera tune folder: fly its --row on its own config.yaml");
  cmd->add_option("--row", args->row, "row of the gains CSV or of --run's pareto.csv (0-based), or knee, A, B");
  cmd->add_option("--plant", args->plant, "which of the config's tuning.plants to fly (0-based, default 0)")
      ->check(NonNegative());
  cmd->add_option("--link-length", args->link_length_m, "every link's length (m)")->check(Positive());
  cmd->add_option("--link-mass", args->link_mass_kg, "every link's mass (kg)")->check(Positive());
  cmd->add_option("--payload", args->payload_kg, "payload at the end effector, plant only (kg)")
      ->check(NonNegative());
  cmd->add_option("--integrator", args->integrator,
                  "dp54 (default)|bs32|rk4|cvode-bdf|cvode-adams|arkode-dp745|arkode-bs423")
      ->check(CLI::IsMember({"dp54", "bs32", "rk4", "cvode-bdf", "cvode-adams", "arkode-dp745", "arkode-bs423"}));
  AddOutputOptions(cmd, &args->out_dir, &args->overwrite, "write trajectory.csv, metrics.json and responses.png here");
  cmd->add_flag("--accept-modified", args->accept_modified,
                "with --run: fly a folder whose config.yaml or pareto.csv changed after sera tune wrote them (warns)");
  cmd->add_flag("--strict", args->strict, "refuse inertias that break the triangle inequality");
  cmd->callback([args]() { RunSimulate(*args); });
}

}  // namespace sera::toolbox
