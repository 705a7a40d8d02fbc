#include "sera/toolbox/jobs/simulate_flight.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <ostream>
#include <sstream>
#include <stdexcept>

#include "sera/solvers/indicators.h"
#include "sera/toolbox/io/atomic_file.h"
#include "sera/toolbox/io/csv_table.h"
#include "sera/toolbox/io/gains_csv.h"
#include "sera/toolbox/io/run_folder.h"
#include "sera/toolbox/io/simulation_report.h"
#include "sera/toolbox/io/solver_json.h"
#include "sera/toolbox/io/tuning_plots.h"
#include "sera/toolbox/jobs/study_case_front.h"

namespace sera::toolbox {
namespace {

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

// --run flies the folder's own plant: the arm options are refused.
void RefuseArmOptions(const FlightRequest& a) {
  if (a.link_length_m || a.link_mass_kg || a.payload_kg)
    throw std::invalid_argument(std::string(a.link_length_m ? "--link-length" : a.link_mass_kg ? "--link-mass" : "--payload") +
                                ": --run flies the run's own plant; change the plant with --config " +
                                (std::filesystem::path(a.run_dir) / "selected.yaml").string() +
                                " (from sera select) instead");
}

// Row f.row of the folder's front on its configuration, as the cascaded PID.
void UseFrontRow(Flight& f, const std::string& dir) {
  if (f.row >= f.front->num_rows())
    throw std::invalid_argument("--row: " + f.front->path + " has " + std::to_string(f.front->num_rows()) + " rows, row " +
                                std::to_string(f.row) + " does not exist");
  f.config.gains = tuning::PidGains::FromVector(f.front->Gains(f.config.plant.num_links()).col(f.row));
  f.config.gains_name = dir + " row " + std::to_string(f.row);
  f.config.controller = ControllerType::kCascadedPid;
}

// A row of a tune folder on that run's own config.yaml.
Flight FlightFromRun(const FlightRequest& a, std::ostream& warnings) {
  Flight f;
  f.from_run = true;
  const auto config_path = std::filesystem::path(a.run_dir) / "config.yaml";
  if (!std::filesystem::exists(config_path))
    throw std::invalid_argument("--run: '" + config_path.string() +
                                "' does not exist (expected a sera tune folder or a study's case folder)");
  CheckRunFolderDigests(a.run_dir, a.accept_modified, "--accept-modified", warnings);
  RefuseArmOptions(a);
  f.config = LoadResolvedConfig(config_path.string());
  f.front = ReadFrontTable((std::filesystem::path(a.run_dir) / "pareto.csv").string());
  f.row = ResolveRow(a.run_dir, a.row.value_or("0"));
  UseFrontRow(f, a.run_dir);
  return f;
}

// --row of a case's front: a number, or knee / A / B of its objectives (the
// knee as study.csv's: solvers::KneePointIndex; A and B: least first and
// second objective).
int ResolveCaseRow(const FrontTable& front, const std::vector<std::string>& objectives, const std::string& row) {
  if (row != "knee" && row != "A" && row != "B") return ResolveRow("", row);
  Eigen::MatrixXd f(objectives.size(), front.num_rows());
  for (size_t i = 0; i < objectives.size(); ++i)
    for (int k = 0; k < front.num_rows(); ++k) f(i, k) = front.Number(k, objectives[i]).value_or(NAN);
  if (row == "knee") return f.cols() >= 2 ? solvers::KneePointIndex(f) : 0;
  Eigen::Index best = 0;
  f.row(row == "A" ? 0 : std::min<int>(1, f.rows() - 1)).minCoeff(&best);
  return static_cast<int>(best);
}

// A row of a study case's front.csv on the case's config.yaml (its resolved
// configuration), as a tune folder's pareto.csv row.
Flight FlightFromCase(const FlightRequest& a, std::ostream& warnings) {
  RefuseArmOptions(a);
  CaseFront c = ReadCaseFront(a.run_dir, a.accept_modified, warnings);
  Flight f;
  f.from_run = true;
  f.config = LoadResolvedConfig(c.config_path.string());
  f.row = ResolveCaseRow(c.front, c.objectives, a.row.value_or("0"));
  f.front = std::move(c.front);
  UseFrontRow(f, a.run_dir);
  return f;
}

// --gains: a set name or a row of a gains CSV.
void ApplyGains(const FlightRequest& a, SimulationConfig& config) {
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

// --plant, --strict, the arm and the integrator over the configuration.
void ApplyOverrides(const FlightRequest& a, SimulationConfig& config) {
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
}

// Every tuning goal of the configuration on this flight, beside the front
// row's stored value when there is one.
std::vector<FlightGoal> ScoreGoals(const Flight& f, const tuning::SimulationResult& result) {
  const tuning::PidTuningProblem problem = MakeTuningProblem(f.config);
  tuning::GoalEvaluation e = problem.Combine({result});
  problem.ScoreLoopGoals(f.config.gains.ToVector(), &e);
  std::vector<FlightGoal> goals;
  for (size_t i = 0; i < problem.goals().size(); ++i) {
    const auto& g = problem.goals()[i];
    FlightGoal goal{g.Name(), std::nullopt, std::nullopt, g.hard};
    if (!e.diverged) goal.value = e.goal_values[i];
    if (f.front) {
      const int c = f.front->Column(goal.name);
      if (c >= 0) goal.stored = ParseCsvNumber(f.front->rows[f.row][c]);
    }
    goals.push_back(goal);
  }
  return goals;
}

}  // namespace

Flight ResolveFlight(const FlightRequest& a, std::ostream& warnings) {
  if (!a.run_dir.empty() && (!a.config_path.empty() || !a.gains.empty()))
    throw std::invalid_argument("--run: flies a row of a tune folder with its own config.yaml; drop --config and --gains");
  Flight f;
  if (!a.run_dir.empty() && IsStudyCaseFolder(a.run_dir)) f = FlightFromCase(a, warnings);
  else if (!a.run_dir.empty()) f = FlightFromRun(a, warnings);
  else f.config = a.config_path.empty() ? DefaultSimulationConfig() : LoadSimulationConfig(a.config_path);
  f.plants = std::max<int>(1, f.config.tuning.plants.size());
  f.plant = a.plant;
  ApplyOverrides(a, f.config);
  if (a.row && a.gains.empty() && a.run_dir.empty()) throw std::invalid_argument("--row: only with --gains FILE.csv or --run DIR");
  if (!a.gains.empty()) ApplyGains(a, f.config);
  PrintInertiaWarning(ValidateSimulationConfig(f.config), warnings);
  return f;
}

FlightResult FlyFlight(const Flight& f) {
  FlightResult r;
  const auto simulator = f.config.MakeSimulator();
  auto controller = f.config.MakeController();
  r.result = simulator.Run(*controller);
  r.controller_name = controller->Name();
  if (!f.config.plant_options.rotor_limits.enabled) {
    const models::RotorBand band = tuning::AirframeRotorBand(f.config.plant, f.config.plant_options);
    r.rotor_violation = RotorBandViolation(r.result.metrics, band.min_n, band.max_n);
  }
  if (f.config.controller == ControllerType::kCascadedPid) {
    // The goals' normalisation comes from the plant (hover thrust, ...): a
    // plant that flies but has none (gravity 0) is flown, its goals not scored.
    try {
      r.goals = ScoreGoals(f, r.result);
      r.goals_scored = true;
    } catch (const std::invalid_argument& e) {
      r.goals_error = e.what();
    }
  }
  return r;
}

bool WriteFlight(const Flight& f, const FlightResult& r, const std::filesystem::path& out_dir, std::string* why) {
  const SimulationConfig& config = f.config;
  std::ostringstream csv;
  WriteTrajectoryCsv(r.result, config.plant.num_links(), csv);
  ReplaceFileAtomically(out_dir / "trajectory.csv", csv.str());
  nlohmann::json goals;
  for (const FlightGoal& g : r.goals) goals[g.name] = g.value ? nlohmann::json(*g.value) : nlohmann::json(nullptr);
  nlohmann::json metrics = MetricsJson(r.result);
  metrics["config"] = config.source;
  metrics["gains"] = config.controller == ControllerType::kCascadedPid ? config.gains_name : "none";
  if (f.from_run) metrics["front_row"] = f.row;
  metrics["goals"] = goals;
  metrics["integrator"] = tuning::ToString(config.simulation.integrator);
  metrics["settling_band"] = {{"fraction_of_step", config.simulation.metrics.settling_fraction},
                              {"min_deg", config.simulation.metrics.settling_min_band_deg}};
  metrics["tracking_threshold_m"] = config.simulation.metrics.tracking_threshold_m;
  ReplaceFileAtomically(out_dir / "metrics.json", metrics.dump(2) + "\n");
  const models::RotorBand band = tuning::AirframeRotorBand(config.plant, config.plant_options);
  const std::string label = config.gains_name == "set4" ? "set 4" : config.gains_name == "config" ? "config gains" : "flown";
  return WriteResponsesPlot(out_dir / "responses.png", {{label, &r.result}}, why, std::pair{band.min_n, band.max_n});
}

}  // namespace sera::toolbox
