#pragma once
// The reset-policy baseline of seed Table 4.1: Eysenbach, Gu, Ibarz & Levine,
// "Leave no trace: learning to reset for safe and autonomous reinforcement
// learning", ICLR 2018, in a tabular form.

#include "sera/learning/q_learning.h"
#include "sera/learning/random.h"
#include "sera/learning/run_loop.h"
#include "sera/models/discrete_environment.h"

namespace sera::learning {

// Options of the reset-policy baseline.
struct ResetPolicyOptions {
  // Early abort threshold: a forward action a in s is aborted when
  // Q_reset(s, a) < q_min (Table 4.1 uses the seed's best, 0.4).
  double q_min = 0.4;
  // Q_reset before any update. Optimistic (1 = the reset reward) so that an
  // untried action is assumed reversible; with 0 every action would be
  // aborted before the reset policy has learned anything.
  double reset_initial_q = 1.0;
  // Reward of the reset task for arriving back at the start state (terminal
  // for the reset task); every other step of the reset task earns 0 and a
  // failure the environment's failure reward.
  double reset_reward = 1.0;
};

// Two tabular Q-functions learned together from every executed transition
// (Q-learning is off-policy): the forward one on the task's rewards, the
// reset one on "get back to the start". Before each forward action the
// reset Q-value is checked; below q_min the action is aborted and the reset
// policy (epsilon-greedy on Q_reset) takes over until the robot is back at
// the start. A failure still needs a manual reset, and so does a reset
// policy that does not get back within the step limit.
//
// Only environments whose own actions can bring the robot back to the start
// (mazes) suit it; block stacking has no "unstack" action.
//
//   learning::ResetPolicyLearner lnt(maze.num_states(), 4, maze.start_state(),
//                                    maze.failure_reward(), QLearningParams::Maze(), {});
//   learning::RunCounts counts;
//   maze.Reset();
//   learning::EpisodeEnd end = learning::RunResetPolicyEpisode(maze, lnt, 200, rng, counts);
class ResetPolicyLearner {
 public:
  ResetPolicyLearner(int num_states, int num_actions, int start_state, double failure_reward,
                     const QLearningParams& params, const ResetPolicyOptions& options);

  const QLearner& forward() const { return forward_; }
  const QLearner& reset() const { return reset_; }
  const ResetPolicyOptions& options() const { return options_; }
  int start_state() const { return start_state_; }

  int SelectForward(int state, models::ActionMask available, Rng& rng) const {
    return forward_.SelectAction(state, available, rng);
  }
  int SelectReset(int state, models::ActionMask available, Rng& rng) const {
    return reset_.SelectAction(state, available, rng);
  }
  // Early abort: Q_reset(s, a) < q_min.
  bool Aborts(int state, int action) const { return reset_.q(state, action) < options_.q_min; }

  // Both Q-functions learn from one executed transition.
  void Learn(int state, int action, const models::StepResult& result,
             models::ActionMask next_available) {
    forward_.Update(state, action, result.reward, result.next_state, next_available,
                    result.terminal || result.failure);
    if (result.failure) {
      reset_.Update(state, action, failure_reward_, result.next_state, next_available, true);
    } else if (result.next_state == start_state_) {
      reset_.Update(state, action, options_.reset_reward, result.next_state, next_available, true);
    } else {
      reset_.Update(state, action, 0.0, result.next_state, next_available, false);
    }
  }

  // The learned forward policy, lowest index on ties.
  int GreedyAction(int state, models::ActionMask available) const {
    return forward_.GreedyAction(state, available);
  }
  int StrictGreedyAction(int state, models::ActionMask available) const {
    return forward_.StrictGreedyAction(state, available);
  }

 private:
  ResetPolicyOptions options_;
  int start_state_;
  double failure_reward_;
  QLearner forward_;
  QLearner reset_;
};

// One forward episode of the reset-policy baseline, followed, when it was
// aborted or ran out of steps, by a reset phase of at most `max_steps` steps.
// Returns kGoal / kTerminal (forward episode done), kFailure (a failure in
// either phase: manual reset), kAborted (the reset policy brought the robot
// back: no manual reset) or kTimeout (the reset policy did not make it:
// manual reset). Counts steps, failures, aborts and reset-policy steps.
template <class Env>
EpisodeEnd RunResetPolicyEpisode(Env& env, ResetPolicyLearner& learner, int max_steps, Rng& rng,
                                 RunCounts& counts) {
  int s = env.state();
  for (int steps = 0; steps < max_steps; ++steps) {
    const models::ActionMask available = env.available_actions(s);
    const int a = learner.SelectForward(s, available, rng);
    if (learner.Aborts(s, a)) {
      ++counts.aborts;
      break;
    }
    const models::StepResult r = env.Step(a);
    ++counts.total_steps;
    learner.Learn(s, a, r, env.available_actions(r.next_state));
    if (r.failure) {
      ++counts.failures;
      return EpisodeEnd::kFailure;
    }
    if (r.terminal) return r.goal ? EpisodeEnd::kGoal : EpisodeEnd::kTerminal;
    s = r.next_state;
  }
  // Reset phase: the reset policy tries to bring the robot back to the start.
  for (int steps = 0; steps < max_steps; ++steps) {
    if (s == learner.start_state()) return EpisodeEnd::kAborted;
    const models::ActionMask available = env.available_actions(s);
    const int a = learner.SelectReset(s, available, rng);
    const models::StepResult r = env.Step(a);
    ++counts.total_steps;
    ++counts.reset_policy_steps;
    learner.Learn(s, a, r, env.available_actions(r.next_state));
    if (r.failure) {
      ++counts.failures;
      return EpisodeEnd::kFailure;
    }
    // Wandering into the goal ends the episode like a forward goal would.
    if (r.terminal) return EpisodeEnd::kAborted;
    s = r.next_state;
  }
  return s == learner.start_state() ? EpisodeEnd::kAborted : EpisodeEnd::kTimeout;
}

}  // namespace sera::learning
