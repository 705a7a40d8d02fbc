#pragma once
// Value of learning (seed §3.5.2-3.5.5): the learning-gain indicator I_G, the
// learning-cost indicator I_C, each optimistic, realistic or pessimistic, and
// the decision (3.5) to learn when I_G + I_C >= ε_safety.
//
// Equation numbers are the chapter's: the seed prints (3.3)-(3.5) as
// (2.3)-(2.5).

#include <span>
#include <string>
#include <optional>
#include <string_view>
#include <vector>

#include "sera/learning/q_learning.h"
#include "sera/models/changing_environment.h"

namespace sera::learning {

// The three attitudes of §3.5.2-3.5.3.
enum class VolForm { kOptimistic, kRealistic, kPessimistic };
inline constexpr VolForm kAllVolForms[] = {VolForm::kOptimistic, VolForm::kRealistic,
                                           VolForm::kPessimistic};
// "optimistic", "realistic", "pessimistic".
std::string_view VolFormName(VolForm form);

// What one opponent action m does to the robot's prospects.
struct ChangeEffect {
  double reward_new = 0.0;  // R^new_{t,m}: the optimal policy's return after change m
  double reward_old = 0.0;  // R^old_{t,m}: the current policy's return after change m
  bool dangerous = false;   // δ(π*_m(s) ∈ a_d): the current policy fails after change m
};

// Everything I_G and I_C are computed from.
struct IndicatorInputs {
  double change_probability = 0.0;  // p_e (the model's estimate), [0, 1]
  double epsilon = 0.0;             // ε of ε-greedy learning, [0, 1]
  double failure_reward = -1.0;     // r_f, the (negative) reward of a failure
  double dangerous_fraction = 0.0;  // |a_d| / |A| in the state s where the robot decides, [0, 1]
  // The returns if nothing changes. The seed's formulas assume the current
  // policy is optimal in the robot's believed environment (equal values);
  // when the robot has seen it is not, the gain of learning includes
  // (1 - p_e)(reward_new_unchanged - reward_old_unchanged). See LearningGain.
  double reward_new_unchanged = 0.0;
  double reward_old_unchanged = 0.0;
  std::vector<ChangeEffect> changes;  // m = 1..M, M >= 1

  // False with a reason naming the field and its range.
  bool IsValid(std::string* why) const;
};

// I_G^t of §3.5.2, with Δ_m = R^new_{t,m} - R^old_{t,m}:
//   optimistic   max_m p_e Δ_m
//   realistic    p_e (1/M) Σ_m Δ_m
//   pessimistic  min_m p_e Δ_m
// plus (1 - p_e)(R^new_0 - R^old_0) for the case of no change, which is zero
// whenever the current policy is optimal in the believed environment (the
// seed's case): the seed's first form p_e R^new + (1 - p_e) R^old - R^old
// takes the no-change return of learning to be R^old. Throws
// std::invalid_argument for invalid inputs.
double LearningGain(const IndicatorInputs& inputs, VolForm form);

// I_C^t of §3.5.3, with δ_m = δ(π*_m(s) ∈ a_d):
//   optimistic   (|a_d|/|A| ε + min_m p_e δ_m) r_f
//   realistic    (|a_d|/|A| ε + p_e (1/M) Σ_m δ_m) r_f
//   pessimistic  (|a_d|/|A| ε + max_m p_e δ_m) r_f
// (r_f < 0, so I_C <= 0). Throws std::invalid_argument for invalid inputs.
double LearningCost(const IndicatorInputs& inputs, VolForm form);

// I_G and I_C of all three forms, indexed by VolForm.
struct Indicators {
  double gain[3] = {0.0, 0.0, 0.0};
  double cost[3] = {0.0, 0.0, 0.0};

