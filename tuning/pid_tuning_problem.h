#pragma once
// The multi-objective PID auto-tuning problem (5.25): the 3 (6 + n) gains
// [Kp, Ki, Kd] of x, y, z, phi, theta, psi, eta_1..eta_n within LB <= K <= UB.
// Its objectives are the soft tuning goals (tuning/tuning_goals.h; by default
// the seed's G1 and G2, optionally link 1's overshoot), its constraints
// divergence first and then one per hard goal, g = v - 1 <= 0.
//
// Each evaluation flies every plant case (one by default; several for
// robust tuning: payloads, link masses, what the controller's model knows,
// and maneuvers: a case is a plant flown on one scenario) and each goal
// takes its worst (largest) value over them. With noise realisations
// (options.noise_realisations = N > 1) the cases come in blocks of N
// consecutive ones, the same plant and scenario under N seeded noise and
// gust realisations; each goal is first reduced to options.noise_statistic
// over its block (mean, p90 or max), then to the worst over the blocks. A
// realisation that diverges makes the evaluation diverged (no statistic
// forgives a crash).
//
// A diverged simulation is not an error. Its constraint g_0 is
// kDivergedViolation (1 + fraction of the run not completed), above any sum
// of hard-goal violations (each capped at kGoalViolationCap), so NSGA-II's
// constraint domination ranks every flying gain set first and earlier
// divergence worse; its objectives are kDivergedObjective (1 + fraction), so a
// diverged run never holds the best score of anything, even with no samples.
//
//   PidTuningProblem problem(simulator, nominal_model, controller_options, {});
//   Summary summary = solvers::Nsga2(options).Solve(problem);
//   SimulationResult knee = problem.Simulate(summary.solutions[k].x);

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "sera/models/aerial_manipulator_parameters.h"
#include "sera/solvers/problem.h"
#include "sera/tuning/cascaded_pid_controller.h"
#include "sera/tuning/closed_loop_analysis.h"
#include "sera/tuning/closed_loop_simulator.h"
#include "sera/tuning/lane_flights.h"
#include "sera/tuning/tuning_goals.h"

namespace sera::tuning {

enum class TuningObjective { kG1, kG2, kOvershootLink1 };
/// "g1", "g2", "overshoot1_deg".
const char* ObjectiveColumn(TuningObjective objective);
/// "g1,g2" or "g1,g2,overshoot1"; throws std::invalid_argument otherwise.
std::vector<TuningObjective> ParseObjectives(const std::string& text);

inline constexpr double kDivergedViolation = 1e6;
inline constexpr double kGoalViolationCap = 1e3;
inline constexpr double kDivergedObjective = 1e12;

/// How a goal is reduced over the noise realisations of one (plant, scenario).
enum class NoiseStatistic { kMean, kP90, kMax };
/// "mean", "p90", "max".
const char* ToString(NoiseStatistic statistic);
/// Throws std::invalid_argument naming `field` otherwise.
NoiseStatistic ParseNoiseStatistic(const std::string& name, const std::string& field);
/// The statistic of values (not empty): the mean; p90, the nearest-rank 90th
/// percentile (the ceil(0.9 N)-th smallest, so the largest for N < 10); the largest.
double ApplyNoiseStatistic(NoiseStatistic statistic, std::vector<double> values);
/// The most noise realisations one tuning flies per (plant, scenario).
inline constexpr int kMaxNoiseRealisations = 100;

struct PidTuningOptions {
  /// The seed's objectives, used when `goals` is empty.
  std::vector<TuningObjective> objectives = {TuningObjective::kG1, TuningObjective::kG2};
  /// Tuning goals; when not empty they replace `objectives`: the soft ones
  /// are the objectives (in this order), the hard ones the constraints.
  std::vector<TuningGoal> goals;
  /// Bryson tolerances of tracking and smoothness; empty: NormalisationScales::Default
  /// of the first plant.
  NormalisationScales scales;
  /// Per-gain bounds in PidGains::GainNames order; empty: Table 5.2's [0, 50].
  Eigen::VectorXd lower_bounds;
  Eigen::VectorXd upper_bounds;
  /// N in 1..kMaxNoiseRealisations: the plant cases come in blocks of N
  /// realisations (their count a multiple of N); 1: every case its own.
  int noise_realisations = 1;
  NoiseStatistic noise_statistic = NoiseStatistic::kMean;
};

/// One plant the gains must fly: the simulated plant and the model the
/// controller computes its torques with (they differ by whatever the
/// controller does not know, e.g. a payload).
struct PlantCase {
  std::string name;
  ClosedLoopSimulator simulator;
  models::AerialManipulatorParameters nominal_model;
};

/// One gain set evaluated on every plant case.
struct GoalEvaluation {
  std::vector<SimulationResult> runs;  ///< per plant case
  /// Per goal (options' goal order), the worst normalised value over the
  /// plants; meaningful only when !diverged.
  Eigen::VectorXd goal_values;
  bool diverged = false;
  /// Largest fraction not completed over the plants (0 when none diverged).
  double fraction_not_completed = 0.0;
  int worst_plant = 0;  ///< the plant that diverged earliest, else plant 0
};

class PidTuningProblem final : public solvers::Problem {
 public:
  /// Throws std::invalid_argument for bounds of the wrong size or with
  /// lower > upper or a negative lower bound, invalid goals or scales.
  PidTuningProblem(ClosedLoopSimulator simulator, models::AerialManipulatorParameters nominal_model,
                   CascadedPidOptions controller_options, PidTuningOptions options);
  /// Robust tuning over plant cases (>= 1, the same number of links).
  PidTuningProblem(std::vector<PlantCase> plants, CascadedPidOptions controller_options, PidTuningOptions options);

