#include "sera/learning/self_recoverable_learner.h"

#include <stdexcept>

namespace sera::learning {

SelfRecoverableLearner::SelfRecoverableLearner(int num_states, int num_actions,
                                               const QLearningParams& params,
                                               const SrrOptions& options)
    : options_(options),
      q_(num_states, num_actions, params),
      dangerous_(num_states),
      history_(options.recovery_limit) {}

int SelfRecoverableLearner::RecoveryTarget() const {
  priorities_.resize(static_cast<std::size_t>(history_.size()));
  for (int i = 0; i < history_.size(); ++i) {
    priorities_[static_cast<std::size_t>(i)] =
        dangerous_.recovery_priority(history_.state(i), history_.available(i));
  }
  return ChooseRecoveryState(priorities_);
}

}  // namespace sera::learning
