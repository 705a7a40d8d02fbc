// Value-of-learning runs on scripted timelines (the decision rule and the
// failure check), the baselines, the labels, and reproducibility.
#include "sera/learning/vol_experiment.h"

#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "sera/models/dynamic_block_stacking.h"

namespace sera::learning {
namespace {

// A test double with a fixed p̂_e that records what it is shown.
class FixedChangeModel final : public EnvironmentChangeModel {
 public:
  explicit FixedChangeModel(double p) : p_(p) {}
  std::string name() const override { return "fixed"; }
  void Observe(const EnvironmentTransition& t) override { outcomes.push_back(t.outcome); }
  double ChangeProbability() const override { return p_; }
  int num_observations() const override { return static_cast<int>(outcomes.size()); }
  std::unique_ptr<EnvironmentChangeModel> Clone() const override {
    return std::make_unique<FixedChangeModel>(*this);
  }
  std::vector<int> outcomes;

 private:
  double p_;
};

// Ten steps: A and B swap at step 2 (the policy's first pick falls), then at
// step 5 the blocks at positions 3 and 4 swap (the policy stacks A-B-D-C,
// 0.8 instead of 1, without a failure).
// The hand-derived costs below read |a_d|/|A| at the start state (3/4).
VolSettings Scripted() {
  VolSettings s;
  s.dangerous_share = DangerousShare::kStartState;
  s.steps = 10;
  s.scripted_changes = {0, 0, 1, 0, 0, 6, 0, 0, 0, 0};
  return s;
}

TEST(VolRun, NoLearningWaitsForTheFailureCheck) {
  const models::DynamicBlockStacking env;
  const VolRun run = RunVolWithModel(env, VolStrategy::kNever, nullptr, Scripted(), 1);
  EXPECT_EQ(run.decisions_to_learn, 0);
  EXPECT_EQ(run.forced_learnings, 1);
  for (int t = 0; t < 10; ++t) {
    const VolStep& st = run.steps[static_cast<std::size_t>(t)];
    EXPECT_FALSE(st.decided) << t;
    EXPECT_EQ(st.forced, t == 2) << t;
    EXPECT_EQ(st.execution_failure, t == 2) << t;
    EXPECT_EQ(st.policy_would_fail, t == 2) << t;
    // Never re-learning after step 5, the policy stays below the best.
    EXPECT_EQ(st.learning_needed, t == 2 || t >= 5) << t;
    EXPECT_EQ(st.learning_episodes > 0, t == 2) << t;
  }
  EXPECT_DOUBLE_EQ(run.steps[5].execution_reward, 0.8);
  EXPECT_DOUBLE_EQ(run.steps[4].execution_reward, 1.0);
  EXPECT_GE(run.steps[2].failures, 1);  // the execution's failure, plus those of learning
  EXPECT_EQ(run.failures, run.steps[2].failures);
  EXPECT_EQ(run.needed_steps, 6);
  EXPECT_DOUBLE_EQ(run.decision_accuracy, 0.4);
  EXPECT_DOUBLE_EQ(run.decision_accuracy_failure_label, 0.9);
  EXPECT_EQ(run.best_learning_step, -1);  // a baseline has no indicators
}

TEST(VolRun, RealisticLearnsOnceItHasSeenItsPolicyFallBehind) {
  const models::DynamicBlockStacking env;
  // p̂_e 0.05: 1.2 p - (0.075 + 0.5 p) < 0, so no change alone is worth learning.
  FixedChangeModel model(0.05);
  const VolRun run = RunVolWithModel(env, VolStrategy::kRealistic, &model, Scripted(), 1);
  for (int t = 0; t < 10; ++t) {
    const VolStep& st = run.steps[static_cast<std::size_t>(t)];
    EXPECT_EQ(st.decided, t == 6) << t;  // after seeing 0.8 at step 5
    EXPECT_EQ(st.forced, t == 2) << t;   // the failure check
    EXPECT_EQ(st.learning_needed, t == 2 || t == 5 || t == 6) << t;
    EXPECT_DOUBLE_EQ(st.change_probability, 0.05);
    const double net = st.indicators.Net(VolForm::kRealistic);
    EXPECT_EQ(net >= 0.0, t == 6) << t << " net " << net;
  }
  EXPECT_EQ(run.best_learning_step, 6);
  EXPECT_DOUBLE_EQ(run.decision_accuracy, 0.8);  // wrong only at steps 2 and 5
  // Every step's observation reached the model, the failure check's included.
  EXPECT_EQ(model.outcomes, Scripted().scripted_changes);
}

TEST(VolRun, RealisticWithALargeChangeProbabilityLearnsEveryStep) {
  const models::DynamicBlockStacking env;
  FixedChangeModel model(0.3);
  const VolRun run = RunVolWithModel(env, VolStrategy::kRealistic, &model, Scripted(), 1);
  EXPECT_EQ(run.decisions_to_learn, 10);
  EXPECT_EQ(run.forced_learnings, 0);
  EXPECT_EQ(run.execution_failures, 0);
  // The safety threshold makes it conservative: with ε_safety 0.2 the
  // indicators of a possible change (net 0.36 - 0.225 = 0.135) no longer
  // suffice; only the shortfall the robot has seen at step 5 does.
  VolSettings strict = Scripted();
  strict.safety = 0.2;
  FixedChangeModel again(0.3);
  const VolRun conservative = RunVolWithModel(env, VolStrategy::kRealistic, &again, strict, 1);
  EXPECT_EQ(conservative.decisions_to_learn, 1);
  EXPECT_TRUE(conservative.steps[6].decided);
  EXPECT_TRUE(conservative.steps[2].forced);
}

TEST(VolRun, AlwaysLearningLearnsEveryStepAndItsAccuracyIsTheNeededShare) {
  const models::DynamicBlockStacking env;
  const VolRun run = RunVolWithModel(env, VolStrategy::kAlways, nullptr, Scripted(), 1);
  EXPECT_EQ(run.decisions_to_learn, 10);
  EXPECT_EQ(run.forced_learnings, 0);
  EXPECT_EQ(run.needed_steps, 2);  // steps 2 and 5; learning restores the best policy
  EXPECT_DOUBLE_EQ(run.decision_accuracy, 0.2);
  for (const VolStep& st : run.steps) EXPECT_GT(st.learning_episodes, 0);
}

TEST(VolRun, SameSeedSameRunAndEveryStrategyMeetsTheSameChanges) {
  const models::DynamicBlockStacking env;
  VolSettings s;
  s.steps = 30;
  const VolRun a = RunVol(env, VolStrategy::kRealistic, ChangeModelKind::kNeural, s, 42);
  const VolRun b = RunVol(env, VolStrategy::kRealistic, ChangeModelKind::kNeural, s, 42);
  const VolRun c = RunVol(env, VolStrategy::kPessimistic, ChangeModelKind::kNeural, s, 42);
  const VolRun d = RunVol(env, VolStrategy::kAlways, ChangeModelKind::kNeural, s, 42);
  ASSERT_EQ(a.steps.size(), 30u);
  EXPECT_EQ(a.failures, b.failures);
  EXPECT_EQ(a.learning_episodes, b.learning_episodes);
  int changes = 0;
  for (std::size_t t = 0; t < a.steps.size(); ++t) {
    EXPECT_EQ(a.steps[t].change, b.steps[t].change);
    EXPECT_EQ(a.steps[t].decided, b.steps[t].decided);
    EXPECT_EQ(a.steps[t].change_probability, b.steps[t].change_probability);
    EXPECT_EQ(a.steps[t].change, c.steps[t].change);
    EXPECT_EQ(a.steps[t].change, d.steps[t].change);
    // The model sees the same transitions whatever the strategy does.
    EXPECT_EQ(a.steps[t].change_probability, c.steps[t].change_probability);
    changes += a.steps[t].change != 0;
  }
  EXPECT_GT(changes, 0);
  EXPECT_EQ(a.initial_learning_episodes, c.initial_learning_episodes);
  const VolRun other = RunVol(env, VolStrategy::kRealistic, ChangeModelKind::kNeural, s, 43);
  bool differs = false;
  for (std::size_t t = 0; t < a.steps.size(); ++t) differs = differs || other.steps[t].change != a.steps[t].change;
  EXPECT_TRUE(differs);  // another seed, other changes
}

TEST(VolRun, RepeatedRunsDoNotDependOnTheThreadCount) {
  const models::DynamicBlockStacking env;
  VolSettings s;
  s.steps = 20;
  const auto one = RunVolRepeated(env, VolStrategy::kOptimistic, ChangeModelKind::kMle, s, 4, 7, 1);
  const auto two = RunVolRepeated(env, VolStrategy::kOptimistic, ChangeModelKind::kMle, s, 4, 7, 2);
  ASSERT_EQ(one.size(), 4u);
  for (std::size_t i = 0; i < one.size(); ++i) {
    EXPECT_EQ(one[i].failures, two[i].failures) << i;
    EXPECT_EQ(one[i].decisions_to_learn, two[i].decisions_to_learn) << i;
    EXPECT_EQ(one[i].learning_episodes, two[i].learning_episodes) << i;
    EXPECT_EQ(one[i].decision_accuracy, two[i].decision_accuracy) << i;
  }
  const VolSummary summary = SummarizeVolRuns(one);
  EXPECT_EQ(summary.runs, 4);
  EXPECT_EQ(summary.failures.n, 4);
  EXPECT_LE(summary.decision_accuracy_pct.max, 100.0);
}

TEST(VolRun, RelearningFromScratchTakesEffect) {
  const models::DynamicBlockStacking env;
  VolSettings warm = Scripted();
  VolSettings fresh = Scripted();
  fresh.relearn_from_scratch = true;
  const VolRun w = RunVolWithModel(env, VolStrategy::kAlways, nullptr, warm, 3);
  const VolRun f = RunVolWithModel(env, VolStrategy::kAlways, nullptr, fresh, 3);
  // Warm: an unchanged environment needs only the convergence window.
  EXPECT_EQ(w.steps[0].learning_episodes, warm.converge_window);
  EXPECT_GT(f.steps[0].learning_episodes, warm.converge_window);
  EXPECT_GT(f.learning_episodes, w.learning_episodes);
}

TEST(VolSettings, InvalidSettingsAreRejectedByName) {
  const models::DynamicBlockStacking env;
  VolSettings s;
  std::string why;
  ASSERT_TRUE(s.IsValid(&why)) << why;
  s.steps = 0;
  EXPECT_FALSE(s.IsValid(&why));
  EXPECT_NE(why.find("steps"), std::string::npos);
  s = VolSettings{};
  s.change_probability = -0.1;
  EXPECT_THROW(RunVol(env, VolStrategy::kNever, ChangeModelKind::kMle, s, 1), std::invalid_argument);
  s = VolSettings{};
  s.converge_window = s.max_learning_episodes + 1;
  EXPECT_FALSE(s.IsValid(&why));
  EXPECT_NE(why.find("converge_window"), std::string::npos);
  s = VolSettings{};
  s.nn.hidden = 0;
  EXPECT_FALSE(s.IsValid(&why));
  EXPECT_NE(why.find("nn.hidden"), std::string::npos);
  s = Scripted();
  s.scripted_changes.pop_back();
  EXPECT_FALSE(s.IsValid(&why));
  s = Scripted();
  s.scripted_changes[3] = 7;  // M = 6
  EXPECT_THROW(RunVolWithModel(env, VolStrategy::kNever, nullptr, s, 1), std::invalid_argument);
  EXPECT_THROW(RunVolWithModel(env, VolStrategy::kRealistic, nullptr, Scripted(), 1),
               std::invalid_argument);  // VOL needs a model
  EXPECT_THROW(RunVolRepeated(env, VolStrategy::kNever, ChangeModelKind::kMle, Scripted(), 0, 1),
               std::invalid_argument);
  EXPECT_EQ(ParseVolStrategy("pessimistic"), VolStrategy::kPessimistic);
  EXPECT_FALSE(ParseVolStrategy("sometimes").has_value());
  EXPECT_EQ(ParseChangeModel("nn"), ChangeModelKind::kNeural);
}

TEST(InitialPolicyIndicatorInputs, TheLearnedPolicyGivesTheHandComputedInputs) {
  const models::DynamicBlockStacking env;
  // Three of the four first picks fail: 3/4 read at the start state, 1/4
  // (one dangerous action of four) under the default single reading.
  VolSettings start;
  start.dangerous_share = DangerousShare::kStartState;
  for (const IndicatorInputs& in : InitialPolicyIndicatorInputs(env, start, 3, 1)) {
    EXPECT_DOUBLE_EQ(in.dangerous_fraction, 0.75);
  }
  const auto inputs = InitialPolicyIndicatorInputs(env, VolSettings{}, 3, 1);
  ASSERT_EQ(inputs.size(), 3u);
  for (const IndicatorInputs& in : inputs) {
    EXPECT_DOUBLE_EQ(in.dangerous_fraction, 0.25);
    EXPECT_DOUBLE_EQ(in.reward_old_unchanged, 1.0);  // the learned policy is optimal
    ASSERT_EQ(in.changes.size(), 6u);
    for (int m = 0; m < 3; ++m) {
      EXPECT_TRUE(in.changes[m].dangerous);
      EXPECT_DOUBLE_EQ(in.changes[m].reward_old, -1.0);
    }
    for (int m = 3; m < 6; ++m) EXPECT_FALSE(in.changes[m].dangerous);
  }
}

}  // namespace
}  // namespace sera::learning
