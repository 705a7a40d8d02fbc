#pragma once
// The methods `sera compare` runs on one scenario: a manual gain set, the
// NSGA-II knee (from a `sera tune` folder or a fresh run sized to the
// budget), the gradient tuners (NLopt, Ipopt) on the weighted sum of `sera
// tune`'s objectives with its hard goals as an L1 penalty, and MPC, each
// within one simulation budget. Every method is scored on the goals `sera
// tune` tunes (MakeTuningProblem): its soft-goal values, whether it meets
// every hard goal and which it misses by how much. Each yields the
// closed-loop result and what obtaining and flying the controller cost
// (simulations, counted as compare_budget.h says, and seconds). The seeded
// methods (nsga2, nlopt, ipopt) take CompareContext::seed.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sera/solvers/solver.h"
#include "sera/toolbox/config/simulation_config.h"
#include "sera/toolbox/jobs/tune_case.h"
#include "sera/tuning/closed_loop_simulator.h"

namespace sera::toolbox {

struct CompareContext {
  const SimulationConfig& config;
  std::string front_dir;  ///< a `sera tune` output folder, or empty
  int budget = 600;       ///< simulations per method, every flight counted (compare_budget.h)
  int threads = 0;
  bool progress = true;
  /// The seed of a seeded method's run (NSGA-II's, the gradient tuners'
  /// start); unset: tuning.seed. `sera compare --seeds K` runs seeds
  /// tuning.seed + 0 .. K - 1.
  std::optional<std::uint64_t> seed;
  /// The seed a run of a seeded method uses.
  std::uint64_t RunSeed() const { return seed.value_or(config.tuning.nsga2.seed); }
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
  /// The result scored on `sera tune`'s goals (its flight of every plant
  /// case; for the MPC its one flight, loop goals unscored).
  std::optional<ScoredGains> scored;
  /// The MPC: the goals on a PID's linearised loop (margins, poles) were not
  /// scored, so its "met" covers the flight's goals only.
  bool loop_goals_unscored = false;
  bool seeded = false;     ///< a seeded method (nsga2, nlopt, ipopt): `seed` applies
  std::uint64_t seed = 0;  ///< the seed it ran with (seeded methods)
  /// The objectives (sera tune's soft goals) of every point of its front
  /// that flies and meets every hard goal, one column per point: nsga2's
  /// final front (a fresh run, or a --front folder's pareto.csv), else the
  /// result itself when it meets them; for the hypervolume and `--fronts`.
  Eigen::MatrixXd front;
  /// nsga2 (a fresh run) only: its final front as NSGA-II returned it, every
  /// row, for nsga2_front.csv (the rows of `sera tune`'s pareto.csv).
  std::vector<solvers::Solution> final_front;
};

/// True for the methods whose runs depend on a seed: nsga2, nlopt, ipopt, and
/// mpc when mpc.tune (its weights tuned by NSGA-II).
bool IsSeededMethod(const std::string& name, const SimulationConfig& config);
/// Whether `sera compare --seeds K` runs the method K times in this context:
/// a seeded method, unless it is nsga2 taken from a --front folder.
bool RunsPerSeed(const std::string& name, const CompareContext& c);
/// The tuning problem every method is scored on: `sera tune`'s
/// (MakeTuningProblem), on the heap (it is not movable).
std::shared_ptr<const tuning::PidTuningProblem> CompareProblem(const SimulationConfig& config);
/// Flies `gains` on every plant case of the problem (trajectories kept) and
/// scores them: the table's flight is the first plant case's.
MethodOutcome FlyScoredGains(const std::string& name, const Eigen::VectorXd& gains, const CompareContext& c,
                             const tuning::PidTuningProblem& problem);

/// Throws std::invalid_argument naming the method and the allowed ones.
void ValidateMethodName(const std::string& name);
MethodOutcome RunMethod(const std::string& name, const CompareContext& context);

/// nlopt or ipopt: tune the weighted sum of `sera tune`'s two objectives
/// with its hard goals as an L1 penalty (tuning::WeightedSumTuningProblem)
/// within the budget, from manual set 4 with every gain scaled by
/// exp(0.2 u), u from the run's seed (GradientTunerStart), so that each
/// seed is an independent restart (compare_gradient.cc).
MethodOutcome RunGradientTuner(const std::string& name, const CompareContext& context);
/// The spread of the gradient tuners' starts around set 4 (the study's default start_spread).
inline constexpr double kGradientStartSpread = 0.2;
/// Manual set 4 with every gain g_i scaled by exp(spread u_i), u_i uniform
/// in [-1, 1) from RandomStream(seed, 0, 0), clipped to [lower, upper]; set
/// 4 itself for spread 0 or seed 0. The study's seeded sweeps start here too.
Eigen::VectorXd GradientTunerStart(int num_links, double spread, std::uint64_t seed, const Eigen::VectorXd& lower,
                                   const Eigen::VectorXd& upper);

/// `--fronts`: epsilon-constraint fronts of `sera tune`'s two objectives
/// (its hard goals as constraints) by NLopt (LN_COBYLA, which takes the
/// constraint G2 <= epsilon; BOBYQA refuses constraints) and Ipopt within the
/// budget, beside NSGA-II's front: the table's own nsga2 run when `nsga2` is
/// given (the same run, not a second one), else a run with the same settings
/// (the config's tuning section). Ipopt is not run when one solve's share of
/// the budget is below one central-difference gradient stencil (2n + 1
/// simulations): the JSON says so under "skipped" and the command warns.
/// Hypervolumes against one reference point (10 x the objectives of the
/// first of tuning.reference_gains that flies); writes nothing.
struct ComparedFronts {
  nlohmann::json json;  ///< compare.json's "fronts": each front's simulations, points, hypervolume
  std::vector<std::pair<std::string, Eigen::MatrixXd>> fronts;  ///< label, objectives per point, in json's order
  std::string plot_title;
};
ComparedFronts CompareFronts(const CompareContext& context, const MethodOutcome* nsga2);
/// fronts_plot.dat and fronts.png in `dir`; records json["plot"] (the file, or why it was skipped).
void WriteFrontsPlot(ComparedFronts& fronts, const std::filesystem::path& dir);

/// One line per front of CompareFronts' JSON: simulations, points,
/// hypervolume, or why it was skipped.
void PrintFrontsSummary(const nlohmann::json& fronts, std::ostream& out);

}  // namespace sera::toolbox
