#include "sera/learning/reset_policy_learner.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace sera::learning {
namespace {

QLearningParams WithInitialQ(QLearningParams params, double initial_q) {
  params.initial_q = initial_q;
  return params;
}

}  // namespace

ResetPolicyLearner::ResetPolicyLearner(int num_states, int num_actions, int start_state,
                                       double failure_reward, const QLearningParams& params,
                                       const ResetPolicyOptions& options)
    : options_(options),
      start_state_(start_state),
      failure_reward_(failure_reward),
      forward_(num_states, num_actions, params),
      reset_(num_states, num_actions, WithInitialQ(params, options.reset_initial_q)) {
  if (!std::isfinite(options.q_min) || !std::isfinite(options.reset_initial_q) ||
      !std::isfinite(options.reset_reward)) {
    throw std::invalid_argument("ResetPolicyOptions: q_min, reset_initial_q and reset_reward "
                                "must be finite numbers");
  }
  if (start_state < 0 || start_state >= num_states) {
    throw std::invalid_argument("ResetPolicyLearner: start_state outside 0.." +
                                std::to_string(num_states - 1));
  }
}

}  // namespace sera::learning
