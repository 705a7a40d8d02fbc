#pragma once
// `sera validate` as a library job: flies rows of a tuned front on held-out
// maneuvers (a built-in set by default, or a scenarios file) and scores every
// goal of the run on each, so a user sees which gains hold up beyond the
// maneuvers they were tuned on. Each held-out scenario is flown on every
// plant of the run (its tuning.plants) under the run's noise realisations,
// with held-out noise seeds (HeldOutNoiseSeed, never the tuning's), each goal
// the run's statistic over realisations and its worst over plants, as the
// tuning scores it. It never prints; `sera validate` and `sera tune` render it.
//
//   SimulationConfig config = LoadResolvedConfig("runs/tune-1/config.yaml");
//   FrontTable front = ReadFrontTable("runs/tune-1/pareto.csv");
//   ValidationResult v = ValidateFront(config, front.Gains(3), {0, 5}, HeldOutScenarios(config), 0);
//   WriteValidation(v, "runs/validate-1", &why);

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "sera/toolbox/config/simulation_config.h"
#include "sera/toolbox/io/front_table.h"

namespace sera::toolbox {

/// One front row on one held-out scenario.
struct ValidationCell {
  int row = 0;
  int scenario = 0;
  Eigen::VectorXd goal_values;  ///< every goal of the run, in its goal order (v <= 1: met)
  bool diverged = false;
  bool meets_hard_goals = false;
  bool within_rotor_limits = false;  ///< every demanded rotor force inside the airframe's band
};

struct ValidationResult {
  std::vector<int> rows;                    ///< front rows flown
  std::vector<std::string> scenario_names;  ///< held-out scenarios
  std::vector<std::string> goal_names;      ///< the run's goals (TuningGoal::Name)
  std::vector<bool> goal_hard;
  std::vector<ValidationCell> cells;        ///< row-major: rows x scenarios
  /// Rows that meet every hard goal on every held-out scenario.
  int rows_holding_up = 0;
  /// Front rows the run names ("knee", "A", "B"), shown beside their numbers
  /// in the picture; empty for none (NamedRows fills it).
  std::map<int, std::string> row_names;
  const ValidationCell& cell(int row_index, int scenario) const {
    return cells.at(static_cast<size_t>(row_index) * scenario_names.size() + scenario);
  }
};

/// The built-in held-out maneuvers (none of them in examples/configs/
/// maneuvers.yaml): a diagonal position step, a figure eight, a circle at
/// 0.4 rad/s with a 45 deg yaw reference, hover under a 0.3 N sideways push
/// from 5 s, the circle with a 0.05 kg pick-up at 5 s, and the circle
/// under sensor noise (5 mm, 0.2 deg, 0.02 m/s, 1 deg/s). Each over the
/// configuration's base scenario; the step and the push from hover last at
/// most 20 s, in whole samples of the base's sample time, without the base's
/// payload events after that. Every one passes Scenario::Validate wherever
/// the base does.
std::vector<tuning::Scenario> HeldOutScenarios(const SimulationConfig& config);

/// The noise seed of a validation: derived from the run's tuning.noise_seed
/// on a stream no tuning uses, so held-out realisations are new draws.
std::uint64_t HeldOutNoiseSeed(std::uint64_t noise_seed);

/// The rows `--rows` names in a front of `num_rows` rows: "all", or a comma
/// list of "knee", "A", "B" (from the run's summary.json) and row numbers K,
/// in the order given. Throws std::invalid_argument naming --rows (and the
/// row count) for an unknown entry, and for a row named twice.
std::vector<int> ValidationRows(const std::string& rows, int num_rows, const std::filesystem::path& run_dir);

/// The run's knee, A and B by front row (summary.json's front_row of each,
/// "A, knee" where two are one row); empty where the folder names none.
std::map<int, std::string> NamedRows(const std::filesystem::path& run_dir);

/// Flies gains.col(k) for every k in rows on every scenario (all at once,
/// results independent of `threads`; 0: all cores). Throws
/// std::invalid_argument for a bad scenario (naming it) or row.
ValidationResult ValidateFront(const SimulationConfig& config, const Eigen::MatrixXd& gains,
                               const std::vector<int>& rows, const std::vector<tuning::Scenario>& scenarios,
                               int threads);

/// ValidateFront's rows_holding_up for every column of gains, without
/// flying what cannot change it: the scenarios are flown one after another
/// in the order given, each by the columns that have met every hard goal on
/// those before (a column that misses one needs no other). So the
/// scenarios likeliest to be missed first cost the fewest flights; the
/// count is the same in any order and on any thread count. Throws as
/// ValidateFront does.
struct HoldingUp {
  int columns = 0;      ///< columns of gains given
  int scenarios = 0;    ///< scenarios given
  int rows = 0;         ///< columns meeting every hard goal on every scenario
  int pairs_flown = 0;  ///< (column, scenario) pairs flown, of columns x scenarios
  /// Flights ended once a hard goal was missed for certain
  /// (PidTuningProblem::MeetHardGoalsBatch): their rows' misses.
  int flights_ended_early = 0;
  /// Each scenario flown, in order, with the columns whose first miss it
  /// was (0 included; those after the last column dropped are not flown).
  std::vector<std::pair<std::string, int>> missed_first;
};
HoldingUp CountRowsHoldingUp(const SimulationConfig& config, const Eigen::MatrixXd& gains,
                             const std::vector<tuning::Scenario>& scenarios, int threads);

/// validation.csv (row, scenario, every goal's value, diverged,
/// meets_hard_goals, within_rotor_limits) and validation.png (rows against
/// scenarios, coloured by the worst hard goal) in out_dir; returns whether
/// the picture was drawn (why not in *why).
bool WriteValidation(const ValidationResult& result, const std::filesystem::path& out_dir, std::string* why);

}  // namespace sera::toolbox
