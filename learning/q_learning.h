#pragma once
// Tabular epsilon-greedy Q-learning, seed eqs. (4.1)-(4.2).

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "sera/learning/random.h"
#include "sera/models/discrete_environment.h"

namespace sera::learning {

using models::ActionMask;

// Learning rate, discount and exploration of Q-learning.
struct QLearningParams {
  double alpha = 0.5;      // learning rate α of eq. (4.1), in (0, 1]
  double gamma = 0.9;      // discount γ, in [0, 1]
  double epsilon = 0.1;    // exploration rate ε of eq. (4.2), in [0, 1]
  double initial_q = 0.0;  // Q(s, a) before any update

  // Seed §4.6.1: mazes ε 0.1, γ 0.9, α 0.5; block stacking ε 0.1, γ 0.9, α 0.2.
  static QLearningParams Maze() { return {0.5, 0.9, 0.1, 0.0}; }
  static QLearningParams Blocks() { return {0.2, 0.9, 0.1, 0.0}; }

  // False with "alpha: expected (0, 1], got 2" style reasons.
  bool IsValid(std::string* why) const;
};

// A Q-table with epsilon-greedy action selection over an action mask.
//
// The mask is A(s) for plain Q-learning (eq. (4.2)) and A(s) \ A_d(s) for
// failure prevention (eq. (4.7)); the update is eq. (4.1) with the maximum
// over the actions available in the next state. Greedy ties are broken at
// random while learning (GreedyActionRandomTies) and by the lowest index when
// the learned policy is read out (GreedyAction), so that evaluation is
// deterministic.
//
//   learning::QLearner q(maze.num_states(), 4, learning::QLearningParams::Maze());
//   learning::Rng rng(1);
//   int a = q.SelectAction(s, maze.available_actions(s), rng);
//   models::StepResult r = maze.Step(a);
//   q.Update(s, a, r.reward, r.next_state, maze.available_actions(r.next_state),
//            r.terminal || r.failure);
class QLearner {
 public:
  QLearner(int num_states, int num_actions, const QLearningParams& params);

  int num_states() const { return num_states_; }
  int num_actions() const { return num_actions_; }
  const QLearningParams& params() const { return params_; }
  double q(int state, int action) const { return q_[Index(state, action)]; }
  void set_q(int state, int action, double value) { q_[Index(state, action)] = value; }
  // All values back to params().initial_q.
  void Clear();

  // Epsilon-greedy choice among `allowed`, eq. (4.2)/(4.7); -1 if `allowed`
  // is empty.
  int SelectAction(int state, ActionMask allowed, Rng& rng) const {
    if (allowed == 0) return -1;
    if (rng() < epsilon_threshold_) return RandomAction(allowed, rng);
    return GreedyActionRandomTies(state, allowed, rng);
  }

  // argmax_a Q(state, a) over `allowed`, lowest index on ties; -1 if empty.
  int GreedyAction(int state, ActionMask allowed) const {
    const double* row = &q_[Index(state, 0)];
    int best = -1;
    double best_value = -std::numeric_limits<double>::infinity();
    for (ActionMask m = allowed; m != 0; m &= m - 1) {
      const int a = std::countr_zero(m);
      if (best < 0 || row[a] > best_value) {
        best = a;
        best_value = row[a];
      }
    }
    return best;
  }

  // The argmax over `allowed` if it is unique (strictly larger than every
  // other allowed action's value); -1 if `allowed` is empty or the maximum
  // is tied. Used to ask whether the learned policy has decided.
  int StrictGreedyAction(int state, ActionMask allowed) const {
    const double* row = &q_[Index(state, 0)];
    int best = -1;
    bool tied = false;
    double best_value = -std::numeric_limits<double>::infinity();
    for (ActionMask m = allowed; m != 0; m &= m - 1) {
      const int a = std::countr_zero(m);
      if (best < 0 || row[a] > best_value) {
        best = a;
        best_value = row[a];
        tied = false;
      } else if (row[a] == best_value) {
        tied = true;
      }
    }
    return tied ? -1 : best;
  }

  // argmax over `allowed` with ties broken uniformly at random; -1 if empty.
  int GreedyActionRandomTies(int state, ActionMask allowed, Rng& rng) const {
    const double* row = &q_[Index(state, 0)];
    int best = -1;
    int ties = 0;
    double best_value = -std::numeric_limits<double>::infinity();
    for (ActionMask m = allowed; m != 0; m &= m - 1) {
      const int a = std::countr_zero(m);
      const double v = row[a];
      if (best < 0 || v > best_value) {
        best = a;
        best_value = v;
        ties = 1;
      } else if (v == best_value) {
        // Reservoir sampling over the tied actions.
        if (rng.UniformInt(++ties) == 0) best = a;
      }
    }
    return best;
  }

  // Uniformly random action of `allowed` (not empty).
  static int RandomAction(ActionMask allowed, Rng& rng) {
    int k = rng.UniformInt(std::popcount(allowed));
    ActionMask m = allowed;
    while (k-- > 0) m &= m - 1;
    return std::countr_zero(m);
  }

  // max_a Q(state, a) over `allowed`; 0 if `allowed` is empty.
  double MaxQ(int state, ActionMask allowed) const {
    if (allowed == 0) return 0.0;
    const double* row = &q_[Index(state, 0)];
    double best = -std::numeric_limits<double>::infinity();
    for (ActionMask m = allowed; m != 0; m &= m - 1) best = std::max(best, row[std::countr_zero(m)]);
    return best;
  }

  // Eq. (4.1): Q(s,a) <- (1-α) Q(s,a) + α (r + γ max_a' Q(s',a')), with no
  // bootstrap when `terminal` (the goal, another final state, a failure).
  void Update(int state, int action, double reward, int next_state, ActionMask next_allowed,
              bool terminal) {
    const double target =
        terminal ? reward : reward + params_.gamma * MaxQ(next_state, next_allowed);
    double& value = q_[Index(state, action)];
    value += params_.alpha * (target - value);
  }

 private:
  std::size_t Index(int state, int action) const {
    return static_cast<std::size_t>(state) * static_cast<std::size_t>(num_actions_) +
           static_cast<std::size_t>(action);
  }

  int num_states_;
  int num_actions_;
  QLearningParams params_;
  std::uint64_t epsilon_threshold_;  // rng() below this explores
  std::vector<double> q_;
};

}  // namespace sera::learning
