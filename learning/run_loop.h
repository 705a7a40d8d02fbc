#pragma once
// The run loop of the recovery experiments (seed §4.6.1): episodes of a
// learner against an environment, with the counting of steps, episodes,
// failures and resets, and the convergence criterion.
//
// Templated on the environment and learner types so that a concrete `final`
// environment (models::Maze) runs without virtual calls in the inner loop;
// models::DiscreteEnvironment works as the environment type too.

#include <algorithm>
#include <cstdint>

#include "sera/learning/random.h"
#include "sera/models/discrete_environment.h"

namespace sera::learning {

// How an episode ended.
enum class EpisodeEnd {
  kGoal,      // reached the goal
  kTerminal,  // reached another final state (a complete stack that is not the goal)
  kFailure,   // a failure the learner does not recover from: a manual reset
  kStuck,     // no allowed action and no recovery possible: a manual reset
  kTimeout,   // the step limit ran out: a manual reset
  kAborted,   // (reset-policy baseline) the forward policy was aborted
};

// Counts of one run (or, summed, of several).
//
// Counting follows §4.6.1: one reset for every failure that is not recovered
// and for every episode that misses the goal within the step limit (a
// timeout, or a learner that cannot move); the goal-to-start transition
// between episodes is not a reset, and neither is the return from a
// non-goal final state reached without failure (the stack is intact and its
// order known, like after the goal). Every environment step counts in
// total_steps, the recovery moves of MSR and the reset-policy's moves
// included.
struct RunCounts {
  std::int64_t resets = 0;
  std::int64_t failures = 0;
  std::int64_t recovered_failures = 0;  // failures MSR recovered from
  std::int64_t episodes = 0;
  std::int64_t total_steps = 0;
  std::int64_t recovery_steps = 0;  // steps spent going back to S_r*
  std::int64_t goals = 0;
  std::int64_t timeouts = 0;
  std::int64_t stuck = 0;
  std::int64_t dead_ends = 0;        // episodes ending in a non-goal final state
  std::int64_t aborts = 0;           // reset-policy: forward actions aborted
  std::int64_t reset_policy_steps = 0;
  bool converged = false;
  std::int64_t episodes_to_converge = -1;  // episodes when the criterion was met
  int greedy_path_length = -1;              // final greedy policy, start to goal; -1 if it fails
};

// Runs one episode of `learner` from the environment's current state until
// the goal, a final state, an unrecovered failure, or `max_steps` environment
// steps (recovery moves included). Adds to `counts` the steps, failures and
// recoveries; the caller counts the episode and the reset its end implies
// (see CountEpisodeEnd).
template <class Env, class Learner>
EpisodeEnd RunEpisode(Env& env, Learner& learner, int max_steps, Rng& rng, RunCounts& counts) {
  int s = env.state();
  learner.BeginEpisode(s, env.available_actions(s));
  int steps = 0;
  while (steps < max_steps) {
    const models::ActionMask available = env.available_actions(s);
    const int a = learner.SelectAction(s, available, rng);
    if (a < 0) {
      // No allowed action (FP has marked all of A(s) dangerous): only a
      // recovery to another recorded state can go on.
      if (!learner.self_recovers()) return EpisodeEnd::kStuck;
      const int target = learner.RecoveryTarget();
      const int back = models::GoToRecordedState(env, learner.history().steps(), target);
      if (back == 0) return EpisodeEnd::kStuck;
      learner.Recovered(target);
      steps += back;
      counts.total_steps += back;
      counts.recovery_steps += back;
      s = env.state();
      continue;
    }
    const models::StepResult r = env.Step(a);
    ++steps;
    ++counts.total_steps;
    learner.Learn(s, a, r, env.available_actions(r.next_state));
    if (r.failure) {
      ++counts.failures;
      if (!learner.self_recovers()) return EpisodeEnd::kFailure;
      ++counts.recovered_failures;
      // Algorithm 1 line 9: s <- S_r*, by replaying the reverse of the
      // recorded safe steps; every move is a step.
      const int target = learner.RecoveryTarget();
      const int back = models::GoToRecordedState(env, learner.history().steps(), target);
      learner.Recovered(target);
      steps += back;
      counts.total_steps += back;
      counts.recovery_steps += back;
      s = env.state();
      continue;
    }
    if (r.terminal) return r.goal ? EpisodeEnd::kGoal : EpisodeEnd::kTerminal;
    s = r.next_state;
  }
  return EpisodeEnd::kTimeout;
}

// Counts one finished episode and the manual reset its end implies.
inline void CountEpisodeEnd(EpisodeEnd end, RunCounts& counts) {
  ++counts.episodes;
  switch (end) {
    case EpisodeEnd::kGoal:
      ++counts.goals;
      break;
    case EpisodeEnd::kTerminal:
      ++counts.dead_ends;
      break;
    case EpisodeEnd::kFailure:
      ++counts.resets;
      break;
    case EpisodeEnd::kStuck:
      ++counts.stuck;
      ++counts.resets;
      break;
    case EpisodeEnd::kTimeout:
      ++counts.timeouts;
      ++counts.resets;
      break;
    case EpisodeEnd::kAborted:
      break;
  }
}

// Follows `policy` (anything with GreedyAction(state, available) and
// StrictGreedyAction(state, available)) from the start state with
// Simulate(), i.e. without touching the environment's state. Returns the
// number of steps to the goal, or -1 if the policy fails, stops, reaches a
// non-goal final state or needs more than `limit` steps. With `strict`, a
// tied maximum on the way also gives -1: the policy has not decided yet
// (an all-zero table must not pass for a learned one).
template <class Env, class Policy>
int GreedyPathLength(const Env& env, const Policy& policy, int limit, bool strict = false) {
  int s = env.start_state();
  for (int steps = 1; steps <= limit; ++steps) {
    const models::ActionMask available = env.available_actions(s);
    const int a = strict ? policy.StrictGreedyAction(s, available)
                         : policy.GreedyAction(s, available);
    if (a < 0) return -1;
    const models::StepResult r = env.Simulate(s, a);
    if (r.failure) return -1;
    if (r.terminal) return r.goal ? steps : -1;
    s = r.next_state;
  }
  return -1;
}

// The convergence criterion, applied identically to every method: the run has
// converged after the episode at whose end the greedy policy has reached the
// goal along a shortest path (length == shortest_path_length), with a unique
// maximum of Q in every state on the way, at the end of `window`
// consecutive episodes.
class ConvergenceCheck {
 public:
  ConvergenceCheck(int shortest_path_length, int window)
      : shortest_(shortest_path_length), window_(window) {}

  // Call after each episode; true once converged.
  template <class Env, class Policy>
  bool AfterEpisode(const Env& env, const Policy& policy) {
    if (GreedyPathLength(env, policy, shortest_, /*strict=*/true) == shortest_) {
      ++streak_;
    } else {
      streak_ = 0;
    }
    return streak_ >= window_;
  }
  int streak() const { return streak_; }

 private:
  int shortest_;
  int window_;
  int streak_ = 0;
};

}  // namespace sera::learning