  std::string Name() const override { return "pid_tuning"; }
  int NumObjectives() const override { return static_cast<int>(soft_.size()); }
  int NumInequalityConstraints() const override { return 1 + static_cast<int>(hard_.size()); }
  Eigen::VectorXd LowerBounds() const override { return lower_; }
  Eigen::VectorXd UpperBounds() const override { return upper_; }
  bool Evaluate(solvers::ConstVectorRef x, solvers::VectorRef f, solvers::VectorRef g) const override;
  /// Flies every (gain set, plant) pair in one parallel loop; results do
  /// not depend on num_threads.
  void EvaluateBatch(const Eigen::MatrixXd& x, int num_threads, Eigen::MatrixXd* f, Eigen::MatrixXd* g,
                     std::vector<std::uint8_t>* ok) const override;
  /// The same, handing back each column's evaluation (without trajectories)
  /// in *evaluations, so that a caller need not fly it again for its metrics.
  void EvaluateBatch(const Eigen::MatrixXd& x, int num_threads, Eigen::MatrixXd* f, Eigen::MatrixXd* g,
                     std::vector<std::uint8_t>* ok, std::vector<GoalEvaluation>* evaluations) const;

  /// The simulation of plant case `plant` behind one evaluation (for reports).
  SimulationResult Simulate(const Eigen::VectorXd& gains, int plant = 0) const;
  /// The same, optionally without recording the trajectory (metrics only).
  SimulationResult Simulate(const Eigen::VectorXd& gains, int plant, bool record_trajectory) const;
  /// Every plant flown and every goal scored (serially).
  GoalEvaluation EvaluateGoals(const Eigen::VectorXd& gains) const;
  /// EvaluateGoals for every column of x, all (gain set, plant) pairs in one
  /// parallel loop; results do not depend on num_threads. Without
  /// keep_trajectories the runs keep their metrics only.
  std::vector<GoalEvaluation> EvaluateGoalsBatch(const Eigen::MatrixXd& x, int num_threads,
                                                 bool keep_trajectories) const;
  /// problems[i]->EvaluateGoalsBatch(x, num_threads, false) for every i, the
  /// same values, flown by one team of threads: a thread whose share of one
  /// problem's flights is handed out goes on to the next problem's, so no
  /// thread waits at each problem's end (sera validate's scenarios).
  static std::vector<std::vector<GoalEvaluation>> EvaluateGoalsOfEach(
      const std::vector<const PidTuningProblem*>& problems, const Eigen::MatrixXd& x, int num_threads);
  /// Whether each column of x meets every hard goal on every plant case
  /// (MeetsHardGoals of its EvaluateGoalsBatch evaluation, the same verdict
  /// for any thread and lane count), and how many of the flights ended early.
  /// Where each flight's miss is the column's (one realisation per case,
  /// or the max statistic), a flight in lanes ends at the first slice end
  /// at which a hard goal is missed for certain (MissedForCertain): its
  /// column misses whatever the rest of the flight would do.
  struct HardGoalVerdicts {
    std::vector<bool> meets;
    int flights_ended_early = 0;
  };
  HardGoalVerdicts MeetHardGoalsBatch(const Eigen::MatrixXd& x, int num_threads) const;
  /// Not diverged (no flight short of its end) and every hard goal at most 1.
  bool MeetsHardGoals(const GoalEvaluation& e) const;
  /// Flies every (gain set, plant) pair in one parallel loop, result
  /// [k * num_plants() + p]; in SIMD lanes (LaneFlights) where the plants
  /// support it and lanes() > 0, else one at a time, with the same results.
  std::vector<SimulationResult> SimulateBatch(const Eigen::MatrixXd& x, int num_threads,
                                              bool keep_trajectories) const;
  /// Lanes per batch flight: the first plant's simulation.lanes, where -1 is
  /// LaneFlights::DefaultLanes(); 0 flies one at a time (the cross-check;
  /// the results are the same).
  int lanes() const { return lanes_; }
  /// 0..64: the user's count (LanesPerThread never grows it); -1: the
  /// default again. Throws std::invalid_argument otherwise.
  void set_lanes(int lanes);
  /// The lanes each thread flies a pool of `flights` in: lanes(), or fewer
  /// (whole SIMD batches, at least one) when the pool is too small to give
  /// every thread lanes() flights. With the default count, a share of at
  /// least kFlightsPerLaneToGrow flights per lane of one batch more flies in
  /// that many: a tick's fixed work is then spread over more lanes, and
  /// the share is large enough that the longer tail costs less.
  int LanesPerThread(int flights, int threads) const;
  /// Measured with the default tune (AVX-512, 16 lanes against 24): 30
  /// flights a thread ran 1-2 % slower in 24 lanes, 45 alike, 60 1-2 %
  /// faster, 120 (several maneuvers) 0-4 % (docs/speed.md, eighth round).
  static constexpr int kFlightsPerLaneToGrow = 2;
  /// Combines per-plant runs into goal values (worst case; with noise
  /// realisations and whole blocks of them, the statistic per block first)
  /// and divergence; loop goals (margins, poles) stay 0 there:
  /// ScoreLoopGoals scores them.
  GoalEvaluation Combine(std::vector<SimulationResult> runs) const;
  /// Scores the loop goals of `gains` on each plant's linearised loop (the
  /// worst over plants) into e->goal_values; nothing when the evaluation
  /// diverged or there are no loop goals.
  void ScoreLoopGoals(const Eigen::VectorXd& gains, GoalEvaluation* e) const;
  /// The loop goals' values of `gains` alone, per analyser in order (one per
  /// plant case, noise realisations of a case sharing one)
  /// (values per goal, the others 0); nullopt where an analysis failed (the
  /// loop goals are then unmeasured). A function of the gains, not of any
  /// flight: ScoreLoopGoals is ApplyLoopScores(LoopScores(gains)), and
  /// EvaluateGoalsBatch's threads form it while the flights still fly.
  using LoopScoreList = std::optional<std::vector<Eigen::VectorXd>>;
  LoopScoreList LoopScores(const Eigen::VectorXd& gains) const;
  /// Folds them into e->goal_values as ScoreLoopGoals does (nothing where
  /// e diverged or there are no loop goals).
  void ApplyLoopScores(const LoopScoreList& scores, GoalEvaluation* e) const;
  /// Whether any goal is a loop goal.
  bool HasLoopGoals() const { return !analysers_.empty(); }
  /// The plant cases whose linearised loops may differ, in order: every
  /// case but the noise realisations of an earlier one (copies of its
  /// simulator under other seeds with the same controller model), whose
  /// loop is that one's.
  std::vector<int> DistinctLoopCases() const;
  /// The linearised loop of plant case `plant` (sera analyze's); throws
  /// std::invalid_argument where it cannot be linearised (actuator lag).
  ClosedLoopAnalyser MakeAnalyser(int plant) const;
  /// A loop goal's miss in words (empty when met), on the first plant that misses it.
  std::string DescribeLoopGoalMiss(const Eigen::VectorXd& gains, int goal) const;
  /// Objectives (soft goals) and constraints of an evaluation.
  void Score(const GoalEvaluation& e, solvers::VectorRef f, solvers::VectorRef g) const;
  /// Objectives of one finished simulation of plant 0, in objective order
  /// (kDivergedObjective (1 + fraction) each when it diverged).
  Eigen::VectorXd Objectives(const SimulationResult& result) const;

