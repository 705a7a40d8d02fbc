// SelfReflect and AlwaysRelearn on a scripted fake learner: the policy is
// the number of episodes learned, and its TC is read from a script.
#include "sera/learning/self_reflection.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

namespace sera::learning {
namespace {

class ScriptedLearner final : public ReflectiveLearner {
 public:
  // tc[v] is the TC of the policy after v learning episodes (tc[0]: the
  // policy before learning); the last entry holds afterwards. Every
  // `fail_every`-th episode fails; Converged() once `converge_after`
  // episodes have run since BeginLearning (0: never).
  ScriptedLearner(SituationReading reading, std::vector<double> tc, int fail_every = 0,
                  int converge_after = 0)
      : reading_(reading), tc_(std::move(tc)), fail_every_(fail_every),
        converge_after_(converge_after) {}

  void BeginLearning() override {
    since_begin_ = 0;
    ++begins;
  }
  EpisodeResult RunEpisode(Rng&) override {
    ++policy_;
    ++since_begin_;
    ++episodes_run;
    return {fail_every_ > 0 && episodes_run % fail_every_ == 0};
  }
  TaskExecution ExecuteGreedy() override {
    ++executions;
    // TC = c1 d^2 with the default c1 = 80 and t_s before t_sr.
    const double tc = tc_[std::min<std::size_t>(policy_, tc_.size() - 1)];
    TaskExecution run;
    run.reading = reading_;
    run.outcome.end_effector_m = {0.17, 0.0, 0.13};
    run.outcome.position_m = {0.0, 0.0, 0.3 + std::sqrt(tc / 80.0)};
    run.outcome.settling_time_s = 5.0;
    run.outcome.settled = true;
    run.outcome.performance = static_cast<double>(policy_);
    // An infinite entry scripts a flight that fails (TC = ∞).
    run.outcome.crashed = std::isinf(tc);
    if (run.outcome.crashed) run.outcome.position_m = {0.0, 0.0, 0.3};
    return run;
  }
  bool Converged() const override { return converge_after_ > 0 && since_begin_ >= converge_after_; }
  void ResetPolicy() override {
    policy_ = 0;
    ++resets;
  }
  void SavePolicy() override { saved_ = policy_; }
  void RestorePolicy() override { policy_ = saved_; }

  int policy() const { return policy_; }
  int episodes_run = 0;
  int executions = 0;
  int begins = 0;
  int resets = 0;

