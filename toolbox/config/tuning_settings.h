#pragma once
// The `tuning:` section of a configuration: NSGA-II settings (Table 5.2 by
// default), gain bounds of (5.25), tuning goals, Bryson scales, the plants of
// a robust tuning, reference gains and a warm-start population.
//
//   tuning:
//     goals:
//       - {type: tracking}                                 # soft: an objective
//       - {type: max_position_deviation, max_m: 0.1, hard: true}
//       - {type: overshoot, link: 1, max_deg: 5, hard: true}
//     plants: [{payload_kg: 0.0}, {payload_kg: 0.2, payload_known: false}]

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <yaml-cpp/yaml.h>

#include "sera/solvers/nsga2.h"

#include "sera/models/aerial_manipulator_parameters.h"
#include "sera/tuning/pid_tuning_problem.h"
#include "sera/tuning/plant_dynamics.h"
#include "sera/tuning/scenario.h"
#include "sera/tuning/tuning_goals.h"

namespace sera::toolbox {

/// One plant of a robust tuning, as changes to the configured plant.
struct PlantOverride {
  std::string name;
  std::optional<double> payload_kg;     ///< replaces the plant's payload
  std::optional<double> link_mass_kg;   ///< every link (plant and controller model)
  std::optional<double> link_length_m;  ///< every link (plant and controller model)
  /// Whether the controller's model carries the payload (default: unknown to it).
  bool payload_known = false;
};

/// Overrides of NormalisationScales::Default; unset keeps the default.
struct ScaleOverrides {
  std::optional<double> position_m, roll_pitch_rad, yaw_rad;
  std::vector<double> joints_rad;  ///< empty, one value for every joint, or n values
  std::optional<double> thrust_rate_n_s, moment_rate_nm_s, yaw_moment_rate_nm_s;
  std::vector<double> joint_torque_rate_nm_s;  ///< empty, one, or n values
};

struct TuningSettings {
  /// NSGA-II's settings (Table 5.2 by default: population 60, 50
  /// generations, crossover 0.9, mutation 0.33, eta 20 / 20, seed 1). The
  /// YAML keys are tuning.population (population_size), generations,
  /// crossover_probability, mutation_probability, crossover_eta,
  /// mutation_eta and seed; the runner sets threads, observers, the warm
  /// start and the hypervolume reference.
  solvers::Nsga2Options nsga2;
  /// The soft goals as a comma list of goal types ("tracking,smoothness",
  /// the seed's "g1,g2" or "g1,g2,overshoot1").
  std::string objectives = "tracking,smoothness";
  /// `tuning.goals` when given (then they are every goal, soft and hard).
  std::vector<tuning::TuningGoal> goals;
  bool goals_given = false;
  ScaleOverrides scales;
  std::vector<PlantOverride> plants;
  /// Names ("config", set1..set6) whose objectives normalise the gradient
  /// tuners and set the hypervolume reference; the first that flies is used.
  std::vector<std::string> reference_gains = {"config", "set4", "set3", "set2", "set1"};
  /// Warm start: a gains CSV (e.g. a pareto.csv) or a comma list of set names
  /// ("config", set1..set6); "none" (or empty): every individual random. The
  /// default opens with the config's own gains, as systune starts from the
  /// current values: cold runs met every hard goal for one seed in three.
  std::string initial_population = "config";
  /// Per gain (PidGains::GainNames order); empty: [0, 50] for every gain.
  Eigen::VectorXd gain_lower_bounds;
  Eigen::VectorXd gain_upper_bounds;
  /// tuning.scenarios: the maneuvers every candidate flies, each a scenario
  /// block over the base scenario with a name (parsed with the configuration,
  /// which knows the base); empty: the base scenario alone.
  std::vector<tuning::Scenario> scenarios;
  /// tuning.noise_realisations (1..tuning::kMaxNoiseRealisations): seeded
  /// realisations of the scenarios' noise and gusts per (plant, scenario);
  /// each goal is noise_statistic over them.
  int noise_realisations = 1;
  tuning::NoiseStatistic noise_statistic = tuning::NoiseStatistic::kMean;
  /// tuning.noise_seed: the realisations' seeds derive from it (FlightSeed).
  std::uint64_t noise_seed = 1;
};

/// The most scenarios in tuning.scenarios.
inline constexpr std::size_t kMaxScenarios = 16;
/// The most flights per candidate: plants x scenarios x noise realisations.
inline constexpr std::size_t kMaxFlightCases = 2048;

/// Parses `tuning:`; throws std::invalid_argument naming the field.
void ParseTuningSettings(const YAML::Node& node, TuningSettings& settings, int num_links);
/// One plant override from YAML (`path` names it in errors).
PlantOverride ParsePlantOverride(const YAML::Node& node, const std::string& path);

/// The most plants one tuning flies each candidate on (tuning.plants,
/// --payloads): each multiplies the cost of every generation.
inline constexpr std::size_t kMaxPlants = 64;
/// "0,0.1,0.2" -> one override per payload (unknown to the controller).
std::vector<PlantOverride> PayloadPlants(const std::string& list);

/// Every goal of a run: tuning.goals when given, else the soft goals of
/// `objectives` plus, unless they are the seed's g1/g2 (whose problem (5.25)
/// has none), the default hard goals of tuning::DefaultGoals.
std::vector<tuning::TuningGoal> ResolveGoals(const TuningSettings& settings,
                                             const models::AerialManipulatorParameters& plant,
                                             const tuning::PlantOptions& plant_options);
/// The soft goals named by a comma list; throws naming `field`.
std::vector<tuning::TuningGoal> ParseObjectiveList(const std::string& list, const std::string& field);
/// The Bryson scales for the plant with the overrides applied.
tuning::NormalisationScales ResolveScales(const ScaleOverrides& overrides,
                                          const models::AerialManipulatorParameters& plant,
                                          const tuning::PlantOptions& plant_options);

/// Degrees (shortest decimal) that convert back to exactly `rad` with deg * pi / 180.
std::string ExactDegrees(double rad);

/// The YAML of one goal / of the resolved scales, as ParseTuningSettings reads them.
YAML::Node GoalYaml(const tuning::TuningGoal& goal);
YAML::Node ScalesYaml(const tuning::NormalisationScales& scales);
YAML::Node PlantOverrideYaml(const PlantOverride& plant);

}  // namespace sera::toolbox
