#include "sera/models/dynamic_block_stacking.h"

#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

namespace sera::models {
namespace {

constexpr int kBlockA = 0, kBlockB = 1, kBlockC = 2, kBlockD = 3;

// Picks positions in order from the start; returns the last step's result.
StepResult Pick(DynamicBlockStacking& env, std::initializer_list<int> positions) {
  env.Reset();
  StepResult r;
  for (int p : positions) r = env.Step(p);
  return r;
}

TEST(DynamicBlockStacking, TheOpponentsActionsAreTheSixSwaps) {
  const DynamicBlockStacking env;
  ASSERT_EQ(env.num_changes(), 6);
  const std::pair<int, int> expected[] = {{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3}};
  for (int m = 1; m <= 6; ++m) {
    EXPECT_EQ(env.swapped_positions(m), expected[m - 1]) << m;
  }
  EXPECT_EQ(env.ChangeLabel(1), "swap positions 1 and 2");
  EXPECT_EQ(env.ChangeLabel(6), "swap positions 3 and 4");
  EXPECT_THROW(env.swapped_positions(0), std::invalid_argument);
  EXPECT_THROW(env.swapped_positions(7), std::invalid_argument);
  EXPECT_EQ(env.environment_state(), (std::vector<int>{kBlockA, kBlockB, kBlockC, kBlockD}));
}

TEST(DynamicBlockStacking, RewardsOfSection361) {
  DynamicBlockStacking env;
  EXPECT_DOUBLE_EQ(Pick(env, {0, 1, 2, 3}).reward, 1.0);  // A-B-C-D
  EXPECT_TRUE(Pick(env, {0, 1, 2, 3}).goal);
  EXPECT_DOUBLE_EQ(Pick(env, {0, 1, 3, 2}).reward, 0.8);  // A-B-D-C
  EXPECT_DOUBLE_EQ(Pick(env, {0, 2, 1, 3}).reward, 0.6);  // A-C-B-D
  EXPECT_DOUBLE_EQ(Pick(env, {0, 3, 2, 1}).reward, 0.4);  // A-D-C-B
  EXPECT_DOUBLE_EQ(Pick(env, {0, 3, 1, 2}).reward, 0.0);  // A-D-B-C: any other order
  EXPECT_DOUBLE_EQ(Pick(env, {0, 1}).reward, 0.0);        // a move
  const StepResult fall = Pick(env, {2});                 // C at the bottom
  EXPECT_TRUE(fall.failure);
  EXPECT_DOUBLE_EQ(fall.reward, -1.0);
  EXPECT_DOUBLE_EQ(env.failure_reward(), -1.0);
}

TEST(DynamicBlockStacking, ASwapChangesWhatTheSamePicksStack) {
  DynamicBlockStacking env;
  env.ApplyChange(4);  // positions 2 and 3: B <-> C
  EXPECT_EQ(env.environment_state(), (std::vector<int>{kBlockA, kBlockC, kBlockB, kBlockD}));
  EXPECT_DOUBLE_EQ(Pick(env, {0, 1, 2, 3}).reward, 0.6);  // now A-C-B-D
  env.ApplyChange(1);  // positions 1 and 2: A <-> C
  EXPECT_TRUE(Pick(env, {0}).failure);                     // C first
  EXPECT_EQ(env.ActionLabel(0), "pick from position 1");
  EXPECT_THROW(env.ApplyChange(0), std::invalid_argument);
}

TEST(DynamicBlockStacking, SetsAndEncodesTheEnvironmentState) {
  DynamicBlockStacking env;
  env.SetEnvironmentState({kBlockD, kBlockC, kBlockA, kBlockB});
  EXPECT_EQ(env.environment_state(), (std::vector<int>{kBlockD, kBlockC, kBlockA, kBlockB}));
  EXPECT_EQ(env.blocks().BlockAt(2), kBlockA);
  EXPECT_THROW(env.SetEnvironmentState({kBlockA, kBlockA, kBlockB, kBlockC}), std::invalid_argument);
  EXPECT_THROW(env.SetEnvironmentState({kBlockA, kBlockB, kBlockC}), std::invalid_argument);
  const std::vector<double> f = env.EnvironmentFeatures({kBlockB, kBlockA, kBlockC, kBlockD});
  ASSERT_EQ(f.size(), 16u);
  double sum = 0.0;
  for (double v : f) sum += v;
  EXPECT_DOUBLE_EQ(sum, 4.0);
  EXPECT_DOUBLE_EQ(f[0 * 4 + kBlockB], 1.0);
  EXPECT_DOUBLE_EQ(f[1 * 4 + kBlockA], 1.0);
  EXPECT_DOUBLE_EQ(f[3 * 4 + kBlockD], 1.0);
}

TEST(DynamicBlockStacking, IdentifiesTheChangeBetweenTwoStates) {
  DynamicBlockStacking env;
  const std::vector<int> start = env.environment_state();
  EXPECT_EQ(IdentifyChange(env, start, start), 0);
  for (int m = 1; m <= env.num_changes(); ++m) {
    DynamicBlockStacking copy = env;
    copy.ApplyChange(m);
    EXPECT_EQ(IdentifyChange(env, start, copy.environment_state()), m);
  }
  // Two swaps are not one change.
  EXPECT_EQ(IdentifyChange(env, start, {kBlockB, kBlockA, kBlockD, kBlockC}), -1);
  EXPECT_EQ(env.environment_state(), start);  // untouched
}

TEST(DynamicBlockStacking, CloneKeepsTheEnvironmentState) {
  DynamicBlockStacking env;
  env.ApplyChange(3);
  std::unique_ptr<ChangingEnvironment> copy = env.CloneChanging();
  EXPECT_EQ(copy->environment_state(), env.environment_state());
  copy->ApplyChange(3);
  EXPECT_NE(copy->environment_state(), env.environment_state());
}

}  // namespace
}  // namespace sera::models
