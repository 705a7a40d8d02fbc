#include "sera/learning/value_of_learning.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace sera::learning {
namespace {

void Check(const IndicatorInputs& in) {
  std::string why;
  if (!in.IsValid(&why)) throw std::invalid_argument("value of learning: " + why);
}

}  // namespace

std::string_view VolFormName(VolForm form) {
  switch (form) {
    case VolForm::kOptimistic:
      return "optimistic";
    case VolForm::kRealistic:
      return "realistic";
    case VolForm::kPessimistic:
      return "pessimistic";
  }
  return "?";
}

bool IndicatorInputs::IsValid(std::string* why) const {
  auto fail = [why](const std::string& message) {
    if (why != nullptr) *why = message;
    return false;
  };
  auto in01 = [](double v) { return v >= 0.0 && v <= 1.0; };
  if (!in01(change_probability)) {
    return fail("change_probability: expected [0, 1], got " + std::to_string(change_probability));
  }
  if (!in01(epsilon)) return fail("epsilon: expected [0, 1], got " + std::to_string(epsilon));
  if (!in01(dangerous_fraction)) {
    return fail("dangerous_fraction: expected [0, 1], got " + std::to_string(dangerous_fraction));
  }
  if (!std::isfinite(failure_reward) || failure_reward > 0.0) {
    return fail("failure_reward: expected a finite number <= 0, got " +
                std::to_string(failure_reward));
  }
  if (!std::isfinite(reward_new_unchanged) || !std::isfinite(reward_old_unchanged)) {
    return fail("rewards of the unchanged environment must be finite");
  }
  if (changes.empty()) return fail("changes: expected M >= 1 opponent actions, got none");
  for (const ChangeEffect& c : changes) {
    if (!std::isfinite(c.reward_new) || !std::isfinite(c.reward_old)) {
      return fail("changes: rewards must be finite");
    }
  }
  return true;
}

double LearningGain(const IndicatorInputs& in, VolForm form) {
  Check(in);
  const double p = in.change_probability;
  double best = -std::numeric_limits<double>::infinity();
  double worst = std::numeric_limits<double>::infinity();
  double sum = 0.0;
  for (const ChangeEffect& c : in.changes) {
    const double delta = c.reward_new - c.reward_old;
    best = std::max(best, delta);
    worst = std::min(worst, delta);
    sum += delta;
  }
  const double unchanged = (1.0 - p) * (in.reward_new_unchanged - in.reward_old_unchanged);
  switch (form) {
    case VolForm::kOptimistic:
      return p * best + unchanged;
    case VolForm::kRealistic:
      return p * sum / static_cast<double>(in.changes.size()) + unchanged;
    case VolForm::kPessimistic:
      return p * worst + unchanged;
  }
  return 0.0;
}

double LearningCost(const IndicatorInputs& in, VolForm form) {
  Check(in);
  int dangerous = 0;
  for (const ChangeEffect& c : in.changes) dangerous += c.dangerous ? 1 : 0;
  const int m = static_cast<int>(in.changes.size());
  double policy_risk = 0.0;  // the p_e δ term
  switch (form) {
    case VolForm::kOptimistic:
      policy_risk = dangerous == m ? in.change_probability : 0.0;  // min_m p_e δ_m
      break;
    case VolForm::kRealistic:
      policy_risk = in.change_probability * dangerous / static_cast<double>(m);
      break;
    case VolForm::kPessimistic:
      policy_risk = dangerous > 0 ? in.change_probability : 0.0;  // max_m p_e δ_m
      break;
  }
  return (in.dangerous_fraction * in.epsilon + policy_risk) * in.failure_reward;
}

Indicators ComputeIndicators(const IndicatorInputs& inputs) {
  Indicators out;
  for (VolForm f : kAllVolForms) {
    out.gain[static_cast<int>(f)] = LearningGain(inputs, f);
    out.cost[static_cast<int>(f)] = LearningCost(inputs, f);
  }
  return out;
}

std::string_view NetGainRuleName(NetGainRule rule) {
  return rule == NetGainRule::kAbove ? "above" : "at-least";
}

std::optional<NetGainRule> ParseNetGainRule(std::string_view name) {
  for (NetGainRule r : {NetGainRule::kAtLeast, NetGainRule::kAbove}) {
    if (name == NetGainRuleName(r)) return r;
  }
  return std::nullopt;
}

namespace {
bool PassesSafety(double net, double safety, NetGainRule rule) {
  return rule == NetGainRule::kAbove ? net > safety : net >= safety;
}
}  // namespace

bool DecideToLearn(double gain, double cost, double safety, NetGainRule rule) {
  return PassesSafety(gain + cost, safety, rule);
}

int BestLearningTime(std::span<const double> net_gains, double safety, NetGainRule rule) {
  int best = -1;
  for (std::size_t t = 0; t < net_gains.size(); ++t) {
    const double v = net_gains[t];
    if (!PassesSafety(v, safety, rule)) continue;
    if (best < 0 || v > net_gains[static_cast<std::size_t>(best)]) best = static_cast<int>(t);
  }
  return best;
}

PolicyRollout RollOutGreedy(const models::DiscreteEnvironment& env, const QLearner& policy) {
  PolicyRollout out;
  int s = env.start_state();
  // Without failures each step changes the state; num_states() bounds any
  // path that does not revisit one, and a revisiting greedy path loops.
  for (int k = 0; k < env.num_states(); ++k) {
    const int a = policy.GreedyAction(s, env.available_actions(s));
    if (a < 0) break;
    const models::StepResult r = env.Simulate(s, a);
    ++out.steps;
    out.reward += r.reward;
    if (r.failure) {
      out.failure = true;
      break;
    }
    if (r.terminal) break;
    s = r.next_state;
  }
  return out;
}

