#include "sera/learning/q_learning.h"

#include <stdexcept>

namespace sera::learning {
namespace {

std::string Number(double v) {
  std::string s = std::to_string(v);
  // Trim trailing zeros of std::to_string's fixed notation ("0.500000" -> "0.5").
  if (s.find('.') != std::string::npos) {
    while (!s.empty() && s.back() == '0') s.pop_back();
    if (!s.empty() && s.back() == '.') s.pop_back();
  }
  return s;
}

}  // namespace

bool QLearningParams::IsValid(std::string* why) const {
  auto fail = [why](const std::string& message) {
    if (why != nullptr) *why = message;
    return false;
  };
  if (!(alpha > 0.0 && alpha <= 1.0)) return fail("alpha: expected (0, 1], got " + Number(alpha));
  if (!(gamma >= 0.0 && gamma <= 1.0)) return fail("gamma: expected [0, 1], got " + Number(gamma));
  if (!(epsilon >= 0.0 && epsilon <= 1.0)) {
    return fail("epsilon: expected [0, 1], got " + Number(epsilon));
  }
  if (!std::isfinite(initial_q)) return fail("initial_q: expected a finite number");
  return true;
}

QLearner::QLearner(int num_states, int num_actions, const QLearningParams& params)
    : num_states_(num_states), num_actions_(num_actions), params_(params) {
  std::string why;
  if (!params_.IsValid(&why)) throw std::invalid_argument("QLearningParams: " + why);
  if (num_states < 1 || num_actions < 1 || num_actions > models::kMaxActions) {
    throw std::invalid_argument("QLearner: expected num_states >= 1 and num_actions in 1.." +
                                std::to_string(models::kMaxActions));
  }
  // rng() is uniform on [0, 2^64): explore when it falls below ε 2^64.
  epsilon_threshold_ = params_.epsilon >= 1.0
                           ? std::numeric_limits<std::uint64_t>::max()
                           : static_cast<std::uint64_t>(std::ldexp(params_.epsilon, 64));
  q_.assign(static_cast<std::size_t>(num_states) * static_cast<std::size_t>(num_actions),
            params_.initial_q);
}

void QLearner::Clear() { std::fill(q_.begin(), q_.end(), params_.initial_q); }

}  // namespace sera::learning
