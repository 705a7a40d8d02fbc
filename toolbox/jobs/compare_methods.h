#pragma once
// The methods `sera compare` runs on one scenario: a manual gain set, the
// NSGA-II knee (from a `sera tune` folder or a fresh run sized to the
// budget), the gradient tuners (NLopt, Ipopt) on the weighted-sum problem,
// and MPC, each within one simulation budget. Each yields the closed-loop
// result and what obtaining and flying the controller cost (simulations,
// counted as compare_budget.h says, and seconds).

#include <filesystem>
#include <optional>
#include <ostream>
#include <string>

#include <nlohmann/json.hpp>

#include "sera/toolbox/config/simulation_config.h"
#include "sera/tuning/closed_loop_simulator.h"

namespace sera::toolbox {

struct CompareContext {
  const SimulationConfig& config;
  std::string front_dir;  ///< a `sera tune` output folder, or empty
  int budget = 600;       ///< simulations per method, every flight counted (compare_budget.h)
  int threads = 0;
  bool progress = true;
};

struct SolveTimes {
  double median = 0, p95 = 0, max = 0;  ///< ms
  double sample_time_ms = 0;            ///< the budget of one solve in real time
  int solves = 0;
  int over_sample_time = 0;             ///< solves slower than the sample time
};

struct MethodOutcome {
  std::string name;
  tuning::SimulationResult result;
  /// Every closed-loop simulation run for the method: reference flights for
  /// its scales, its tuner's evaluations, the flight of its result.
  std::int64_t simulations_spent = 0;
  double seconds_spent = 0.0;
  std::optional<SolveTimes> mpc_solve_ms;
  nlohmann::json details;  ///< gains or MPC weights, solver report
  /// nsga2 only: (G1, G2) of its final front, one column per point (from
  /// the fresh run, or the --front folder's pareto.csv), for `--fronts`.
  Eigen::MatrixXd front;
};

/// Throws std::invalid_argument naming the method and the allowed ones.
void ValidateMethodName(const std::string& name);
MethodOutcome RunMethod(const std::string& name, const CompareContext& context);

/// nlopt or ipopt: tune the weighted-sum problem from manual set 4 within the
/// budget (compare_gradient.cc).
MethodOutcome RunGradientTuner(const std::string& name, const CompareContext& context);

/// `--fronts`: epsilon-constraint fronts of NLopt (LN_COBYLA, which takes the
/// constraint G2 <= epsilon; BOBYQA refuses constraints) and Ipopt within the
/// budget, beside NSGA-II's front: the table's own nsga2 run when `nsga2` is
/// given (the same run, not a second one), else a run with the same settings
/// (the config's tuning section). Ipopt is not run when one solve's share of
/// the budget is below one central-difference gradient stencil (2n + 1
/// simulations): the JSON says so under "skipped" and the command warns.
/// Hypervolumes against one reference point (10 x set 4); writes nothing.
struct ComparedFronts {
  nlohmann::json json;  ///< compare.json's "fronts": each front's simulations, points, hypervolume
  std::vector<std::pair<std::string, Eigen::MatrixXd>> fronts;  ///< label, (G1, G2) per point, in json's order
  std::string plot_title;
};
ComparedFronts CompareFronts(const CompareContext& context, const MethodOutcome* nsga2);
/// fronts_plot.dat and fronts.png in `dir`; records json["plot"] (the file, or why it was skipped).
void WriteFrontsPlot(ComparedFronts& fronts, const std::filesystem::path& dir);

/// One line per front of CompareFronts' JSON: simulations, points,
/// hypervolume, or why it was skipped.
void PrintFrontsSummary(const nlohmann::json& fronts, std::ostream& out);

}  // namespace sera::toolbox
