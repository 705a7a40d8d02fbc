// The indicators of §3.5.2-3.5.3 on hand-computed cases, the decision rule
// (3.5), the failure check, and the indicator inputs of the dynamic block
// stacking.
#include "sera/learning/value_of_learning.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "sera/models/dynamic_block_stacking.h"

namespace sera::learning {
namespace {

// p_e 0.2, ε 0.1, r_f -1, |a_d|/|A| 3/4; three changes with
// Δ = 2, 0.4, 0.6 and δ = 1, 0, 0.
IndicatorInputs HandCase() {
  IndicatorInputs in;
  in.change_probability = 0.2;
  in.epsilon = 0.1;
  in.failure_reward = -1.0;
  in.dangerous_fraction = 0.75;
  in.reward_new_unchanged = in.reward_old_unchanged = 1.0;
  in.changes = {{1.0, -1.0, true}, {1.0, 0.6, false}, {1.0, 0.4, false}};
  return in;
}

TEST(LearningGain, OptimisticIsTheBestChange) {
  EXPECT_NEAR(LearningGain(HandCase(), VolForm::kOptimistic), 0.2 * 2.0, 1e-15);
}
TEST(LearningGain, RealisticIsTheMeanChange) {
  EXPECT_NEAR(LearningGain(HandCase(), VolForm::kRealistic), 0.2 * (2.0 + 0.4 + 0.6) / 3, 1e-15);
}
TEST(LearningGain, PessimisticIsTheWorstChange) {
  EXPECT_NEAR(LearningGain(HandCase(), VolForm::kPessimistic), 0.2 * 0.4, 1e-15);
}
TEST(LearningCost, OptimisticTakesTheSafestChange) {
  // min_m p_e δ_m = 0: only the exploration risk 0.75 · 0.1.
  EXPECT_NEAR(LearningCost(HandCase(), VolForm::kOptimistic), -0.075, 1e-15);
  IndicatorInputs all = HandCase();
  for (ChangeEffect& c : all.changes) c.dangerous = true;
  EXPECT_NEAR(LearningCost(all, VolForm::kOptimistic), -(0.075 + 0.2), 1e-15);
}
TEST(LearningCost, RealisticAveragesTheChanges) {
  EXPECT_NEAR(LearningCost(HandCase(), VolForm::kRealistic), -(0.075 + 0.2 / 3), 1e-15);
}
TEST(LearningCost, PessimisticTakesTheWorstChange) {
  EXPECT_NEAR(LearningCost(HandCase(), VolForm::kPessimistic), -(0.075 + 0.2), 1e-15);
  IndicatorInputs none = HandCase();
  for (ChangeEffect& c : none.changes) c.dangerous = false;
  EXPECT_NEAR(LearningCost(none, VolForm::kPessimistic), -0.075, 1e-15);
  none.failure_reward = -2.0;  // r_f scales the whole cost
  EXPECT_NEAR(LearningCost(none, VolForm::kPessimistic), -0.15, 1e-15);
}

TEST(LearningGain, AKnownShortfallAddsTheNoChangeTerm) {
  IndicatorInputs in = HandCase();
  in.reward_old_unchanged = 0.6;  // the robot has seen its policy get 0.6 of 1
  for (VolForm f : kAllVolForms) {
    EXPECT_NEAR(LearningGain(in, f), LearningGain(HandCase(), f) + 0.8 * 0.4, 1e-15);
  }
  const Indicators all = ComputeIndicators(in);
  EXPECT_DOUBLE_EQ(all.Gain(VolForm::kRealistic), LearningGain(in, VolForm::kRealistic));
  EXPECT_DOUBLE_EQ(all.Net(VolForm::kPessimistic),
                   LearningGain(in, VolForm::kPessimistic) + LearningCost(in, VolForm::kPessimistic));
}

TEST(LearningGain, NoChangeMeansNoGain) {
  IndicatorInputs in = HandCase();
  in.change_probability = 0.0;
  for (VolForm f : kAllVolForms) {
    EXPECT_DOUBLE_EQ(LearningGain(in, f), 0.0);
    EXPECT_NEAR(LearningCost(in, f), -0.075, 1e-15);  // only the exploration risk (§3.6.4)
  }
}

TEST(IndicatorInputs, InvalidInputsAreRejectedByName) {
  IndicatorInputs in = HandCase();
  in.change_probability = 1.5;
  std::string why;
  EXPECT_FALSE(in.IsValid(&why));
  EXPECT_NE(why.find("change_probability"), std::string::npos);
  EXPECT_THROW(LearningGain(in, VolForm::kRealistic), std::invalid_argument);
  in = HandCase();
  in.changes.clear();
  EXPECT_THROW(LearningCost(in, VolForm::kRealistic), std::invalid_argument);
  in = HandCase();
  in.failure_reward = 1.0;
  EXPECT_THROW(LearningCost(in, VolForm::kRealistic), std::invalid_argument);
  in = HandCase();
  in.changes[1].reward_old = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(LearningGain(in, VolForm::kOptimistic), std::invalid_argument);
}

TEST(DecideToLearn, LearnsWhenTheNetGainReachesTheSafetyThreshold) {
  EXPECT_TRUE(DecideToLearn(0.2, -0.2, 0.0));  // equality learns: ">=" in (3.5)
  EXPECT_FALSE(DecideToLearn(0.2, -0.21, 0.0));
  EXPECT_FALSE(DecideToLearn(0.5, -0.2, 0.4));  // a larger ε_safety is more conservative
  EXPECT_TRUE(DecideToLearn(0.5, -0.2, 0.3));
}

TEST(BestLearningTime, IsTheFirstMaximumAboveTheThreshold) {
  const std::vector<double> net = {-0.1, 0.2, 0.5, 0.5, 0.1};
  EXPECT_EQ(BestLearningTime(net, 0.0), 2);
  EXPECT_EQ(BestLearningTime(net, 0.6), -1);
  const std::vector<double> with_nan = {std::nan(""), 0.3, 0.1};
  EXPECT_EQ(BestLearningTime(with_nan, 0.0), 1);
  EXPECT_EQ(BestLearningTime(std::vector<double>{}, 0.0), -1);
}

// The seed's conclusion ("greater than a threshold") against eq. (3.5)'s ">=":
// they part only on a tie.
TEST(NetGainRule, AboveDoesNotLearnOnATieAndAgreesElsewhere) {
  EXPECT_FALSE(DecideToLearn(0.2, -0.2, 0.0, NetGainRule::kAbove));
  EXPECT_TRUE(DecideToLearn(0.2, -0.19, 0.0, NetGainRule::kAbove));
  EXPECT_FALSE(DecideToLearn(0.2, -0.21, 0.0, NetGainRule::kAbove));
  const std::vector<double> net = {0.0, -0.1, 0.0};
  EXPECT_EQ(BestLearningTime(net, 0.0, NetGainRule::kAtLeast), 0);
  EXPECT_EQ(BestLearningTime(net, 0.0, NetGainRule::kAbove), -1);
  for (NetGainRule r : {NetGainRule::kAtLeast, NetGainRule::kAbove}) {
    EXPECT_EQ(ParseNetGainRule(NetGainRuleName(r)), r);
  }
  EXPECT_FALSE(ParseNetGainRule("greater").has_value());
}

TEST(FailureCheck, ForcesLearningOnlyAfterAFailureWithoutLearning) {
  EXPECT_TRUE(FailureCheckForcesLearning(false, true));
  EXPECT_FALSE(FailureCheckForcesLearning(false, false));
  EXPECT_FALSE(FailureCheckForcesLearning(true, true));
  EXPECT_FALSE(FailureCheckForcesLearning(true, false));
}

// A Q-table whose greedy policy picks positions 1, 2, 3, 4: A-B-C-D.
QLearner OrderedPolicy(const models::DynamicBlockStacking& env) {
  QLearner q(env.num_states(), env.num_actions(), {0.2, 0.99, 0.1, 0.0});
  int s = env.start_state();
  for (int a = 0; a < 4; ++a) {
    q.set_q(s, a, 1.0);
    s = env.Simulate(s, a).next_state;
  }
  return q;
}

// The three readings of |a_d|/|A| on the blocks, by hand: only the first
// pick can fail (A must go at the bottom), so 3 of the 4 first picks fail,
// and along A-B-C-D 3 of the 4 + 3 + 2 + 1 available picks.
TEST(EvaluateIndicatorInputs, DangerousShareReadingsByHand) {
  const models::DynamicBlockStacking env;
  const QLearner q = OrderedPolicy(env);
  EXPECT_DOUBLE_EQ(EvaluateIndicatorInputs(env, q, 0.3, 0.1, 0.99, DangerousShare::kStartState).dangerous_fraction,
                   0.75);
  EXPECT_DOUBLE_EQ(EvaluateIndicatorInputs(env, q, 0.3, 0.1, 0.99, DangerousShare::kPolicyPath).dangerous_fraction,
                   0.3);
  EXPECT_DOUBLE_EQ(EvaluateIndicatorInputs(env, q, 0.3, 0.1, 0.99, DangerousShare::kSingleAction).dangerous_fraction,
                   0.25);
  for (DangerousShare d : {DangerousShare::kStartState, DangerousShare::kPolicyPath, DangerousShare::kSingleAction}) {
    EXPECT_EQ(ParseDangerousShare(DangerousShareName(d)), d);
  }
  EXPECT_FALSE(ParseDangerousShare("all").has_value());
}

TEST(EvaluateIndicatorInputs, BlockStackingByHand) {
  const models::DynamicBlockStacking env;
  const QLearner q = OrderedPolicy(env);
  const IndicatorInputs in = EvaluateIndicatorInputs(env, q, 0.3, 0.1, 0.99);
  EXPECT_DOUBLE_EQ(in.dangerous_fraction, 0.75);  // B, C or D first falls
  EXPECT_DOUBLE_EQ(in.failure_reward, -1.0);
  EXPECT_DOUBLE_EQ(in.reward_new_unchanged, 1.0);
  EXPECT_DOUBLE_EQ(in.reward_old_unchanged, 1.0);
  ASSERT_EQ(in.changes.size(), 6u);
  // Swaps (1,2), (1,3), (1,4) move A: the first pick falls. (2,3): A-C-B-D,
  // (2,4): A-D-C-B, (3,4): A-B-D-C.
  const double old_reward[] = {-1.0, -1.0, -1.0, 0.6, 0.4, 0.8};
  for (int m = 0; m < 6; ++m) {
    EXPECT_DOUBLE_EQ(in.changes[m].reward_new, 1.0) << m;  // A-B-C-D stays reachable
    EXPECT_DOUBLE_EQ(in.changes[m].reward_old, old_reward[m]) << m;
    EXPECT_EQ(in.changes[m].dangerous, m < 3) << m;
  }
  // Hence I_G = 2p, 1.2p, 0.2p and I_C = -(0.75ε + {0, p/2, p}).
  const Indicators ind = ComputeIndicators(in);
  EXPECT_NEAR(ind.Gain(VolForm::kOptimistic), 0.6, 1e-12);
  EXPECT_NEAR(ind.Gain(VolForm::kRealistic), 0.36, 1e-12);
  EXPECT_NEAR(ind.Gain(VolForm::kPessimistic), 0.06, 1e-12);
  EXPECT_NEAR(ind.Cost(VolForm::kOptimistic), -0.075, 1e-12);
  EXPECT_NEAR(ind.Cost(VolForm::kRealistic), -0.225, 1e-12);
  EXPECT_NEAR(ind.Cost(VolForm::kPessimistic), -0.375, 1e-12);
}

TEST(EvaluateIndicatorInputs, UsesTheBelievedEnvironmentState) {
  models::DynamicBlockStacking believed;
  const QLearner q = OrderedPolicy(believed);
  believed.ApplyChange(4);  // the robot has seen B and C swap
  const IndicatorInputs in = EvaluateIndicatorInputs(believed, q, 0.3, 0.1, 0.99);
  EXPECT_DOUBLE_EQ(in.reward_old_unchanged, 0.6);
  EXPECT_DOUBLE_EQ(in.reward_new_unchanged, 1.0);
  EXPECT_DOUBLE_EQ(in.changes[3].reward_old, 1.0);  // swapping back restores the order
  EXPECT_EQ(believed.environment_state(), (std::vector<int>{0, 2, 1, 3}));  // untouched
}

TEST(OptimalReturn, IsOneAfterEveryChange) {
  models::DynamicBlockStacking env;
  EXPECT_DOUBLE_EQ(OptimalReturn(env, 0.99), 1.0);
  for (int m = 1; m <= env.num_changes(); ++m) {
    models::DynamicBlockStacking changed = env;
    changed.ApplyChange(m);
    EXPECT_DOUBLE_EQ(OptimalReturn(changed, 0.99), 1.0) << m;
  }
  EXPECT_THROW(OptimalReturn(env, 1.5), std::invalid_argument);
}

}  // namespace
}  // namespace sera::learning
