#pragma once
// A batch study file (`sera study study.yaml`): a grid (or list) of settings
// of the closed-loop configuration x methods x seeds, expanded into cases with
// readable ids. Everything is parsed and every case's configuration validated
// here, before any case runs, so a bad study file fails at once (exit 2)
// naming its key.
//
//   name: arm_lengths
//   config: ../configs/short_scenario.yaml   # optional base config (relative to this file)
//   overrides: {scenario.duration_s: 8}      # optional, for every case
//   grid:                                    # or  cases: [{link_length_m: 0.05}, ...]
//     link_length_m: [0.05, 0.1, 0.15]
//     payload_kg: [0, 0.2]
//   methods:
//     - nsga2: {population: 16, generations: 6}
//     - nlopt: {algorithm: LN_COBYLA, epsilons: 3, start_spread: 0.2}
//     - mpc
//   seeds: [1, 2, 3]
//
// Setting keys are dotted config keys (plant.payload_kg, scenario.duration_s,
// tuning.objectives, ...) or the arm keys link_length_m, link_mass_kg
// (every link, plant and nominal model) and payload_kg (plant only), which
// act like `sera tune --link-length/--link-mass/--payload`.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sera/toolbox/config/simulation_config.h"

namespace sera::toolbox {

enum class StudyMethodKind { kNsga2, kNlopt, kIpopt, kMpc };
const char* ToString(StudyMethodKind kind);

/// One entry of `methods:`.
struct StudyMethod {
  std::string label;  ///< unique; in case ids (default: the kind's name)
  StudyMethodKind kind = StudyMethodKind::kNsga2;
  /// NSGA-II: overrides of the config's tuning.population / generations.
  std::optional<int> population, generations;
  /// NSGA-II: warm-start individuals (tuning.initial_population: set names
  /// such as "set4", or a gains CSV); empty: a random first generation.
  std::string initial_population;
  /// ε-sweeps (NLopt, Ipopt): ε-constraint solves between the anchors.
  int epsilons = 3;
  /// NLopt algorithm; it must take inequality constraints.
  std::string algorithm = "LN_COBYLA";
  /// Simulations for the whole sweep; 0: equal to the study's first NSGA-II
  /// method's population x (generations + 1).
  std::int64_t budget = 0;
  /// The sweep starts from manual set 4 with every gain scaled by
  /// exp(start_spread u), u uniform in [-1, 1) from the case's seed; 0: set 4
  /// itself, a deterministic method that runs once per group.
  double start_spread = 0.2;

  /// Whether the seed changes its result (NSGA-II; sweeps with a spread).
  bool Seeded() const;
  nlohmann::json Json() const;
};

/// One case: a group (the varied settings), a method and a seed.
struct StudyCase {
  std::string id;        ///< folder name under cases/, e.g. link_length_m-0.05_payload_kg-0_nsga2_seed-1
  int group = 0;         ///< index into Study::groups
  int method = 0;        ///< index into Study::methods
  std::uint64_t seed = 0;  ///< 0 for unseeded methods
  /// The configuration text given to the parser (base config + overrides +
  /// dotted settings) and the arm overrides applied after parsing.
  std::string config_yaml;
  std::optional<double> link_length_m, link_mass_kg, payload_kg;
  SimulationConfig config;  ///< resolved and validated; tuning.seed = seed
  /// Everything that identifies the case (settings, method, seed, config
  /// text, budget): stored in cases/<id>/case.json; a resumed study refuses a
  /// case whose spec changed.
  nlohmann::json spec;
};

struct StudyGroup {
  std::string id;  ///< the settings part of the case ids ("base" when nothing varies)
  std::vector<std::pair<std::string, std::string>> settings;  ///< key, value text
};

struct Study {
  std::string name;
  std::string source;  ///< file name, for messages
  std::vector<std::string> varied_keys;
  std::vector<StudyGroup> groups;
  std::vector<StudyMethod> methods;
  std::vector<std::uint64_t> seeds;
  std::vector<StudyCase> cases;  ///< groups outer, then methods, then seeds
  /// The simulation budget of each method (NSGA-II: population x
  /// (generations + 1); sweeps: their budget; MPC: 1).
  std::vector<std::int64_t> method_budgets;
};

/// Parses a study; base_dir resolves a relative `config:`. Throws
/// std::invalid_argument naming the key (and its line) for anything invalid,
/// a case whose configuration does not validate, or two cases with one id.
Study ParseStudy(const std::string& yaml_text, const std::filesystem::path& base_dir, const std::string& source);
/// Reads and parses a study file.
Study LoadStudy(const std::filesystem::path& path);

/// A settings value as it appears in ids and tables: the YAML scalar text,
/// with characters outside [A-Za-z0-9._+-] replaced by '-'.
std::string IdSafe(const std::string& text);

/// The most cases one study may hold (groups x methods x seeds): a larger
/// grid is refused before it is expanded.
inline constexpr std::size_t kMaxStudyCases = 10000;

}  // namespace sera::toolbox
