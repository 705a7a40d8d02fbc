#include "sera/models/block_stacking.h"

#include <stdexcept>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace sera::models {
namespace {

constexpr int kA = 0, kB = 1, kC = 2, kD = 3;

// Places blocks in order from the start; returns the last step's result.
StepResult Stack(BlockStacking& env, std::initializer_list<int> blocks) {
  env.Reset();
  StepResult r;
  for (int b : blocks) r = env.Step(b);
  return r;
}

TEST(BlockStacking, EnumeratesEveryPartialStack) {
  const BlockStacking env(BlockStackingConfig::Chapter4());
  // 1 + 4 + 4*3 + 4*3*2 + 4! stacks of distinct blocks.
  EXPECT_EQ(env.num_states(), 65);
  EXPECT_EQ(env.num_actions(), 4);
  EXPECT_EQ(env.StateLabel(env.start_state()), "empty");
  EXPECT_EQ(env.StateLabel(env.StateOf({kA, kC, kB})), "A-C-B");
  EXPECT_EQ(env.available_actions(env.start_state()), 0xFu);
  EXPECT_EQ(env.available_actions(env.StateOf({kA, kC})), (1u << kB) | (1u << kD));
}

TEST(BlockStacking, RulesOfSection461) {
  BlockStacking env(BlockStackingConfig::Chapter4());
  // (1) A at the bottom: anything else first falls, and so does A on a block.
  for (int b : {kB, kC, kD}) {
    const StepResult r = Stack(env, {b});
    EXPECT_TRUE(r.failure) << b;
    EXPECT_DOUBLE_EQ(r.reward, -1.0);
    EXPECT_EQ(env.state(), env.start_state());  // the falling block is taken away
  }
  EXPECT_FALSE(env.BreaksRule(env.StateOf({}), kA));
  // (2) D directly on C: D on A falls, D on A-C stands.
  EXPECT_TRUE(Stack(env, {kA, kD}).failure);
  EXPECT_FALSE(Stack(env, {kA, kC, kD}).failure);
  // (3) D never on B: A-C-B then D is the seed's Figure 4.3 failure.
  const StepResult r = Stack(env, {kA, kC, kB, kD});
  EXPECT_TRUE(r.failure);
  EXPECT_EQ(env.StateLabel(env.state()), "A-C-B");
  EXPECT_FALSE(Stack(env, {kA, kB, kC}).failure);
}

TEST(BlockStacking, OnlyABCDIsTheGoal) {
  BlockStacking env(BlockStackingConfig::Chapter4());
  StepResult r = Stack(env, {kA, kB, kC, kD});
  EXPECT_TRUE(r.terminal);
  EXPECT_TRUE(r.goal);
  EXPECT_DOUBLE_EQ(r.reward, 1.0);
  r = Stack(env, {kA, kC, kD, kB});  // breaks no rule, but is not the goal
  EXPECT_FALSE(r.failure);
  EXPECT_TRUE(r.terminal);
  EXPECT_FALSE(r.goal);
  EXPECT_DOUBLE_EQ(r.reward, 0.0);
  EXPECT_DOUBLE_EQ(Stack(env, {kA, kB}).reward, 0.0);
  EXPECT_EQ(ShortestPathLength(env), 4);
}

TEST(BlockStacking, PickingAStackedBlockIsRejected) {
  BlockStacking env(BlockStackingConfig::Chapter4());
  env.Step(kA);
  EXPECT_THROW(env.Step(kA), std::invalid_argument);
  EXPECT_EQ(env.StateLabel(env.state()), "A");
}

TEST(BlockStacking, Chapter3OrdersAreData) {
  BlockStacking env(BlockStackingConfig::Chapter3());
  EXPECT_DOUBLE_EQ(Stack(env, {kA, kB, kC, kD}).reward, 1.0);
  EXPECT_DOUBLE_EQ(Stack(env, {kA, kB, kD, kC}).reward, 0.8);
  EXPECT_DOUBLE_EQ(Stack(env, {kA, kC, kB, kD}).reward, 0.6);
  EXPECT_DOUBLE_EQ(Stack(env, {kA, kD, kC, kB}).reward, 0.4);
  EXPECT_FALSE(Stack(env, {kA, kD, kC, kB}).goal);
  EXPECT_DOUBLE_EQ(Stack(env, {kA, kD, kB, kC}).reward, 0.0);  // unlisted order
  EXPECT_TRUE(Stack(env, {kB}).failure);                         // A not at the bottom
  EXPECT_FALSE(Stack(env, {kA, kD}).failure);                    // ch. 4's D-on-C rule is off
}

TEST(BlockStacking, SwappedPickPositionsChangeWhatAnActionPicks) {
  BlockStacking env(BlockStackingConfig::Chapter4());
  env.SwapPickPositions(0, 1);  // B now waits at position 0, A at position 1
  EXPECT_EQ(env.BlockAt(0), kB);
  EXPECT_TRUE(env.Step(0).failure);  // picks B: not at the bottom
  EXPECT_FALSE(env.Step(1).failure);
  EXPECT_EQ(env.StateLabel(env.state()), "A");
  EXPECT_EQ(env.available_actions(env.state()), 0b1101u);  // position 1 is empty now
  EXPECT_THROW(env.SwapPickPositions(0, 4), std::invalid_argument);
}

TEST(BlockStacking, StepBackReturnsTheTopBlock) {
  BlockStacking env(BlockStackingConfig::Chapter4());
  const int a = env.Step(kA).next_state;
  const int ab = env.Step(kB).next_state;
  EXPECT_FALSE(env.StepBack({env.start_state(), kA, ab}));  // would remove two blocks
  EXPECT_TRUE(env.StepBack({a, kB, ab}));
  EXPECT_EQ(env.state(), a);
  EXPECT_EQ(GoToRecordedState(env, std::vector<SafeStep>{{0, kA, a}}, 0), 1);
  EXPECT_EQ(env.state(), env.start_state());
}

TEST(BlockStacking, InvalidConfigsNameTheField) {
  BlockStackingConfig c = BlockStackingConfig::Chapter4();
  c.rules.push_back({BlockRule::Kind::kNeverDirectlyOn, 3, 7});
  std::string why;
  EXPECT_FALSE(c.IsValid(&why));
  EXPECT_THAT(why, ::testing::HasSubstr("rules[3].other"));
  EXPECT_THROW(BlockStacking{c}, std::invalid_argument);
  c = BlockStackingConfig::Chapter4();
  c.order_rewards.push_back({{0, 1, 1, 3}, 0.5});
  EXPECT_FALSE(c.IsValid(&why));
  EXPECT_THAT(why, ::testing::HasSubstr("order_rewards[1].order"));
  c = BlockStackingConfig::Chapter4();
  c.num_blocks = 9;
  EXPECT_FALSE(c.IsValid(&why));
  EXPECT_THAT(why, ::testing::HasSubstr("num_blocks: expected 2..6"));
}

}  // namespace
}  // namespace sera::models
