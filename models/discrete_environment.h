#pragma once
// The discrete-environment interface that every tabular learner in
// `learning/` runs against (seed ch. 4, §4.4), and the "go to a recorded
// state" capability of §4.5.1.

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace sera::models {

// Bit a set means action a is available. Environments have at most
// kMaxActions actions.
using ActionMask = std::uint32_t;
inline constexpr int kMaxActions = 32;

// What one step did.
struct StepResult {
  int next_state = 0;     // state after the step (unchanged after a failure)
  double reward = 0.0;    // r(s, a)
  bool failure = false;   // the step broke a rule: r(s, a) = r(failure), eq. (4.4)
  bool terminal = false;  // the episode is over (the goal or another final state)
  bool goal = false;      // the terminal state is the task's goal
};

// One safe step recorded by a learner: from `state`, `action` led to
// `next_state` without a failure. The reverse of such steps is what the
// go-to capability replays.
struct SafeStep {
  int state = 0;
  int action = 0;
  int next_state = 0;
};

// A finite, episodic environment with integer states 0..num_states()-1 and
// actions 0..num_actions()-1: it steps one action and reports reward, failure
// and termination.
//
// Use it through the learners of `learning/`; they never reach inside an
// environment except through Step(), the availability mask and the explicit
// go-to capability StepBack()/GoToRecordedState(). Simulate() and
// ShortestPathLength() are ground truth for the experimenter (convergence
// checks, BFS references) and must not be called by a learner.
//
// A failure leaves the environment in the state it was in (the maze robot
// bumps into the wall and stays; the falling block is taken away by the
// failure detection), so that a recovery starts from a known state.
//
//   models::Maze maze = models::Maze::Parse(models::kMaze4Text, "maze4");
//   maze.Reset();
//   models::StepResult r = maze.Step(models::Maze::kEast);
//   if (r.failure) { /* recover or reset */ }
//   maze.StepBack({start, models::Maze::kEast, r.next_state});  // back to start
class DiscreteEnvironment {
 public:
  virtual ~DiscreteEnvironment() = default;

  virtual std::string name() const = 0;
  virtual int num_states() const = 0;
  virtual int num_actions() const = 0;
  virtual int start_state() const = 0;
  virtual int state() const = 0;
  // A(s): the actions that may be taken in `state`.
  virtual ActionMask available_actions(int state) const = 0;
  // r(failure) of eq. (4.4).
  virtual double failure_reward() const = 0;

  // Takes `action` (must be available) in the current state.
  virtual StepResult Step(int action) = 0;
  // Puts the environment back into the start state (a manual reset, or the
  // goal-to-start transition between episodes: the caller counts which).
  virtual void Reset() = 0;
  // Go-to capability, one step: undoes a recorded safe step. The environment
  // must be in step.next_state and step must be a safe step of this
  // environment; returns false (and does nothing) otherwise. Costs one
  // environment step, which the caller counts.
  virtual bool StepBack(const SafeStep& step) = 0;

  // Ground truth: what Step(action) would do from `state`, without changing
  // anything. For experimenters only (see the class comment).
  virtual StepResult Simulate(int state, int action) const = 0;

  virtual std::unique_ptr<DiscreteEnvironment> Clone() const = 0;

  // Human-readable names, for reports and error messages.
  virtual std::string StateLabel(int state) const;
  virtual std::string ActionLabel(int action) const;
};

// Reports a recorded step that the environment cannot undo (a broken
// invariant of the caller) as std::logic_error.
[[noreturn]] void ThrowCannotStepBack(int index, const SafeStep& step, int state);

// Goes back through `recorded` (the recorded safe steps in the order they
// were taken, the last one ending in the current state) by replaying the
// reverse of each, last first, until the environment is in
// recorded[target_index].state (target_index == recorded.size(): stay).
// Returns the number of steps used, recorded.size() - target_index. Throws
// std::logic_error if a recorded step does not match the environment.
// `Env` is DiscreteEnvironment or any class with its StepBack() and state().
template <class Env>
int GoToRecordedState(Env& env, std::span<const SafeStep> recorded, int target_index) {
  const int n = static_cast<int>(recorded.size());
  if (target_index < 0 || target_index > n) {
    ThrowCannotStepBack(target_index, SafeStep{-1, -1, -1}, env.state());
  }
  for (int i = n - 1; i >= target_index; --i) {
    const SafeStep& step = recorded[static_cast<std::size_t>(i)];
    if (!env.StepBack(step)) ThrowCannotStepBack(i, step, env.state());
  }
  return n - target_index;
}

// Length of a shortest failure-free path from the start state to a goal state
// by breadth-first search over Simulate(); -1 if no goal is reachable.
int ShortestPathLength(const DiscreteEnvironment& env);

// Shortest failure-free distance from the start to every state (-1 where
// unreachable), by breadth-first search.
std::vector<int> DistancesFromStart(const DiscreteEnvironment& env);

}  // namespace sera::models
