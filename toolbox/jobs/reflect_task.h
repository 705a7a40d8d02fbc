#pragma once
// The payload task of seed ch. 2 (§2.4.1, L193-L197) as a learner the
// self-reflective strategy can drive: hover at p_r = [0, 0, 0.3] m while the
// arm moves an object of m kg from A = [-45, 45, 45]° to B = [0, 45, 45]°;
// the MDP controller (learning::LinearFittedQ) chooses, every decision epoch,
// an operational adjustment of the cascaded PID — the payload feed-forward
// level m̂ of the controller's nominal model — and the PID executes it
// (notes A8, §4.4). Failures: |φ| or |θ| > 60° (the simulator stops the
// flight) or r(s) < -10000 (the altitude floor, A10, or a deviation of
// about 1 m). A learning episode ends at its first failure; a greedy
// execution (the monitor, a TC check) flies the whole task unless it tilts
// beyond 60°, so that α reads the whole flight, and any failure on the way
// marks it crashed (TC = ∞). Task performance 100 / Σ_dof ITSE_dof (A23).
//
//   toolbox::ReflectTaskSettings s;                 // Table 2.2 task, set4 gains
//   toolbox::PayloadReflectionTask task(s, 0.1);    // designed for 0.1 kg
//   learning::Rng rng(1);
//   task.Pretrain(10000, rng);                      // the "designed beforehand" policy
//   task.SetPayload(0.25);                          // a new task
//   learning::ReflectionReport r = learning::SelfReflect(task, reflect_settings, rng);

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "sera/learning/linear_fitted_q.h"
#include "sera/learning/payload_task_reward.h"
#include "sera/learning/self_reflection.h"
#include "sera/tuning/closed_loop_simulator.h"
#include "sera/tuning/pid_gains.h"
#include "sera/tuning/scenario.h"

namespace sera::toolbox {

// How ΔE of (2.1), the "end-effector's position change", is read (A4).
enum class EndEffectorChange {
  // Effective progress toward p_er in the world frame:
  // max(0, |p_e(0) - p_er| - |p_e(T) - p_er|); 0.1848 m for a complete move.
  // "supposed to move effectively with at least a 0.01 m change" (L139).
  kProgress,
  // |p_e^body(T) - p_e^body(0)|, the arm's own travel in the body frame
  // (the notes' default); grows when the arm over-travels under a payload.
  kBodyTravel,
};

struct ReflectTaskSettings {
  std::string gains = "set4";      // built-in PID gain set of the execution layer
  // Explicit PID gains (PidGains::ToVector order) replacing `gains` when not
  // empty: the re-tuning learner flies its tuned gains through this task.
  Eigen::VectorXd gain_vector;
  EndEffectorChange end_effector_change = EndEffectorChange::kProgress;
  double duration_s = 15.0;        // task duration (A14), > 0
  // Samples per decision epoch, >= 0; 0: one decision for the whole task
  // (the level is held from the start to the end; docs/learning.md says why).
  int decision_period_samples = 0;
  // Payload feed-forward levels m̂ (kg), the actions: strictly increasing, >= 0.
  std::vector<double> levels = {0.0, 0.05, 0.10, 0.15, 0.20, 0.25, 0.30, 0.35, 0.40};
  // t_s of (2.7) is the time after which |p - p_r| and |p_e - p_er| both
  // stay within this band (m), > 0: the task-space reading of
  // "stabilization time" (A17; set4's joints keep a 1.5° limit cycle that a
  // joint band of 0.5° never admits, the end effector moves 3 mm with it).
  // Calibrated on 400 seeded survey flights (`--study tc-survey --seed 1`,
  // docs/learning.md): flights at the matched level keep up to 9 mm of
  // error after t_sr (set4's limit cycle), so a band below 1 cm never
  // admits the best policy; (1.5 cm, ramp 0.5) is the graded pair whose
  // TC <= TC_th agreed best with the task requirement (2 cm from t_sr on),
  // 99.3 % of the flights (97.8 % on seed 2, not used to choose).
  double position_band_m = 0.015;
  // The band's edge is graded over [band, band (1 + settle_ramp)] so that
  // t_s, and TC with it, is continuous in the flight (learning/
  // settling_time.h); 0 is the hard band. >= 0.
  double settle_ramp = 0.5;
  bool clear_replay_on_change = true;
  // With one decision per task, fly each action once per situation and
  // replay its transitions after that (the same flight: the plant is
  // deterministic). false flies every episode (tests compare the two).
  bool replay_single_decision_flights = true;  // a new situation's learning starts with an empty replay
  learning::PayloadRewardParameters reward;
  learning::LinearAviOptions avi;