 private:
  SituationReading reading_;
  std::vector<double> tc_;
  int fail_every_;
  int converge_after_;
  int policy_ = 0;
  int saved_ = 0;
  int since_begin_ = 0;
};

constexpr SituationReading kOldSituation{0.0, 0.0, 0.0, 0.1848};  // α = 0.0499
constexpr SituationReading kNewSituation{0.0, 0.0, 0.0, 0.0};     // α = 1

SelfReflectionSettings Small() {
  SelfReflectionSettings s;
  s.episode_max_init = 10;  // α = 1 gives 30
  return s;
}

TEST(SelfReflect, KeepsThePolicyWhenTheSituationIsNotNew) {
  ScriptedLearner learner(kOldSituation, {2.0, 0.1});
  Rng rng(1);
  const ReflectionReport r = SelfReflect(learner, Small(), rng);
  EXPECT_FALSE(r.new_situation);
  EXPECT_NEAR(r.alpha, 0.0499, 5e-5);
  EXPECT_EQ(r.status, ReflectionStatus::kNotNew);
  EXPECT_EQ(r.episodes, 0);
  EXPECT_EQ(r.failures, 0);
  EXPECT_EQ(r.tc, 0.0);                 // TC := 0 (L187)
  EXPECT_NEAR(r.tc_before, 2.0, 1e-12);  // what the old policy scores, for reports
  EXPECT_EQ(r.episode_max, 10);
  EXPECT_EQ(learner.episodes_run, 0);
  EXPECT_EQ(learner.begins, 0);
  EXPECT_EQ(learner.executions, 1);
}

TEST(SelfReflect, AlphaAtTheThresholdIsNotNew) {
  // a = (0, 0, 0, 0) makes the argument 0, so α = 0.5 exactly.
  SelfReflectionSettings s = Small();
  s.necessity.a = {0.0, 0.0, 0.0, 0.0};
  ScriptedLearner learner(kOldSituation, {2.0});
  Rng rng(1);
  const ReflectionReport r = SelfReflect(learner, s, rng);
  EXPECT_EQ(r.alpha, 0.5);
  EXPECT_FALSE(r.new_situation);
  EXPECT_EQ(r.episodes, 0);
}

TEST(SelfReflect, StopsAtTheFirstCriterionAtOrBelowTheThreshold) {
  ScriptedLearner learner(kNewSituation, {2.0, 1.5, 1.2, 0.9, 0.69, 0.5, 0.1}, /*fail_every=*/2);
  Rng rng(1);
  const ReflectionReport r = SelfReflect(learner, Small(), rng);
  EXPECT_TRUE(r.new_situation);
  EXPECT_EQ(r.alpha, 1.0);
  EXPECT_EQ(r.episode_max, 30);
  EXPECT_EQ(r.status, ReflectionStatus::kFinished);
  EXPECT_EQ(r.episodes, 4);
  EXPECT_EQ(r.failures, 2);
  EXPECT_NEAR(r.tc, 0.69, 1e-12);
  EXPECT_LE(r.tc, Small().termination.tc_threshold);
  EXPECT_NEAR(r.tc_before, 2.0, 1e-12);
  ASSERT_EQ(r.tc_history.size(), 4u);
  EXPECT_EQ(r.tc_history.back().episode, 4);
  EXPECT_EQ(learner.policy(), 4);  // the policy that met TC_th is deployed
  EXPECT_EQ(r.deployed.outcome.performance, 4.0);
}

TEST(SelfReflect, ChecksEveryNthEpisode) {
  SelfReflectionSettings s = Small();
  s.tc_check_every = 3;
  ScriptedLearner learner(kNewSituation, {2.0, 1.5, 1.2, 0.9, 0.69, 0.5, 0.1});
  Rng rng(1);
  const ReflectionReport r = SelfReflect(learner, s, rng);
  EXPECT_EQ(r.episodes, 6);
  EXPECT_NEAR(r.tc, 0.1, 1e-12);
  ASSERT_EQ(r.tc_history.size(), 2u);
  EXPECT_EQ(r.tc_history[0].episode, 3);
}

TEST(SelfReflect, ExhaustionWithinTheMaximumIsStableButNotFinished) {
  // Best 0.8 after 5 episodes, then worse: deploys that one.
  ScriptedLearner learner(kNewSituation, {2.0, 1.5, 1.2, 1.0, 0.9, 0.8, 0.85, 0.9});
  Rng rng(1);
  const ReflectionReport r = SelfReflect(learner, Small(), rng);
  EXPECT_EQ(r.episodes, 30);
  EXPECT_EQ(r.status, ReflectionStatus::kStable);
  EXPECT_NEAR(r.tc, 0.8, 1e-12);
  EXPECT_GT(r.tc, Small().termination.tc_threshold);
  EXPECT_LE(r.tc, Small().termination.tc_threshold_max);
  EXPECT_EQ(learner.policy(), 5);
  EXPECT_EQ(r.deployed.outcome.performance, 5.0);
}

TEST(SelfReflect, ExhaustionAboveTheMaximumIsUnstable) {
  ScriptedLearner learner(kNewSituation, {3.0, 1.5, 1.2});
  Rng rng(1);
  const ReflectionReport r = SelfReflect(learner, Small(), rng);
  EXPECT_EQ(r.status, ReflectionStatus::kUnstable);
  EXPECT_NEAR(r.tc, 1.2, 1e-12);
}

TEST(SelfReflect, KeepsTheOldPolicyWhenLearningNeverBeatsIt) {
  ScriptedLearner learner(kNewSituation, {0.9, 1.5, 1.2});
  Rng rng(1);
  const ReflectionReport r = SelfReflect(learner, Small(), rng);
  EXPECT_EQ(r.status, ReflectionStatus::kStable);
  EXPECT_NEAR(r.tc, 0.9, 1e-12);
  EXPECT_EQ(learner.policy(), 0);
}

TEST(SelfReflect, StopsWhenTheLearnerHasConverged) {
  ScriptedLearner learner(kNewSituation, {2.0, 1.5, 1.2, 1.0, 0.9, 0.8, 0.1},
                          /*fail_every=*/0, /*converge_after=*/3);
  Rng rng(1);
  const ReflectionReport r = SelfReflect(learner, Small(), rng);
  EXPECT_TRUE(r.converged);
  EXPECT_EQ(r.episodes, 3);
  EXPECT_EQ(r.status, ReflectionStatus::kUnstable);  // best TC 1.0 > 0.95
  EXPECT_EQ(learner.begins, 1);
}

TEST(SelfReflect, FreshRelearningResetsThePolicy) {
  SelfReflectionSettings s = Small();
  s.relearn_fresh = true;
  ScriptedLearner learner(kNewSituation, {2.0, 0.5});
  Rng rng(1);
  const ReflectionReport r = SelfReflect(learner, s, rng);
  EXPECT_EQ(learner.resets, 1);
  EXPECT_EQ(r.status, ReflectionStatus::kFinished);
}

TEST(SelfReflect, MaximumEpisodesFollowAlpha) {
  // ΔC_Q = 0.3 m: x = -2 + 1 + 0.0541, α = 0.280 < 0.5 -> not new; with α_th 0.2 new.
  SelfReflectionSettings s;
  s.episode_max_init = 100;
  s.necessity.alpha_threshold = 0.2;
  ScriptedLearner learner({0.0, 0.0, 0.3, 0.1848}, {2.0, 0.1});
  Rng rng(1);
  const ReflectionReport r = SelfReflect(learner, s, rng);
  EXPECT_TRUE(r.new_situation);
  EXPECT_EQ(r.episode_max, std::llround(100 * (1 + 2 * r.alpha)));
  EXPECT_EQ(r.episodes, 1);
}

TEST(SelfReflect, InvalidSettingsThrowNamingTheField) {
  ScriptedLearner learner(kNewSituation, {2.0});
  Rng rng(1);
  SelfReflectionSettings s = Small();
  s.termination.tc_threshold = 0.99;
  try {
    SelfReflect(learner, s, rng);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("tc_threshold"), std::string::npos);
  }
  s = Small();
  s.tc_check_every = 0;
  EXPECT_THROW(SelfReflect(learner, s, rng), std::invalid_argument);
  s = Small();
  s.necessity.alpha_threshold = 1.01;
  EXPECT_THROW(SelfReflect(learner, s, rng), std::invalid_argument);
  EXPECT_THROW(AlwaysRelearn(learner, Small(), 0, rng), std::invalid_argument);
  EXPECT_EQ(learner.episodes_run, 0);
}

TEST(AlwaysRelearn, IgnoresTheCriterionAndRunsToConvergence) {
  ScriptedLearner learner(kOldSituation, {2.0, 0.1}, /*fail_every=*/3, /*converge_after=*/7);
  Rng rng(1);
  const ReflectionReport r = AlwaysRelearn(learner, Small(), 30, rng);
  EXPECT_TRUE(r.new_situation);  // it always re-learns, even at α = 0.05
  EXPECT_EQ(r.episodes, 7);
  EXPECT_EQ(r.failures, 2);
  EXPECT_TRUE(r.converged);
  EXPECT_NEAR(r.tc, 0.1, 1e-12);
  EXPECT_EQ(r.status, ReflectionStatus::kFinished);
}

TEST(AlwaysRelearn, StopsAtTheCap) {
  ScriptedLearner learner(kOldSituation, {2.0, 1.0});
  Rng rng(1);
  const ReflectionReport r = AlwaysRelearn(learner, Small(), 25, rng);
  EXPECT_EQ(r.episodes, 25);
  EXPECT_FALSE(r.converged);
  EXPECT_EQ(r.status, ReflectionStatus::kUnstable);
}

constexpr double kCrash = std::numeric_limits<double>::infinity();

// Issue 23, item 3: every flight of a change is a cost.
TEST(MissionCost, AKeptPolicyThatCrashesIsADeployedFailure) {
  ScriptedLearner learner(kOldSituation, {kCrash});  // α = 0.05: kept, and its flight fails
  Rng rng(1);
  const ReflectionReport r = SelfReflect(learner, Small(), rng);
  ASSERT_FALSE(r.new_situation);
  const MissionCost c = CostOf(r);
  EXPECT_EQ(c.episodes, 0);
  EXPECT_EQ(c.learning_failures, 0);
  EXPECT_EQ(c.monitoring_flights, 1);   // the flight α was read from
  EXPECT_EQ(c.monitoring_failures, 1);  // ... crashed
  EXPECT_EQ(c.deployed_flights, 1);
  EXPECT_EQ(c.deployed_failures, 1);    // and the kept policy flies the task and crashes
  EXPECT_EQ(c.flights(), 2);
  EXPECT_EQ(c.failures(), 2);
}

TEST(MissionCost, AReflectionCountsEveryTcFlightAndItsFailures) {
  // Monitor TC 9; after episode 1 TC 5, after 2 a crash, after 3 TC 0.5 <= 0.7.
  ScriptedLearner learner(kNewSituation, {9.0, 5.0, kCrash, 0.5}, /*fail_every=*/2);
  Rng rng(1);
  const ReflectionReport r = SelfReflect(learner, Small(), rng);
  ASSERT_EQ(r.status, ReflectionStatus::kFinished);
  const MissionCost c = CostOf(r);
  EXPECT_EQ(c.episodes, 3);
  EXPECT_EQ(c.learning_failures, 1);    // episode 2
  EXPECT_EQ(c.monitoring_flights, 4);   // the monitor and three TC checks
  EXPECT_EQ(c.monitoring_failures, 1);  // the check after episode 2
  EXPECT_EQ(c.deployed_failures, 0);
  EXPECT_EQ(c.flights(), 3 + 4 + 1);
  EXPECT_EQ(c.failures(), 2);
  EXPECT_EQ(learner.executions, 4);     // every counted monitoring flight was flown
}

TEST(MissionCost, AlwaysRelearningFliesNoMonitorButItsDeployedPolicy) {
  ScriptedLearner learner(kOldSituation, {0.5, 0.5, 0.5, kCrash}, /*fail_every=*/0, /*converge_after=*/3);
  Rng rng(1);
  const ReflectionReport r = AlwaysRelearn(learner, Small(), 100, rng);
  const MissionCost c = CostOf(r);
  EXPECT_EQ(c.episodes, 3);
  EXPECT_EQ(c.monitoring_flights, 0);
  EXPECT_EQ(c.deployed_failures, 1);  // the converged policy crashes
  EXPECT_EQ(c.failures(), 1);
}

TEST(MissionCost, SumsOverChanges) {
  MissionCost a{1, 2, 3, 4, 1, 0}, b{10, 20, 30, 40, 1, 1};
  a += b;
  EXPECT_EQ(a.episodes, 11);
  EXPECT_EQ(a.learning_failures, 22);
  EXPECT_EQ(a.monitoring_flights, 33);
  EXPECT_EQ(a.monitoring_failures, 44);
  EXPECT_EQ(a.deployed_flights, 2);
  EXPECT_EQ(a.deployed_failures, 1);
  EXPECT_EQ(a.flights(), 11 + 33 + 2);
  EXPECT_EQ(a.failures(), 22 + 44 + 1);
}

TEST(RelearnUntilTc, LearnsWhereSelfReflectionWouldKeep) {
  ScriptedLearner learner(kOldSituation, {9.0, 0.5});
  Rng rng(1);
  const ReflectionReport r = RelearnUntilTc(learner, Small(), rng);
  EXPECT_TRUE(r.new_situation);
  EXPECT_LT(r.alpha, Small().necessity.alpha_threshold);  // α is still read
  EXPECT_EQ(r.episodes, 1);
  EXPECT_EQ(r.status, ReflectionStatus::kFinished);
}

TEST(SelfReflect, AFixedBudgetReplacesTheMaximumEpisodes) {
  SelfReflectionSettings s = Small();  // (2.6) at α = 1 gives 30
  s.episode_max_fixed = 3;
  ScriptedLearner learner(kNewSituation, {9.0});  // never meets TC_th
  Rng rng(1);
  const ReflectionReport r = SelfReflect(learner, s, rng);
  EXPECT_EQ(r.episode_max, 3);
  EXPECT_EQ(r.episodes, 3);
  s.episode_max_fixed = -1;
  EXPECT_THROW(SelfReflect(learner, s, rng), std::invalid_argument);
}

}  // namespace
}  // namespace sera::learning
