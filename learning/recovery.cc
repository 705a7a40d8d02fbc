#include "sera/learning/recovery.h"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace sera::learning {

int DangerousActions::size() const {
  int n = 0;
  for (ActionMask m : dangerous_actions_) n += std::popcount(m);
  return n;
}

void DangerousActions::Clear() {
  std::fill(dangerous_actions_.begin(), dangerous_actions_.end(), ActionMask{0});
}

RecoveryHistory::RecoveryHistory(int recovery_limit) : recovery_limit_(recovery_limit) {
  if (recovery_limit < 1) {
    throw std::invalid_argument("recovery_limit: expected N >= 1, got " +
                                std::to_string(recovery_limit));
  }
  steps_.resize(static_cast<std::size_t>(2 * recovery_limit));
  available_.resize(static_cast<std::size_t>(2 * recovery_limit + 1));
}

void RecoveryHistory::Begin(int state, ActionMask available) {
  head_ = 0;
  count_ = 0;
  current_ = state;
  available_[0] = available;
}

void RecoveryHistory::Record(const SafeStep& step, ActionMask next_available) {
  const int capacity = static_cast<int>(steps_.size());
  if (head_ + count_ == capacity) {
    // Slide the live window to the front; happens once every N steps.
    std::copy(steps_.begin() + head_, steps_.begin() + head_ + count_, steps_.begin());
    std::copy(available_.begin() + head_, available_.begin() + head_ + count_ + 1,
              available_.begin());
    head_ = 0;
  }
  steps_[static_cast<std::size_t>(head_ + count_)] = step;
  ++count_;
  available_[static_cast<std::size_t>(head_ + count_)] = next_available;
  current_ = step.next_state;
  if (count_ + 1 > recovery_limit_) {
    ++head_;
    --count_;
  }
}

void RecoveryHistory::TruncateTo(int index) {
  if (index < 0 || index > count_) {
    throw std::logic_error("RecoveryHistory::TruncateTo: index " + std::to_string(index) +
                           " outside 0.." + std::to_string(count_));
  }
  current_ = state(index);
  count_ = index;
}

int ChooseRecoveryState(std::span<const int> priorities) {
  if (priorities.empty()) throw std::logic_error("ChooseRecoveryState: empty history");
  // Scanning from the current state backwards and keeping only strict
  // improvements gives the nearest of the maximal priorities.
  int best = static_cast<int>(priorities.size()) - 1;
  for (int i = best - 1; i >= 0; --i) {
    if (priorities[static_cast<std::size_t>(i)] > priorities[static_cast<std::size_t>(best)]) {
      best = i;
    }
  }
  return best;
}

std::vector<int> RecoveryPriorities(const RecoveryHistory& history,
                                    const DangerousActions& dangerous) {
  std::vector<int> priorities(static_cast<std::size_t>(history.size()));
  for (int i = 0; i < history.size(); ++i) {
    priorities[static_cast<std::size_t>(i)] =
        dangerous.recovery_priority(history.state(i), history.available(i));
  }
  return priorities;
}

}  // namespace sera::learning