  // The epoch length in samples for a task of `samples` samples (0 gives
  // samples + 1: the only decision is at the start).
  int DecisionPeriod(int samples) const {
    return decision_period_samples == 0 ? samples + 1 : decision_period_samples;
  }
  // Throws std::invalid_argument naming the option (--levels, --duration,
  // --decision-period, ...).
  void Validate() const;
};

// Time series of one greedy flight, for Figures 2.5-2.6.
struct FlightSeries {
  std::vector<double> t;       // s
  std::vector<double> eta1;    // link 1 angle (rad)
  std::vector<double> z;       // altitude (m)
  std::vector<double> level;   // payload feed-forward level in force (kg)
  // max(|p - p_r|, |p_e - p_er|) (m), the error t_s is measured on.
  std::vector<double> error;
};

// One transition a learning flight gave the AVI (LinearFittedQ::Observe's arguments).
struct ObservedTransition {
  std::vector<double> features;
  int action = 0;
  double reward = 0.0;
  std::vector<double> next_features;
  bool end = false;
};

// One decision of a greedy flight: the features at the decision epoch and
// the level the policy chose there.
struct GreedyDecision {
  std::vector<double> features;
  int action = 0;
};

class PayloadReflectionTask final : public learning::ReflectiveLearner {
 public:
  // Throws std::invalid_argument for invalid settings or payload.
  PayloadReflectionTask(const ReflectTaskSettings& settings, double payload_kg);
  ~PayloadReflectionTask() override;

  // The situation: the plant's true payload (kg, >= 0).
  void SetPayload(double payload_kg);
  double payload_kg() const { return payload_kg_; }

  // Learns the initial policy in the current situation: AVI episodes until
  // the value has converged or `max_episodes`. Returns the episodes run.
  long long Pretrain(long long max_episodes, learning::Rng& rng);

  // learning::ReflectiveLearner
  void BeginLearning() override;
  learning::EpisodeResult RunEpisode(learning::Rng& rng) override;
  learning::TaskExecution ExecuteGreedy() override;
  bool Converged() const override { return avi_.Converged(); }
  void ResetPolicy() override { avi_.Clear(); }
  void SavePolicy() override { saved_ = avi_.weights(); }
  void RestorePolicy() override { avi_.SetWeights(saved_); }

  // The greedy flight with its time series.
  learning::TaskExecution ExecuteGreedy(FlightSeries* series);
  // A flight that holds level index schedule[j] during decision epoch j
  // (the last entry for the rest of the flight), without learning: the
  // fixed feed-forward baselines and the TC survey. Throws
  // std::invalid_argument for an empty schedule or an index out of range.
  learning::TaskExecution ExecuteSchedule(const std::vector<int>& schedule, FlightSeries* series);
  const learning::LinearFittedQ& avi() const { return avi_; }
  const Eigen::MatrixXd& policy() const { return avi_.weights(); }
  void SetPolicy(const Eigen::MatrixXd& weights) { avi_.SetWeights(weights); }
  const ReflectTaskSettings& settings() const { return settings_; }
  // The termination parameters matching this task's references.
  learning::TerminationParameters Termination() const;

  // Greedy executions flown and reused (the same decisions as the last
  // greedy flight in this situation, so the same flight).
  long long greedy_flights() const { return greedy_flights_; }
  long long greedy_reuses() const { return greedy_reuses_; }
  // Learning episodes replayed: with one decision per task a learning flight
  // is a function of its one action, so each action is flown once per
  // situation and its transitions replayed after that (the same flight, the
  // same random draws).
  long long episode_reuses() const { return episode_reuses_; }

  struct Flight;  // the outcome of one flight (reflect_task.cc)

 private:
  struct GreedyCache {
    bool valid = false;
    std::vector<GreedyDecision> decisions;
    learning::TaskExecution execution;
  };

  Flight Fly(learning::Rng* explore, bool learn, FlightSeries* series,
             const std::vector<int>* schedule = nullptr);
  bool GreedyCacheHolds() const;

  ReflectTaskSettings settings_;
  double payload_kg_;
  tuning::Scenario scenario_;
  std::unique_ptr<tuning::ClosedLoopSimulator> simulator_;
  learning::LinearFittedQ avi_;
  Eigen::MatrixXd saved_;
  struct EpisodeMemo {
    bool valid = false;
    bool failed = false;
    std::vector<ObservedTransition> observed;
  };
  bool SingleDecision() const;
  void ReseekOptimistically();
  std::vector<double> InitialFeatures() const;

  GreedyCache greedy_cache_;  // the last greedy flight in the current situation
  std::vector<EpisodeMemo> episode_memo_;  // per action, single-decision learning flights in this situation
  long long greedy_flights_ = 0, greedy_reuses_ = 0, episode_reuses_ = 0;
};

// The task's flight: hover at p_r with Ω_r = 0, arm A -> B, starting at rest
// at p_r (A14), for `duration_s`.
tuning::Scenario TaskScenario(double duration_s);

// The PID gains a task flies: gain_vector when given, else the named set.
tuning::PidGains TaskGains(const ReflectTaskSettings& settings);

// Position and end-effector references of the task (m): p_r = [0, 0, 0.3],
// p_e at B over p_r (0.1707, 0, 0.1293).
Eigen::Vector3d TaskPositionReference();
Eigen::Vector3d TaskEndEffectorReference();

}  // namespace sera::toolbox
