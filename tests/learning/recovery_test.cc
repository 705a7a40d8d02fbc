#include "sera/learning/recovery.h"

#include <deque>
#include <set>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "sera/learning/run_loop.h"
#include "sera/learning/self_recoverable_learner.h"
#include "sera/models/block_stacking.h"
#include "sera/models/maze.h"
#include "sera/models/maze_designs.h"

namespace sera::learning {
namespace {

TEST(ChooseRecoveryState, HighestPriorityFirstThenNearest) {
  // Eq. (4.6): max θ; among the two 4s the one fewer steps back (index 3).
  EXPECT_EQ(ChooseRecoveryState(std::vector<int>{2, 4, 3, 4, 1}), 3);
  EXPECT_EQ(ChooseRecoveryState(std::vector<int>{4, 0}), 0);
  EXPECT_EQ(ChooseRecoveryState(std::vector<int>{1, 1, 1}), 2);  // stay if nothing is better
  EXPECT_EQ(ChooseRecoveryState(std::vector<int>{3}), 0);
  EXPECT_EQ(ChooseRecoveryState(std::vector<int>{5, 2, 2, 3}), 0);
}

TEST(DangerousActions, SafeActionsAndPriorityAreEquations43To45) {
  DangerousActions d(3);
  EXPECT_EQ(d.recovery_priority(0, 0xF), 4);
  d.Record(0, 1);
  d.Record(0, 3);
  d.Record(0, 3);
  EXPECT_TRUE(d.is_dangerous(0, 3));
  EXPECT_FALSE(d.is_dangerous(0, 0));
  EXPECT_EQ(d.dangerous_actions(0), 0b1010u);
  EXPECT_EQ(d.safe_actions(0, 0xF), 0b0101u);
  EXPECT_EQ(d.recovery_priority(0, 0xF), 2);
  EXPECT_EQ(d.recovery_priority(0, 0b0011), 1);  // only available actions count
  EXPECT_EQ(d.size(), 2);
  d.Clear();
  EXPECT_EQ(d.size(), 0);
}

TEST(RecoveryHistory, KeepsTheLastNStatesAndTheStepsBetweenThem) {
  RecoveryHistory h(3);
  h.Begin(10, 0xF);
  EXPECT_EQ(h.size(), 1);
  EXPECT_EQ(h.state(0), 10);
  for (int s = 10; s < 15; ++s) h.Record({s, s % 4, s + 1}, static_cast<ActionMask>(s + 1));
  ASSERT_EQ(h.size(), 3);
  EXPECT_EQ(h.state(0), 13);
  EXPECT_EQ(h.state(1), 14);
  EXPECT_EQ(h.state(2), 15);
  EXPECT_EQ(h.available(0), 13u);
  ASSERT_EQ(h.steps().size(), 2u);
  EXPECT_EQ(h.steps()[0].state, 13);
  EXPECT_EQ(h.steps()[1].next_state, 15);
  h.TruncateTo(0);
  EXPECT_EQ(h.size(), 1);
  EXPECT_EQ(h.state(0), 13);
  EXPECT_EQ(h.available(0), 13u);
  EXPECT_THROW(h.TruncateTo(1), std::logic_error);
  EXPECT_THROW(RecoveryHistory(0), std::invalid_argument);
}

TEST(RecoveryHistory, SlidingWindowMatchesAReferenceDeque) {
  for (int n : {1, 2, 5}) {
    RecoveryHistory h(n);
    std::deque<int> reference{0};
    h.Begin(0, 0);
    for (int s = 0; s < 1000; ++s) {
      h.Record({s, 0, s + 1}, static_cast<ActionMask>(s + 1));
      reference.push_back(s + 1);
      if (static_cast<int>(reference.size()) > n) reference.pop_front();
      if (s % 97 == 0 && h.size() > 1) {  // an occasional recovery
        h.TruncateTo(h.size() - 2);
        reference.pop_back();
        h.Record({reference.back(), 0, s + 1}, static_cast<ActionMask>(s + 1));
        reference.push_back(s + 1);
      }
      ASSERT_EQ(h.size(), static_cast<int>(reference.size()));
      for (int i = 0; i < h.size(); ++i) {
        ASSERT_EQ(h.state(i), reference[static_cast<std::size_t>(i)]);
        ASSERT_EQ(h.available(i), static_cast<ActionMask>(reference[static_cast<std::size_t>(i)]));
      }
    }
  }
}

// The seed's Figure 4.3 on the block-stacking environment: the robot at
// A-C-B places D on B (a failure). With N = 4 it may go back to A-C, A or the
// empty stack; θ decides.
TEST(SelfRecoverableLearner, MsrChoosesTheRecoveryStateOfEquation46) {
  models::BlockStacking env(models::BlockStackingConfig::Chapter4());
  SelfRecoverableLearner msr(env.num_states(), 4, QLearningParams::Blocks(),
                             SrrOptions::MultiStateRecovery(4));
  // Failures learned earlier: B, C or D first, and D on A.
  msr.Learn(0, 1, env.Simulate(0, 1), 0xF);
  msr.Learn(0, 2, env.Simulate(0, 2), 0xF);
  msr.Learn(0, 3, env.Simulate(0, 3), 0xF);
  const int a = env.StateOf({0});
  msr.Learn(a, 3, env.Simulate(a, 3), env.available_actions(a));
  env.Reset();
  msr.BeginEpisode(env.state(), env.available_actions(env.state()));
  for (int block : {0, 2, 1}) {  // A, C, B
    const int s = env.state();
    const models::StepResult r = env.Step(block);
    ASSERT_FALSE(r.failure);
    msr.Learn(s, block, r, env.available_actions(r.next_state));
  }
  const int acb = env.state();
  const models::StepResult fail = env.Step(3);
  ASSERT_TRUE(fail.failure);
  msr.Learn(acb, 3, fail, env.available_actions(acb));
  // θ: empty 1 (only A), A 2 (B, C), A-C 2 (B, D), A-C-B 0 (D failed).
  EXPECT_EQ(RecoveryPriorities(msr.history(), msr.dangerous()), (std::vector<int>{1, 2, 2, 0}));
  const int target = msr.RecoveryTarget();
  EXPECT_EQ(target, 2);  // A-C: as good as A and one step nearer
  EXPECT_EQ(models::GoToRecordedState(env, msr.history().steps(), target), 1);
  msr.Recovered(target);
  EXPECT_EQ(env.StateLabel(env.state()), "A-C");
  EXPECT_EQ(msr.history().size(), 3);

  // Once D on A-C is known dangerous too, A (2) beats A-C (1).
  const models::StepResult ok = env.Step(3);  // A-C-D stands
  ASSERT_FALSE(ok.failure);
  env.StepBack({env.StateOf({0, 2}), 3, ok.next_state});
  msr.Learn(env.StateOf({0, 2}), 3, models::StepResult{env.StateOf({0, 2}), -1.0, true, false, false},
            env.available_actions(env.StateOf({0, 2})));
  EXPECT_EQ(RecoveryPriorities(msr.history(), msr.dangerous()), (std::vector<int>{1, 2, 1}));
  EXPECT_EQ(msr.RecoveryTarget(), 1);
}

// Counts failures by (state, action) while forwarding to a maze.
class FailureLog {
 public:
  explicit FailureLog(models::Maze maze) : maze_(std::move(maze)) {}
  int state() const { return maze_.state(); }
  int start_state() const { return maze_.start_state(); }
  int num_states() const { return maze_.num_states(); }
  ActionMask available_actions(int s) const { return maze_.available_actions(s); }
  void Reset() { maze_.Reset(); }
  bool StepBack(const models::SafeStep& step) { return maze_.StepBack(step); }
  models::StepResult Simulate(int s, int a) const { return maze_.Simulate(s, a); }
  models::StepResult Step(int a) {
    const int s = maze_.state();
    const models::StepResult r = maze_.Step(a);
    if (r.failure && !failures_.insert({s, a}).second) ++repeated_;
    return r;
  }
  int repeated() const { return repeated_; }
  int distinct() const { return static_cast<int>(failures_.size()); }