  const PidTuningOptions& options() const { return options_; }
  /// Every goal in the order given; objective i is goals()[objective_goals()[i]],
  /// constraint 1 + j is goals()[constraint_goals()[j]].
  const std::vector<TuningGoal>& goals() const { return goals_; }
  const std::vector<int>& objective_goals() const { return soft_; }
  const std::vector<int>& constraint_goals() const { return hard_; }
  const GoalContext& goal_context() const { return context_; }
  int num_plants() const { return static_cast<int>(plants_.size()); }
  const PlantCase& plant(int i) const { return plants_.at(i); }
  /// Evaluations whose simulation diverged on some plant since construction (thread-safe).
  std::int64_t diverged_evaluations() const { return diverged_.load(); }
  /// Gain sets whose loop goals a thread formed while their flights still
  /// flew (EvaluateGoalsBatch, 2 threads or more), so far: a statistic of
  /// the schedule; no value depends on it.
  std::int64_t loop_scores_formed_ahead() const { return loop_scores_ahead_.load(); }
  /// Thread-seconds that threads of the pool spent waiting, so far: their
  /// flights done and no gain set left to score or whose loop goals to form,
  /// yielding or napping while other threads' lanes still flew (a statistic
  /// of the schedule, summed over threads; in a team of problems, counted on
  /// the first). Not in it: a wait for loop goals another thread is forming,
  /// and the threads' join at the batch's end.
  double pool_seconds_waiting() const { return 1e-9 * static_cast<double>(pool_waiting_ns_.load()); }
  const ClosedLoopSimulator& simulator() const { return plants_.front().simulator; }
  const CascadedPidOptions& controller_options() const { return controller_options_; }

