#pragma once
// One tuning case as a library function: NSGA-II over the PID gains of a
// configuration (its plant or plants, scenario, goals and settings), the
// front re-flown and scored, and the run folder written: config.yaml (the
// resolved configuration), pareto.csv, summary.json and the plots. It never
// prints and never looks at a terminal; progress goes to the observers the
// caller makes. `sera tune`, the Python module and batch studies call it.
//
//   SimulationConfig config = LoadSimulationConfig("examples/configs/two_link_payload.yaml");
//   TuneCaseSettings settings;
//   settings.threads = 0;
//   TuneCaseResult r = TuneCase(config, settings, "runs/two-link");
//   if (r.knee >= 0) std::cout << r.front[r.knee].objectives.transpose();

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <future>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "sera/solvers/nsga2.h"
#include "sera/toolbox/config/simulation_config.h"
#include "sera/toolbox/jobs/nsga2_run.h"
#include "sera/toolbox/jobs/validate_front.h"
#include "sera/tuning/pid_tuning_problem.h"
#include "sera/tuning/scalarized_tuning_problem.h"

namespace sera::toolbox {

class GnuplotSession;

struct TuneCaseSettings {
  int threads = 0;  ///< OpenMP threads (0: all cores); results do not depend on it
  std::string checkpoint;  ///< write the NSGA-II state here after each generation; empty: none
  bool resume = false;     ///< continue from `checkpoint`
  bool overwrite = false;  ///< replace an existing `checkpoint` and write into a non-empty `out`
  /// The configuration file (its content enters the checkpoint's fingerprint); empty: embedded default.
  std::string config_path;
  /// Not owned; set to true to stop after the current generation.
  const std::atomic<bool>* stop_requested = nullptr;
  /// After tuning, count the front rows that meet every hard goal on every
  /// built-in held-out maneuver (HeldOutScenarios, CountRowsHoldingUp in
  /// validate_front.h; TuneCaseResult::held_out); off by default (it
  /// costs up to a few flights per row).
  bool validate_held_out = false;
  /// Called once the problem exists; returns observers (not owned, must
  /// outlive the call) that see every generation, e.g. a progress line.
  std::function<std::vector<solvers::Nsga2Observer*>(const tuning::PidTuningProblem&)> make_observers;
  /// When given, called once the output folder and checkpoint are claimed,
  /// before NSGA-II's flights (a command's "flights to fly" line); the
  /// reference and manual sets' few flights come before the claim.
  std::function<void()> started;
};

/// A gain set scored the way the tuner scores it.
struct ScoredGains {
  std::string name;
  Eigen::VectorXd gains;
  tuning::GoalEvaluation evaluation;  ///< every plant flown, goal values (worst case)
  Eigen::VectorXd objectives;         ///< the problem's f
  Eigen::VectorXd constraints;        ///< the problem's g
  double constraint_violation = 0.0;  ///< sum of positive g
  /// The linearised closed loop's largest spectral radius over the operating
  /// points and the first kStabilityCases flight cases (sera analyze's);
  /// unset where it cannot be linearised (actuator lag) or was not asked for.
  std::optional<double> spectral_radius;
  bool flies() const { return !evaluation.diverged; }
  /// Known to be unstable as linearised (>= 1): it may meet every goal on a
  /// short task and still diverge in a longer flight.
  bool linearly_unstable() const { return spectral_radius && *spectral_radius >= 1.0; }
  bool meets_hard_goals() const { return constraint_violation == 0.0; }
};

struct TuneCaseResult {
  /// The problem tuned (plants, scenario, goals, bounds), shared with whoever writes the result.
  std::shared_ptr<const tuning::PidTuningProblem> problem;
  solvers::Nsga2Options nsga2;  ///< the options NSGA-II ran with (warm start and reference included)
  int threads = 0;
  /// Wall time (s) of this session's parts beside the solver's: the
  /// reference and manual sets' flights before it; the front's rows scored
  /// (from the run's flights) and the knee flown with its trajectories, the
  /// held-out check and the linearised stability of the front after it
  /// (summary.json's wall_time_breakdown_s).
  double reference_flights_wall_time_s = 0.0;
  double front_flights_wall_time_s = 0.0;
  double held_out_wall_time_s = 0.0;
  double linear_stability_wall_time_s = 0.0;
  /// Thread-seconds the pool's threads waited during NSGA-II (their flights
  /// done while another thread's still flew; PidTuningProblem::pool_seconds_waiting).
  double nsga2_threads_waiting_s = 0.0;
  std::optional<int> resumed_from_generation;
  solvers::Summary summary;
  std::vector<ScoredGains> front;   ///< the final non-dominated set, as NSGA-II returns it
  std::vector<ScoredGains> manual;  ///< set4, set3, set2, set1
  /// The config's own gains (the warm start), scored like the rest; unset
  /// when they are one of the manual sets.
  std::optional<ScoredGains> config_gains;
  /// HardGoalMisses of each front row and each manual set (same order).
  std::vector<std::vector<std::string>> front_misses, manual_misses;
  std::vector<std::string> config_misses;
  /// IdealisedRotorWarning of A, B and the knee, where not empty.
  std::vector<std::string> warnings;
  /// When no front row meets every hard goal: BindingGoals of the front.
  std::vector<std::pair<std::string, int>> binding_goals;
  /// Front rows of A (least first objective), B (least second objective) and
  /// the knee, chosen among the rows that meet every hard goal, else among
  /// those that fly; -1 when no row flies.
  int point_a = -1, point_b = -1, knee = -1;
  bool chosen_among_feasible = false;
  /// 10 x the objectives of the first of tuning.reference_gains that flies;
  /// when none does, the fallback 10 x the component-wise largest objective
  /// of the final front's flying rows (then the per-generation history has
  /// no hypervolume); empty when no front row flies either.
  Eigen::VectorXd hypervolume_reference;
  std::string hypervolume_reference_source;
  std::string hypervolume_reference_rule;  ///< how the reference point was chosen, in words
  bool hypervolume_reference_is_fallback = false;
  /// The final front's flying rows against hypervolume_reference (0 when it is empty).
  double hypervolume = 0.0;
  std::int64_t diverged_evaluations = 0;
  std::filesystem::path out_dir;
  bool plotted = false;
  std::string plot_note;
  std::vector<std::string> objective_names;
  /// With TuneCaseSettings::validate_held_out: how many front rows meet
  /// every hard goal on every built-in held-out maneuver, and what the check
  /// flew to count them (CountRowsHoldingUp); empty when not validated.
  std::optional<HoldingUp> held_out;
  /// Front rows whose flights the run had not kept, flown again after it
  /// for their metrics: 0 unless resumed (its first population's rows).
  int front_rows_flown_again = 0;
  /// Not empty when a checkpoint write failed (the results were written all the same).
  std::string checkpoint_error;
};

/// The tuning overrides of `sera tune` (--population, --generations, --seed,
/// --objectives, --payloads, --initial-population), also sera.tune's keywords.
struct TuneOverrides {
  std::optional<int> population, generations;
  std::optional<std::uint64_t> seed;
  std::optional<std::string> objectives, payloads, initial_population;
};

/// Applies them to config.tuning: objectives replace the soft goals and keep
/// the config's hard goals. Errors name option_prefix + the option and its
/// range ("--population" on the command line, "population" from Python).
void ApplyTuneOverrides(SimulationConfig& config, const TuneOverrides& overrides, const std::string& option_prefix);

/// Runs the case and writes the folder `out` (empty: a new runs/tune-<timestamp>),
/// claimed (created, writable, locked) before the solve. Throws
/// std::invalid_argument for bad settings or configuration (naming the
/// field), std::runtime_error when NSGA-II fails. It is the four steps below.
TuneCaseResult TuneCase(const SimulationConfig& config, const TuneCaseSettings& settings, const std::string& out);

/// Step 1: checks the settings, makes the problem and scores the reference
/// gain sets (manual sets, the config's gains, the hypervolume reference).
TuneCaseResult PrepareTuneCase(const SimulationConfig& config, const TuneCaseSettings& settings);
/// The configuration's tuning problem (MakeTuningProblem) on the heap, the
/// one `sera tune` and `sera compare` score on.
std::shared_ptr<const tuning::PidTuningProblem> SharedTuningProblem(const SimulationConfig& config);
/// The NSGA-II options of a case: the tuning: section's, with `threads` and
/// the warm start (tuning.initial_population) resolved; what `sera tune` and
/// `sera compare` both run. Throws std::invalid_argument naming
/// --initial-population when it holds more gain sets than the population.
solvers::Nsga2Options TuneNsga2Options(const SimulationConfig& config, int threads);
/// Step 2: the NSGA-II run of the case (warm start, fingerprint, checkpoint,
/// folder `out` with prefix "tune"); constructing the Nsga2Run claims both.
Nsga2RunSpec TuneRunSpec(const SimulationConfig& config, const TuneCaseSettings& settings,
                         const TuneCaseResult& prepared, const std::string& out);
/// Step 3: runs NSGA-II, scores the front, picks A, B and the knee and
/// describes the rows; writes nothing but the run's checkpoint.
void ComputeTuneCase(const TuneCaseSettings& settings, Nsga2Run& run, TuneCaseResult& result);
/// The flight cases whose linearised loop ScoreLinearStability analyses.
inline constexpr int kStabilityCases = 8;
/// Sets every front row's spectral_radius (sera analyze's linearisation),
/// rows shared among `threads` (the values do not depend on it).
void ScoreLinearStability(TuneCaseResult& result, int threads);
/// Step 4: writes config.yaml, pareto.csv, summary.json and the plots into
/// result.out_dir; records in result whether the plots were drawn. With
/// plots from DrawTunePlotsInBackground, it waits for those instead of
/// drawing them.
void WriteTuneCase(const SimulationConfig& config, TuneCaseResult& result, std::future<void>* plots = nullptr);
/// The plots of a computed case (pareto.png, responses.png) drawn on another
/// thread: they need only what step 3 computed, so TuneCase draws them while
/// it flies the held-out check. The task reads the front and writes only
/// result.plotted and result.plot_note; `result` must outlive it, and
/// `gnuplot` (which draws them when given, else a gnuplot each) too.
std::future<void> DrawTunePlotsInBackground(TuneCaseResult& result, GnuplotSession* gnuplot = nullptr);

/// The warm-start individuals of a configuration's tuning.initial_population
/// (a gains CSV such as a pareto.csv, or a comma list of set names), as
/// columns; empty when none is given. Throws std::invalid_argument naming it.
Eigen::MatrixXd InitialPopulation(const SimulationConfig& config);

/// The scales of the scalarised tuners: those of the first of
/// tuning.reference_gains (the config's gains, set 4, ...) that flies the
/// problem, else the documented unit-scale fallback (tuning::ObjectiveScales).
tuning::ReferenceScales ScalarisationScales(const tuning::PidTuningProblem& problem, const SimulationConfig& config);

/// Scores an evaluation of gains.
ScoredGains Scored(const tuning::PidTuningProblem& problem, const std::string& name, const Eigen::VectorXd& gains,
                   tuning::GoalEvaluation evaluation);
/// Flies and scores one gain set on the problem.
ScoredGains ScoreGains(const tuning::PidTuningProblem& problem, const std::string& name, const Eigen::VectorXd& gains);

/// Worst-case metrics over the runs of an evaluation (largest overshoot,
/// settling time, deviations, tilt, G1, G2; an unmeasured value stays unset).
tuning::Metrics WorstMetrics(const std::vector<tuning::SimulationResult>& runs);
/// The hard goals a scored gain set misses, each in words with its measured
/// value and bound ("max_position_deviation 0.231 m > 0.1 m", on the plant
/// where it is worst), or how it diverged; empty when it meets them all.
std::vector<std::string> HardGoalMisses(const tuning::PidTuningProblem& problem, const ScoredGains& s);
/// HardGoalMisses' entry for one hard goal (an index into problem.goals()):
/// empty when it is met or the gain set diverged.
std::string HardGoalMiss(const tuning::PidTuningProblem& problem, const ScoredGains& s, int goal);
/// On an idealised plant (rotor limits off): "<label> demanded rotor forces
/// ... N, outside the band [0, f_max] N: ..." when the row's demand leaves
/// [0, f_max]; else empty.
std::string IdealisedRotorWarning(const tuning::PidTuningProblem& problem, const ScoredGains& s, const std::string& label);
/// The hard goals that flying rows miss, with how many rows miss each, most first.
std::vector<std::pair<std::string, int>> BindingGoals(const tuning::PidTuningProblem& problem,
                                                      const std::vector<ScoredGains>& rows);
/// The same joined by separator.
std::string HardGoalsMissed(const tuning::PidTuningProblem& problem, const ScoredGains& s, const std::string& separator);

/// The goals in pareto.csv's column order: objectives first, then hard goals.
std::vector<int> GoalColumnOrder(const tuning::PidTuningProblem& problem);
/// The pareto.csv header for a problem: gains, each goal's normalised value
/// (objectives first), then the raw measures, status and violation.
std::vector<std::string> ParetoColumns(const tuning::PidTuningProblem& problem);
/// One pareto.csv row (cells for ParetoColumns).
std::vector<std::string> ParetoRow(const tuning::PidTuningProblem& problem, const ScoredGains& s);

}  // namespace sera::toolbox