 private:
  models::Maze maze_;
  std::set<std::pair<int, int>> failures_;
  int repeated_ = 0;
};

int RepeatedFailures(const SrrOptions& options, std::uint64_t seed) {
  FailureLog env(models::Maze::Parse(models::kMaze11Text, "maze11"));
  SelfRecoverableLearner learner(env.num_states(), 4, QLearningParams::Maze(), options);
  Rng rng(seed);
  RunCounts counts;
  for (int e = 0; e < 400; ++e) {
    env.Reset();
    CountEpisodeEnd(RunEpisode(env, learner, 600, rng, counts), counts);
  }
  EXPECT_GT(env.distinct(), 20);
  return env.repeated();
}

TEST(SelfRecoverableLearner, FailurePreventionNeverRepeatsARecordedFailure) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    EXPECT_EQ(RepeatedFailures(SrrOptions::FailurePrevention(), seed), 0);
    EXPECT_EQ(RepeatedFailures(SrrOptions::SelfRecoverableReset(3), seed), 0);
    // Without FP, exploration does run into known walls again.
    EXPECT_GT(RepeatedFailures(SrrOptions::Standard(), seed), 0);
    EXPECT_GT(RepeatedFailures(SrrOptions::MultiStateRecovery(3), seed), 0);
  }
}

}  // namespace
}  // namespace sera::learning