double OptimalReturn(const models::DiscreteEnvironment& env, double gamma) {
  if (!(gamma >= 0.0 && gamma <= 1.0)) {
    throw std::invalid_argument("OptimalReturn: gamma expected [0, 1], got " + std::to_string(gamma));
  }
  const int n = env.num_states();
  const int na = env.num_actions();
  std::vector<double> v(static_cast<std::size_t>(n), 0.0);
  auto q = [&](int s, int a) {
    const models::StepResult r = env.Simulate(s, a);
    return r.failure || r.terminal ? r.reward
                                   : r.reward + gamma * v[static_cast<std::size_t>(r.next_state)];
  };
  for (int sweep = 0; sweep < 100000; ++sweep) {
    double change = 0.0;
    for (int s = 0; s < n; ++s) {
      const models::ActionMask available = env.available_actions(s);
      if (available == 0) continue;
      double best = -std::numeric_limits<double>::infinity();
      for (int a = 0; a < na; ++a) {
        if ((available >> a & 1u) != 0) best = std::max(best, q(s, a));
      }
      change = std::max(change, std::abs(best - v[static_cast<std::size_t>(s)]));
      v[static_cast<std::size_t>(s)] = best;
    }
    if (change < 1e-13) break;
  }
  // Follow the optimal policy and add up the undiscounted rewards.
  double total = 0.0;
  int s = env.start_state();
  for (int k = 0; k < n; ++k) {
    const models::ActionMask available = env.available_actions(s);
    if (available == 0) break;
    int best_a = -1;
    double best = -std::numeric_limits<double>::infinity();
    for (int a = 0; a < na; ++a) {
      if ((available >> a & 1u) != 0 && q(s, a) > best) {
        best = q(s, a);
        best_a = a;
      }
    }
    const models::StepResult r = env.Simulate(s, best_a);
    total += r.reward;
    if (r.failure || r.terminal) break;
    s = r.next_state;
  }
  return total;
}

std::string_view DangerousShareName(DangerousShare share) {
  switch (share) {
    case DangerousShare::kStartState: return "start";
    case DangerousShare::kPolicyPath: return "path";
    case DangerousShare::kSingleAction: return "single";
  }
  return "start";
}

std::optional<DangerousShare> ParseDangerousShare(std::string_view name) {
  for (DangerousShare d : {DangerousShare::kStartState, DangerousShare::kPolicyPath, DangerousShare::kSingleAction}) {
    if (name == DangerousShareName(d)) return d;
  }
  return std::nullopt;
}

namespace {

// (dangerous, available) actions in state s of env.
std::pair<int, int> CountDangerousActions(const models::DiscreteEnvironment& env, int s) {
  const models::ActionMask available = env.available_actions(s);
  int dangerous = 0;
  for (int a = 0; a < env.num_actions(); ++a) {
    if ((available >> a & 1u) != 0 && env.Simulate(s, a).failure) ++dangerous;
  }
  return {dangerous, std::popcount(available)};
}

double DangerousFraction(const models::DiscreteEnvironment& env, const QLearner& policy, DangerousShare share) {
  const int start = env.start_state();
  const auto [dangerous, count] = CountDangerousActions(env, start);
  if (share == DangerousShare::kStartState) return count > 0 ? static_cast<double>(dangerous) / count : 0.0;
  if (share == DangerousShare::kSingleAction) return count > 0 && dangerous > 0 ? 1.0 / count : 0.0;
  // Pooled along the greedy path (as RollOutGreedy walks it).
  int d = 0, n = 0, s = start;
  for (int k = 0; k < env.num_states(); ++k) {
    const auto [ds, ns] = CountDangerousActions(env, s);
    d += ds;
    n += ns;
    const int a = policy.GreedyAction(s, env.available_actions(s));
    if (a < 0) break;
    const models::StepResult r = env.Simulate(s, a);
    if (r.failure || r.terminal) break;
    s = r.next_state;
  }
  return n > 0 ? static_cast<double>(d) / n : 0.0;
}

}  // namespace

IndicatorInputs EvaluateIndicatorInputs(const models::ChangingEnvironment& believed,
                                        const QLearner& policy, double change_probability,
                                        double epsilon, double gamma, DangerousShare share) {
  IndicatorInputs in;
  in.change_probability = change_probability;
  in.epsilon = epsilon;
  in.failure_reward = believed.failure_reward();
  in.dangerous_fraction = DangerousFraction(believed, policy, share);
  in.reward_old_unchanged = RollOutGreedy(believed, policy).reward;
  in.reward_new_unchanged = OptimalReturn(believed, gamma);
  std::unique_ptr<models::ChangingEnvironment> changed = believed.CloneChanging();
  const std::vector<int> base = believed.environment_state();
  for (int m = 1; m <= believed.num_changes(); ++m) {
    changed->SetEnvironmentState(base);
    changed->ApplyChange(m);
    const PolicyRollout old = RollOutGreedy(*changed, policy);
    in.changes.push_back({OptimalReturn(*changed, gamma), old.reward, old.failure});
  }
  return in;
}

}  // namespace sera::learning
