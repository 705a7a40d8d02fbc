#pragma once
// Q-learning with the self-recoverable reset strategy, seed Algorithm 1:
// failure prevention (FP, eq. (4.7)) and multi-state recovery (MSR,
// eqs. (4.3)-(4.6)), each switchable, so that standard Q-learning, FP, MSR
// and SRR = FP + MSR are one class.

#include <string>
#include <vector>

#include "sera/learning/q_learning.h"
#include "sera/learning/recovery.h"
#include "sera/learning/random.h"
#include "sera/models/discrete_environment.h"

namespace sera::learning {

// Which parts of the self-recoverable reset strategy are on.
struct SrrOptions {
  bool failure_prevention = true;    // FP: never choose an action of A_d(s), eq. (4.7)
  bool multi_state_recovery = true;  // MSR: recover to S_r* instead of a manual reset
  int recovery_limit = 3;            // N: states kept for the recovery, >= 1

  static SrrOptions Standard() { return {false, false, 3}; }
  static SrrOptions FailurePrevention() { return {true, false, 3}; }
  static SrrOptions MultiStateRecovery(int n) { return {false, true, n}; }
  static SrrOptions SelfRecoverableReset(int n) { return {true, true, n}; }
};

// A strategy wrapping a QLearner: Algorithm 1 of the seed. It chooses the
// action (eq. (4.2), or (4.7) with FP), learns from each step (eq. (4.1)),
// records the dangerous actions A_d(s) of every failure (lines 5-7; MSR needs
// them for θ even without FP) and, with MSR, keeps the N-step history and
// chooses the recovery state S_r* (line 9). It never touches the environment;
// the run loop (learning/run_loop.h) executes the recovery through the
// environment's go-to capability.
//
// The "learner" concept the run loop expects is exactly this public
// interface (BeginEpisode, SelectAction, Learn, self_recovers,
// RecoveryTarget, history, Recovered, GreedyAction, StrictGreedyAction); a test can drive the
// loop with a scripted learner of the same shape.
//
//   learning::SelfRecoverableLearner srr(maze.num_states(), 4, QLearningParams::Maze(),
//                                        SrrOptions::SelfRecoverableReset(3));
//   learning::Rng rng(7);
//   learning::RunCounts counts;
//   maze.Reset();
//   learning::RunEpisode(maze, srr, /*max_steps=*/200, rng, counts);
class SelfRecoverableLearner {
 public:
  SelfRecoverableLearner(int num_states, int num_actions, const QLearningParams& params,
                         const SrrOptions& options);

  const SrrOptions& options() const { return options_; }
  const QLearner& q() const { return q_; }
  QLearner& mutable_q() { return q_; }
  const DangerousActions& dangerous() const { return dangerous_; }
  const RecoveryHistory& history() const { return history_; }

  void BeginEpisode(int state, ActionMask available) {
    if (options_.multi_state_recovery) history_.Begin(state, available);
  }

  // The actions the policy may choose from: A(s), or A_s(s) with FP.
  ActionMask Allowed(int state, ActionMask available) const {
    return options_.failure_prevention ? dangerous_.safe_actions(state, available) : available;
  }

  // Line 4: a <- π(s); -1 when no action is allowed (FP with A_s(s) empty).
  int SelectAction(int state, ActionMask available, Rng& rng) const {
    return q_.SelectAction(state, Allowed(state, available), rng);
  }

  // Lines 5-8 and 11-12: learn from one executed step.
  void Learn(int state, int action, const models::StepResult& result, ActionMask next_available) {
    if (result.failure) {
      dangerous_.Record(state, action);  // line 6; A_s(s) follows, line 7
      q_.Update(state, action, result.reward, result.next_state, next_available, true);
      return;
    }
    q_.Update(state, action, result.reward, result.next_state, next_available, result.terminal);
    // A wasted move (a maze's boundary when it is not a failure) changes
    // nothing and is not worth going back through.
    if (options_.multi_state_recovery && !result.terminal && result.next_state != state) {
      history_.Record({state, action, result.next_state}, next_available);
    }
  }

  bool self_recovers() const { return options_.multi_state_recovery; }

  // Line 9, eq. (4.6): index into history() of the recovery state S_r*.
  int RecoveryTarget() const;
  // The run loop has gone back to history().state(index).
  void Recovered(int index) { history_.TruncateTo(index); }

  // The learned policy (eq. (4.7)'s greedy branch with FP), lowest index on ties.
  int GreedyAction(int state, ActionMask available) const {
    return q_.GreedyAction(state, Allowed(state, available));
  }
  // The greedy action if the maximum is unique, else -1.
  int StrictGreedyAction(int state, ActionMask available) const {
    return q_.StrictGreedyAction(state, Allowed(state, available));
  }

 private:
  SrrOptions options_;
  QLearner q_;
  DangerousActions dangerous_;
  RecoveryHistory history_;
  mutable std::vector<int> priorities_;  // scratch for RecoveryTarget
};

}  // namespace sera::learning
