#include "sera/models/discrete_environment.h"

#include <deque>
#include <stdexcept>

namespace sera::models {

std::string DiscreteEnvironment::StateLabel(int state) const { return std::to_string(state); }

std::string DiscreteEnvironment::ActionLabel(int action) const { return std::to_string(action); }

void ThrowCannotStepBack(int index, const SafeStep& step, int state) {
  if (step.state < 0) {
    throw std::logic_error("GoToRecordedState: target index " + std::to_string(index) +
                           " outside the recorded steps");
  }
  throw std::logic_error("GoToRecordedState: recorded step " + std::to_string(index) + " (" +
                         std::to_string(step.state) + " --" + std::to_string(step.action) +
                         "--> " + std::to_string(step.next_state) +
                         ") cannot be undone from state " + std::to_string(state));
}

std::vector<int> DistancesFromStart(const DiscreteEnvironment& env) {
  std::vector<int> dist(static_cast<std::size_t>(env.num_states()), -1);
  std::deque<int> queue;
  dist[static_cast<std::size_t>(env.start_state())] = 0;
  queue.push_back(env.start_state());
  while (!queue.empty()) {
    const int s = queue.front();
    queue.pop_front();
    const ActionMask available = env.available_actions(s);
    for (int a = 0; a < env.num_actions(); ++a) {
      if ((available >> a & 1u) == 0) continue;
      const StepResult r = env.Simulate(s, a);
      if (r.failure) continue;
      int& d = dist[static_cast<std::size_t>(r.next_state)];
      if (d >= 0) continue;
      d = dist[static_cast<std::size_t>(s)] + 1;
      // The episode ends in a terminal state: nothing is reached through it.
      if (!r.terminal) queue.push_back(r.next_state);
    }
  }
  return dist;
}

int ShortestPathLength(const DiscreteEnvironment& env) {
  // BFS again, but keeping track of which reached states are goals.
  std::vector<int> dist(static_cast<std::size_t>(env.num_states()), -1);
  std::deque<int> queue;
  dist[static_cast<std::size_t>(env.start_state())] = 0;
  queue.push_back(env.start_state());
  while (!queue.empty()) {
    const int s = queue.front();
    queue.pop_front();
    const ActionMask available = env.available_actions(s);
    for (int a = 0; a < env.num_actions(); ++a) {
      if ((available >> a & 1u) == 0) continue;
      const StepResult r = env.Simulate(s, a);
      if (r.failure) continue;
      if (r.goal) return dist[static_cast<std::size_t>(s)] + 1;
      int& d = dist[static_cast<std::size_t>(r.next_state)];
      if (d >= 0) continue;
      d = dist[static_cast<std::size_t>(s)] + 1;
      if (!r.terminal) queue.push_back(r.next_state);
    }
  }
  return -1;
}

}  // namespace sera::models
