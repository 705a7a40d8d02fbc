// `sera simulate`: one closed-loop run, a metrics table, optional files; with
// --run DIR --row K|knee|A|B, a front row of a `sera tune` folder (or of a
// study's case folder) flown on that run's own plant and scenario (its
// config.yaml).
#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <optional>

#include "sera/toolbox/cli/cli_checks.h"
#include "sera/toolbox/cli/commands.h"
#include "sera/toolbox/io/run_folder.h"
#include "sera/toolbox/io/simulation_report.h"
#include "sera/toolbox/jobs/simulate_flight.h"

namespace sera::toolbox {
namespace {

struct SimulateArgs {
  FlightRequest request;
  std::string out_dir;
  bool overwrite = false;
};

// Rounded to 4 significant digits (never cut off mid-number).
std::string Rounded(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.4g", v);
  return std::string(text);
}

// Every tuning goal on this run (v <= 1: met), beside the front row's stored value.
void PrintGoals(const std::vector<FlightGoal>& goals, bool from_run) {
  std::cout << "goal                       value     " << (from_run ? "front row  " : "") << "met\n";
  for (const FlightGoal& g : goals) {
    std::cout << std::left << std::setw(26) << g.name << " " << std::setw(9) << (g.value ? Rounded(*g.value) : "-") << " ";
    if (from_run) std::cout << std::setw(10) << (g.stored ? Rounded(*g.stored) : std::string("")) << " ";
    // A soft goal is an objective, minimised: it has no pass mark to miss.
    if (!g.hard) std::cout << "- (soft: minimised)\n";
    else std::cout << (!g.value ? "-" : *g.value <= 1.0 ? "yes" : "NO") << " (hard)\n";
  }
  std::cout << std::right;
}

void PrintFlight(const Flight& f, const FlightResult& r) {
  const SimulationConfig& config = f.config;
  std::cout << "config: " << config.source << "; controller: " << r.controller_name;
  if (config.controller == ControllerType::kCascadedPid) std::cout << " (gains " << config.gains_name << ")";
  std::cout << "; integrator: " << tuning::ToString(config.simulation.integrator) << "\n";
  PrintMetricsTable(r.result, std::cout);
  if (!r.rotor_violation.empty())
    std::cerr << "sera simulate: warning: " << (f.from_run ? "row " + std::to_string(f.row) : config.gains_name) << " "
              << r.rotor_violation << ": the plant's rotors are idealised (plant.rotor_force_limits.enabled: "
              << "false), a real airframe cannot fly these gains\n";
  if (r.goals_scored) PrintGoals(r.goals, f.front.has_value());
  if (r.goals_scored && f.front && f.plants > 1)
    std::cout << "(front row: the worst case over the run's " << f.plants << " plants; this flight is plant " << f.plant
              << ", --plant K flies another)\n";
  else if (!r.goals_error.empty()) std::cout << "goals not scored: " << r.goals_error << "\n";
}

void RunSimulate(const SimulateArgs& a) {
  const Flight flight = ResolveFlight(a.request, std::cerr);
  std::optional<RunFolder> folder;  // claimed (created, writable, locked) before the run
  if (!a.out_dir.empty()) folder = ClaimRunFolder(a.out_dir, "simulate", "--out", ExistingOutputFor(a.overwrite));
  const FlightResult result = FlyFlight(flight);
  PrintFlight(flight, result);
  if (folder) {
    std::string why;
    const bool plotted = WriteFlight(flight, result, folder->path(), &why);
    std::cout << "wrote " << a.out_dir << "/trajectory.csv, metrics.json" << (plotted ? ", responses.png, responses.gp" : "") << "\n";
    if (!plotted) std::cout << "plot skipped: " << why << "\n";
  } else {
    std::cout << "nothing written (--out DIR writes trajectory.csv, metrics.json and responses.png)\n";
  }
  if (result.result.status == tuning::SimulationStatus::kDiverged)
    std::cout << "note: the closed loop diverged; metrics cover the samples before it\n";
}

}  // namespace

void AddSimulateCommand(CLI::App& app) {
  auto args = std::make_shared<SimulateArgs>();
  CLI::App* cmd = app.add_subcommand("simulate", "Fly one closed-loop run and print its metrics and goals");
  cmd->add_option("--config", args->request.config_path, "YAML configuration, read over the embedded default (the x500 airframe; the seed's: examples/configs/seed_case.yaml; a selected.yaml)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--gains", args->request.gains, "set1|set2|set3|set4|set5|set6 or a gains CSV file");
  cmd->add_option("--run", args->request.run_dir, "a sera tune folder or a study's case folder (runs/STUDY/cases/ID): fly its --row on its own config.yaml");
  cmd->add_option("--row", args->request.row, "row of the gains CSV or of --run's pareto.csv (a case: front.csv; 0-based), or knee, A, B");
  cmd->add_option("--plant", args->request.plant, "which of the config's tuning.plants to fly (0-based, default 0)")
      ->check(NonNegative());
  cmd->add_option("--link-length", args->request.link_length_m, "every link's length (m)")->check(Positive());
  cmd->add_option("--link-mass", args->request.link_mass_kg, "every link's mass (kg)")->check(Positive());
  cmd->add_option("--payload", args->request.payload_kg, "payload at the end effector, plant only (kg)")
      ->check(NonNegative());
  cmd->add_option("--integrator", args->request.integrator,
                  "dp54 (default)|bs32|rk4|cvode-bdf|cvode-adams|arkode-dp745|arkode-bs423")
      ->check(CLI::IsMember({"dp54", "bs32", "rk4", "cvode-bdf", "cvode-adams", "arkode-dp745", "arkode-bs423"}));
  AddOutputOptions(cmd, &args->out_dir, &args->overwrite, "write trajectory.csv, metrics.json and responses.png here");
  cmd->add_flag("--accept-modified", args->request.accept_modified,
                "with --run: fly a folder whose config.yaml or pareto.csv changed after sera tune wrote them (warns)");
  cmd->add_flag("--strict", args->request.strict, "refuse inertias that break the triangle inequality");
  cmd->callback([args]() { RunSimulate(*args); });
}

}  // namespace sera::toolbox
