#pragma once
// The pieces of the self-recoverable reset strategy (seed §4.5): the
// dangerous-action sets of failure prevention and the N-step history of
// multi-state recovery with its choice of recovery state.

#include <bit>
#include <span>
#include <vector>

#include "sera/models/discrete_environment.h"

namespace sera::learning {

using models::ActionMask;
using models::SafeStep;

// A_d(s) of eq. (4.4) for every state: the actions that have caused a
// failure, recorded when the failure reward arrives.
//
// Failure prevention (eq. (4.7)) chooses only among safe_actions(); the
// recovery priority θ(s) = |A_s(s)| of eq. (4.5) counts them.
//
//   learning::DangerousActions dangerous(maze.num_states());
//   if (r.failure) dangerous.Record(s, a);
//   ActionMask allowed = dangerous.safe_actions(s, maze.available_actions(s));  // (4.3)
class DangerousActions {
 public:
  explicit DangerousActions(int num_states)
      : dangerous_actions_(static_cast<std::size_t>(num_states), 0) {}

  void Record(int state, int action) {
    dangerous_actions_[static_cast<std::size_t>(state)] |= ActionMask{1} << action;
  }
  // A_d(s).
  ActionMask dangerous_actions(int state) const {
    return dangerous_actions_[static_cast<std::size_t>(state)];
  }
  bool is_dangerous(int state, int action) const {
    return (dangerous_actions(state) >> action & 1u) != 0;
  }
  // A_s(s) = {a in A(s) | a not in A_d(s)}, eq. (4.3); `available` is A(s).
  ActionMask safe_actions(int state, ActionMask available) const {
    return available & ~dangerous_actions(state);
  }
  // θ(s) = |A_s(s)|, eq. (4.5).
  int recovery_priority(int state, ActionMask available) const {
    return std::popcount(safe_actions(state, available));
  }
  // Number of recorded (state, action) pairs.
  int size() const;
  void Clear();

 private:
  std::vector<ActionMask> dangerous_actions_;
};

// The recorded N-step learning process S_N = {s_{t-N+1}, ..., s_t} of §4.5.1:
// the last N states of the current episode (the current one included), the
// safe steps connecting them and the action set A(s) observed in each.
//
// Use it inside a multi-state-recovery learner: Begin() at the start of an
// episode, Record() after every safe step, and on a failure pick the recovery
// state with ChooseRecoveryState(), go there with models::GoToRecordedState
// (steps(), index) and TruncateTo(index).
//
//   learning::RecoveryHistory history(3);       // N = 3
//   history.Begin(start, maze.available_actions(start));
//   history.Record({s, a, r.next_state}, maze.available_actions(r.next_state));
//   // history.size() == 2, history.state(1) == r.next_state
class RecoveryHistory {
 public:
  explicit RecoveryHistory(int recovery_limit);

  int recovery_limit() const { return recovery_limit_; }
  // Starts a new episode in `state`.
  void Begin(int state, ActionMask available);
  // Appends a safe step that starts in the current state; drops the oldest
  // state once more than N are held.
  void Record(const SafeStep& step, ActionMask next_available);
  // Number of states held, 1..N.
  int size() const { return count_ + 1; }
  // The i-th held state, oldest first; state(size() - 1) is the current one.
  int state(int i) const {
    return i == count_ ? current_ : steps_[static_cast<std::size_t>(head_ + i)].state;
  }
  // A(s) observed in state(i).
  ActionMask available(int i) const {
    return available_[static_cast<std::size_t>(head_ + i)];
  }
  // The safe steps between the held states, oldest first (size() - 1 of them).
  std::span<const SafeStep> steps() const {
    return {steps_.data() + head_, static_cast<std::size_t>(count_)};
  }
  // Forgets everything after state(index): the robot has gone back there.
  void TruncateTo(int index);

 private:
  int recovery_limit_;
  int head_ = 0;   // first live entry of steps_/available_
  int count_ = 0;  // live safe steps (size() - 1)
  int current_ = 0;
  // Contiguous windows into buffers of 2N, compacted when the end is reached.
  std::vector<SafeStep> steps_;
  std::vector<ActionMask> available_;  // available_[head_ + i] is A(state(i))
};

// Eq. (4.6): the index (into S_N, oldest first, the last being the current
// state s_t) of the recovery state S_r*: the highest recovery priority θ, and
// among equal priorities the state nearest to s_t, i.e. the fewest recorded
// steps back. `priorities` is not empty.
int ChooseRecoveryState(std::span<const int> priorities);

// The recovery priorities θ(s) of the states held in `history`, oldest first.
std::vector<int> RecoveryPriorities(const RecoveryHistory& history,
                                    const DangerousActions& dangerous);

}  // namespace sera::learning
