#pragma once
// The YAML configuration of a closed-loop experiment (plant, controller,
// scenario, simulation), shared by `sera simulate` and the tuning commands.
// Every key is optional; a missing one keeps the embedded default's
// (DefaultSimulationConfig: a physical airframe with rotor limits, see
// toolbox/config/default_config.yaml). SimulationConfig{} itself is the
// seed's idealised case (Table 5.1 plant, unlimited rotors, §5.5 scenario
// without approach, manual gain set 4), as examples/configs/seed_case.yaml.
// Unknown keys are errors naming the key and its line. Angles are given in
// degrees (keys ending in _deg) and converted to radians here.
//
//   SimulationConfig config = LoadSimulationConfig("examples/configs/free_fall.yaml");
//   ApplyArmOverrides(config, /*link_length_m=*/0.05, /*link_mass_kg=*/0.05, /*payload_kg=*/0.0);
//   auto simulator = config.MakeSimulator();
//   auto controller = config.MakeController();

#include <cstdint>
#include <memory>
#include <optional>
#include <ostream>
#include <string>

#include "sera/models/aerial_manipulator_parameters.h"
#include "sera/tuning/cascaded_pid_controller.h"
#include "sera/tuning/closed_loop_simulator.h"
#include "sera/toolbox/config/mpc_settings.h"
#include "sera/toolbox/config/tuning_settings.h"
#include "sera/tuning/pid_gains.h"
#include "sera/tuning/pid_tuning_problem.h"

namespace sera::toolbox {

enum class ControllerType { kCascadedPid, kNone };

struct SimulationConfig {
  std::string source = "seed case (Table 5.1, built in)";
  models::AerialManipulatorParameters plant = models::AerialManipulatorParameters::Seed();
  tuning::PlantOptions plant_options;
  /// The controller's own model; by default the plant as configured, without
  /// any payload added on the command line (the unknown-payload situation).
  models::AerialManipulatorParameters nominal_model = models::AerialManipulatorParameters::Seed();
  ControllerType controller = ControllerType::kCascadedPid;
  std::string gains_name = "set4";
  tuning::PidGains gains = tuning::PidGains::Named("set4", 3);
  tuning::CascadedPidOptions controller_options;
  tuning::Scenario scenario = tuning::Scenario::Seed(3);
  tuning::SimulationOptions simulation;
  bool strict = false;
  TuningSettings tuning;
  MpcSettings mpc;  ///< the MPC comparator (`mpc:`)

  tuning::ClosedLoopSimulator MakeSimulator() const;
  std::unique_ptr<tuning::Controller> MakeController() const;
  std::unique_ptr<tuning::Controller> MakeController(const tuning::PidGains& gains) const;
};

/// The seed's idealised case: SimulationConfig{} with its source named.
SimulationConfig SeedCaseConfig();
/// The embedded default (toolbox/config/default_config.yaml), validated.
SimulationConfig DefaultSimulationConfig();

/// Parses YAML text over the embedded default; `source` names it in errors.
/// Throws std::invalid_argument.
SimulationConfig ParseSimulationConfig(const std::string& yaml_text, const std::string& source);
/// Reads and parses a file. Throws std::invalid_argument (bad content or missing file).
SimulationConfig LoadSimulationConfig(const std::string& path);
/// A run folder's config.yaml (ResolvedConfigYaml), read over the seed case
/// instead of the embedded default: a file written now sets every key, and
/// one written before the physical default became the default gets the
/// defaults it was written under, never today's.
SimulationConfig LoadResolvedConfig(const std::string& path);

/// A scenarios file (`sera validate --scenarios`): one key, `scenarios:`, a
/// list of named scenario blocks as tuning.scenarios, each over the
/// configuration's base scenario and at its sample time; or a configuration
/// file (such as examples/configs/maneuvers.yaml) whose tuning.scenarios are
/// read the same way (its other keys are not used). Throws
/// std::invalid_argument naming the file and the field.
std::vector<tuning::Scenario> LoadScenarioFile(const std::string& path, const SimulationConfig& config);

/// Command-line overrides: every link's length and mass (plant and nominal
/// model: the arm configuration is known) and a payload (plant only).
void ApplyArmOverrides(SimulationConfig& config, std::optional<double> link_length_m,
                       std::optional<double> link_mass_kg, std::optional<double> payload_kg);

/// The configuration with one robust-tuning plant override applied: the
/// payload replaces the plant's (the controller's model keeps its own unless
/// payload_known), link masses and lengths change plant and model alike.
SimulationConfig ApplyPlantOverride(const SimulationConfig& config, const PlantOverride& plant);
/// The plant cases of a tuning: every plant (the configured one alone, or
/// one per tuning.plants entry) on every scenario (the base one alone, or one
/// per tuning.scenarios entry) under every noise realisation; plant i,
/// scenario s, realisation r is case (i S + s) N + r.
std::vector<tuning::PlantCase> MakePlantCases(const SimulationConfig& config);
/// The scenarios a tuning flies: tuning.scenarios, else the base scenario alone.
std::vector<tuning::Scenario> FlightScenarios(const SimulationConfig& config);
/// The seed of realisation r of scenario s (its gust and noise streams):
/// from tuning.noise_seed, s and r alone (common random numbers: every
/// candidate's realisation r is flown under the same draws).
std::uint64_t FlightSeed(std::uint64_t noise_seed, int scenario, int realisation);
/// The tuning problem of a configuration: its goals (ResolveGoals), scales,
/// bounds and plant cases.
tuning::PidTuningProblem MakeTuningProblem(const SimulationConfig& config);

/// Validates the whole configuration and returns the inertia warnings; throws
/// std::invalid_argument when something is out of range or, under strict, when
/// an inertia breaks the triangle inequality.
std::vector<std::string> ValidateSimulationConfig(const SimulationConfig& config);

/// Prints the inertia warnings as one warning line (nothing when none): the
/// seed's default links all break the triangle inequality, and one line says so.
void PrintInertiaWarning(const std::vector<std::string>& warnings, std::ostream& out);

}  // namespace sera::toolbox