  double Gain(VolForm f) const { return gain[static_cast<int>(f)]; }
  double Cost(VolForm f) const { return cost[static_cast<int>(f)]; }
  double Net(VolForm f) const { return Gain(f) + Cost(f); }
};
Indicators ComputeIndicators(const IndicatorInputs& inputs);

// The seed states the decision two ways: eq. (3.5) learns when
// I_G + I_C >= ε ("∀ I_G^t + I_C^t ≥ ϵ"), its conclusion "if the net gain is
// greater than a threshold". They differ only on a tie, and Figure 3.6 has
// one: under the single-action reading, at ε = 0.8 the cost 0.25·0.8 equals
// the gain 0.2, and the figure stops learning there (docs/learning.md).
enum class NetGainRule {
  kAtLeast,  // eq. (3.5): I_G + I_C >= ε_safety
  kAbove,    // the conclusion and Figure 3.6: I_G + I_C > ε_safety (VolSettings' default)
};
// "at-least", "above".
std::string_view NetGainRuleName(NetGainRule rule);
std::optional<NetGainRule> ParseNetGainRule(std::string_view name);

// Eq. (3.5) at one moment: learn when I_G + I_C >= ε_safety (> under kAbove).
bool DecideToLearn(double gain, double cost, double safety, NetGainRule rule = NetGainRule::kAtLeast);

// Eq. (3.5) over a time window: t = argmax_t I_G^t + I_C^t among the moments
// with I_G^t + I_C^t >= ε_safety (> under kAbove; the first on ties); -1 if
// there is none.
int BestLearningTime(std::span<const double> net_gains, double safety,
                     NetGainRule rule = NetGainRule::kAtLeast);

// The failure check of §3.5.5: learning is forced when VOL decided not to
// learn and the current policy then failed. (When VOL decided to learn, the
// check only confirms the environment model; nothing is forced.)
inline bool FailureCheckForcesLearning(bool decided_to_learn, bool failure) {
  return !decided_to_learn && failure;
}

// One greedy roll-out of `policy` (lowest index on ties) from the start state
// with Simulate(), i.e. without changing `env`.
struct PolicyRollout {
  double reward = 0.0;  // undiscounted return; a failure adds r_f and ends it
  bool failure = false;
  int steps = 0;
};
PolicyRollout RollOutGreedy(const models::DiscreteEnvironment& env, const QLearner& policy);

// The undiscounted return of an optimal policy from the start state: value
// iteration with discount `gamma` (failures and final states end an episode)
// to a fixed point (at most 10^5 sweeps; γ = 1 is fine on acyclic
// environments such as block stacking), then a greedy roll-out of it. This
// is planning in a copy of the environment, with the true rewards: for the
// dynamic block stacking every change leaves A-B-C-D reachable, so it is 1
// for every change (§3.6.4).
double OptimalReturn(const models::DiscreteEnvironment& env, double gamma);

// How |a_d|/|A| of I_C is read (issue 11, item 7; Figure 3.6). The seed
// defines a_d as the dangerous actions "in s" without saying which states;
// with the gain fixed at 0.2, Figure 3.6's crossing between ε 0.7 and 0.8
// needs a slope of about 1/4, where the start state's share is 3/4.
enum class DangerousShare {
  // |a_d(s)| / |A(s)| at the start state s (3/4 for the blocks: three of the
  // four first picks fail).
  kStartState,
  // Pooled over the states the greedy policy visits from s:
  // Σ_k |a_d(s_k)| / Σ_k |A(s_k)|, the chance that an exploratory pick along
  // the policy's path is dangerous (3/10 for the blocks: 3 of 4 + 3 + 2 + 1).
  kPolicyPath,
  // One dangerous action: 1/|A(s)| when some action at s fails, else 0
  // (1/4 for the blocks). The default: the reading that reproduces Figures
  // 3.5 and 3.6 (docs/learning.md).
  kSingleAction,
};
// "start", "path", "single".
std::string_view DangerousShareName(DangerousShare share);
std::optional<DangerousShare> ParseDangerousShare(std::string_view name);

// The inputs of I_G and I_C as the robot can compute them: `believed` is a
// copy of the environment set to the robot's last observed s^e, `policy` its
// current Q-table, s the start state (each task starts there).
//   a_d(s): the actions that fail from s in `believed` (|a_d|/|A| = 3/4 for
//     blocks at the empty stack: the three positions not holding A);
//   R^old_{t,m}: RollOutGreedy in `believed` after change m;
//   R^new_{t,m}: OptimalReturn (planning) in `believed` after change m;
//   δ_m: the roll-out after change m fails.
IndicatorInputs EvaluateIndicatorInputs(const models::ChangingEnvironment& believed,
                                        const QLearner& policy, double change_probability,
                                        double epsilon, double gamma,
                                        DangerousShare share = DangerousShare::kStartState);

}  // namespace sera::learning