 private:
  void Initialise();
  void MakeLoopAnalysers();
  // Whether plant case p flies in lanes (lanes() > 0 and LaneFlights supports it).
  bool FliesInLanes(int plant) const;
  // Whether every plant case does (then a batch flies as one pool).
  bool AllFlyInLanes() const;
  // SimulateBatch in SIMD lanes: every thread's lanes fed from one pool per plant.
  void SimulatePool(const Eigen::MatrixXd& x, int threads, bool keep_trajectories, const std::vector<int>& cases,
                    std::vector<SimulationResult>* runs) const;
  // One share of a team's pools: `problem`'s cases at the gain sets x,
  // flight k of case c into (*flown)[c][k], done(k) after it (from the
  // thread that flew it).
  struct PoolShare {
    const PidTuningProblem* problem;
    const Eigen::MatrixXd* x;
    std::vector<int> cases;
    std::vector<std::vector<SimulationResult>>* flown;
    std::function<void(int)> done;
    LaneFlights::EndsEarly ends_early = nullptr;
  };
  // Every thread flies its part of each share's pools, in `lanes` lanes,
  // share after share, then runs then(flying), flying the count of threads
  // still flying; the first exception is rethrown once every thread has ended.
  static void FlySharesOnThreads(const std::vector<PoolShare>& shares, int threads, int lanes, bool keep_trajectories,
                                 const std::function<void(const std::atomic<int>&)>& then);
  // EvaluateGoalsBatch of each problem, where every plant flies in lanes, as
  // one team: each thread flies its part of the pools, then combines and
  // scores (loop goals too) the gain sets whose flights are all done, and
  // forms the loop goals of those still flying, so that a thread whose lanes
  // empty first works while the others end their flights.
  // verdicts_only: each flight ends as soon as its verdict is known
  // (EndsAtCertainMiss; the evaluations then serve MeetsHardGoals alone).
  static std::vector<std::vector<GoalEvaluation>> EvaluateGoalsInOnePool(
      const std::vector<const PidTuningProblem*>& problems, const Eigen::MatrixXd& x, int threads,
      bool keep_trajectories, bool verdicts_only = false);
  // True at a flight's sample where a hard goal is missed for certain; null
  // where one flight's miss need not be its column's (the mean or p90 of
  // several realisations) or no goal is hard.
  LaneFlights::EndsEarly EndsAtCertainMiss() const;
  // The controller of one evaluation on plant case `plant`.
  std::unique_ptr<CascadedPidController> MakeController(const Eigen::VectorXd& gains, int plant) const;

  std::vector<PlantCase> plants_;
  // Per plant: its nominal model, built once and shared by every controller
  // made for it (MakeController).
  std::vector<std::shared_ptr<const models::FixedLinkDynamics>> nominal_dynamics_;
  // When a goal is a loop goal: one analyser per plant case but for noise
  // realisations, which share their case's (MakeLoopAnalysers); the plant
  // each was made for.
  std::vector<ClosedLoopAnalyser> analysers_;
  std::vector<int> analysed_plants_;
  CascadedPidOptions controller_options_;
  PidTuningOptions options_;
  std::vector<TuningGoal> goals_;
  std::vector<int> soft_, hard_;  ///< indices into goals_
  GoalContext context_;
  Eigen::VectorXd lower_, upper_;
  int lanes_;
  bool lanes_chosen_ = false;  // by the config or set_lanes, not the default
  mutable std::atomic<std::int64_t> diverged_{0};
  mutable std::atomic<std::int64_t> loop_scores_ahead_{0};
  mutable std::atomic<std::int64_t> pool_waiting_ns_{0};
};

}  // namespace sera::tuning
