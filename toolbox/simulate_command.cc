// `sera simulate`: one closed-loop run, a metrics table, optional files.
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>

#include "toolbox/cli_checks.h"
#include "toolbox/atomic_file.h"
#include "toolbox/commands.h"
#include "toolbox/gains_csv.h"
#include "toolbox/run_folder.h"
#include "toolbox/simulation_config.h"
#include "toolbox/simulation_report.h"

namespace sera::toolbox {
namespace {

struct SimulateArgs {
  std::string config_path;
  std::string gains;
  std::optional<int> row;
  std::optional<double> link_length_m, link_mass_kg, payload_kg;
  std::string integrator;
  std::string out_dir;
  bool strict = false;
};

void RunSimulate(const SimulateArgs& a) {
  SimulationConfig config = a.config_path.empty() ? SimulationConfig{} : LoadSimulationConfig(a.config_path);
  if (a.strict) config.strict = true;
  ApplyArmOverrides(config, a.link_length_m, a.link_mass_kg, a.payload_kg);
  if (!a.integrator.empty()) config.simulation.integrator = tuning::ParseIntegratorKind(a.integrator);
  if (a.row && a.gains.empty()) throw std::invalid_argument("--row: only with --gains FILE.csv");
  if (!a.gains.empty()) {
    config.gains = ResolveGains(a.gains, a.row, config.plant.num_links());
    config.gains_name = a.gains;
    config.controller = ControllerType::kCascadedPid;
  }
  PrintInertiaWarning(ValidateSimulationConfig(config), std::cerr);

  std::optional<RunFolder> folder;  // claimed (created, writable, locked) before the run
  if (!a.out_dir.empty()) folder = ClaimRunFolder(a.out_dir, "simulate");
  const auto simulator = config.MakeSimulator();
  auto controller = config.MakeController();
  const tuning::SimulationResult result = simulator.Run(*controller);

  std::cout << "config: " << config.source << "; controller: " << controller->Name();
  if (config.controller == ControllerType::kCascadedPid) std::cout << " (gains " << config.gains_name << ")";
  std::cout << "; integrator: " << tuning::ToString(config.simulation.integrator) << "\n";
  PrintMetricsTable(result, std::cout);

  if (folder) {
    std::ostringstream csv;
    WriteTrajectoryCsv(result, config.plant.num_links(), csv);
    ReplaceFileAtomically(a.out_dir + "/trajectory.csv", csv.str());
    nlohmann::json metrics = MetricsJson(result);
    metrics["config"] = config.source;
    metrics["gains"] = config.controller == ControllerType::kCascadedPid ? config.gains_name : "none";
    metrics["integrator"] = tuning::ToString(config.simulation.integrator);
    metrics["settling_band"] = {{"fraction_of_step", config.simulation.metrics.settling_fraction},
                                {"min_deg", config.simulation.metrics.settling_min_band_deg}};
    metrics["tracking_threshold_m"] = config.simulation.metrics.tracking_threshold_m;
    ReplaceFileAtomically(a.out_dir + "/metrics.json", metrics.dump(2) + "\n");
    std::cout << "wrote " << a.out_dir << "/trajectory.csv and metrics.json\n";
  }
  if (result.status == tuning::SimulationStatus::kDiverged) {
    std::cout << "note: the closed loop diverged; metrics cover the samples before it\n";
  }
}

}  // namespace

void AddSimulateCommand(CLI::App& app) {
  auto args = std::make_shared<SimulateArgs>();
  CLI::App* cmd = app.add_subcommand("simulate", "Fly one closed-loop run and print its metrics");
  cmd->add_option("--config", args->config_path, "YAML configuration (default: the seed's case)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--gains", args->gains, "set1|set2|set3|set4|set5|set6 or a gains CSV file");
  cmd->add_option("--row", args->row, "row of the gains CSV (0-based, default 0)")->check(NonNegative());
  cmd->add_option("--link-length", args->link_length_m, "every link's length (m)")->check(Positive());
  cmd->add_option("--link-mass", args->link_mass_kg, "every link's mass (kg)")->check(Positive());
  cmd->add_option("--payload", args->payload_kg, "payload at the end effector, plant only (kg)")
      ->check(NonNegative());
  cmd->add_option("--integrator", args->integrator, "rk4|cvode-bdf|cvode-adams")
      ->check(CLI::IsMember({"rk4", "cvode-bdf", "cvode-adams"}));
  cmd->add_option("--out", args->out_dir, "write trajectory.csv and metrics.json here");
  cmd->add_flag("--strict", args->strict, "refuse inertias that break the triangle inequality");
  cmd->callback([args]() { RunSimulate(*args); });
}

}  // namespace sera::toolbox
