#include "sera/learning/q_learning.h"

#include <array>
#include <cmath>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "sera/learning/run_loop.h"
#include "sera/learning/self_recoverable_learner.h"
#include "sera/models/maze.h"
#include "sera/models/maze_designs.h"

namespace sera::learning {
namespace {

TEST(QLearningParams, SeedDefaultsAreValidAndBadValuesNamed) {
  EXPECT_TRUE(QLearningParams::Maze().IsValid(nullptr));
  EXPECT_DOUBLE_EQ(QLearningParams::Maze().alpha, 0.5);
  EXPECT_DOUBLE_EQ(QLearningParams::Blocks().alpha, 0.2);
  QLearningParams p;
  p.alpha = 0.0;
  std::string why;
  EXPECT_FALSE(p.IsValid(&why));
  EXPECT_EQ(why, "alpha: expected (0, 1], got 0");
  p = {};
  p.epsilon = 1.5;
  EXPECT_FALSE(p.IsValid(&why));
  EXPECT_EQ(why, "epsilon: expected [0, 1], got 1.5");
  p = {};
  p.gamma = std::nan("");
  EXPECT_FALSE(p.IsValid(&why));
  EXPECT_THROW(QLearner(4, 4, p), std::invalid_argument);
}

TEST(QLearner, UpdateIsEquation41) {
  QLearner q(3, 2, {0.5, 0.9, 0.1, 0.0});
  q.set_q(1, 0, 2.0);
  q.set_q(1, 1, 4.0);
  q.set_q(0, 0, 1.0);
  // Q <- (1 - α) Q + α (r + γ max_a Q(s', a)) = 0.5 * 1 + 0.5 * (-0.02 + 0.9 * 4).
  q.Update(0, 0, -0.02, 1, 0b11, false);
  EXPECT_DOUBLE_EQ(q.q(0, 0), 0.5 * 1.0 + 0.5 * (-0.02 + 0.9 * 4.0));
  // The max runs over the next state's available actions only.
  q.Update(0, 1, 0.0, 1, 0b01, false);
  EXPECT_DOUBLE_EQ(q.q(0, 1), 0.5 * 0.9 * 2.0);
  // No bootstrap at a terminal step.
  q.Update(2, 0, -5.0, 1, 0b11, true);
  EXPECT_DOUBLE_EQ(q.q(2, 0), -2.5);
}

TEST(QLearner, GreedyWithoutExplorationAndUniformWithFullExploration) {
  Rng rng(11);
  QLearner greedy(1, 4, {0.5, 0.9, 0.0, 0.0});
  greedy.set_q(0, 2, 1.0);
  for (int i = 0; i < 100; ++i) EXPECT_EQ(greedy.SelectAction(0, 0xF, rng), 2);
  // With the best action masked out the next best (ties at random) is used.
  std::array<int, 4> tie_counts{};
  for (int i = 0; i < 4000; ++i) ++tie_counts[static_cast<std::size_t>(greedy.SelectAction(0, 0b1011, rng))];
  EXPECT_EQ(tie_counts[2], 0);
  for (int a : {0, 1, 3}) EXPECT_NEAR(tie_counts[static_cast<std::size_t>(a)], 4000 / 3.0, 150);

  QLearner explore(1, 4, {0.5, 0.9, 1.0, 0.0});
  explore.set_q(0, 2, 1.0);
  std::array<int, 4> counts{};
  for (int i = 0; i < 8000; ++i) ++counts[static_cast<std::size_t>(explore.SelectAction(0, 0b0111, rng))];
  EXPECT_EQ(counts[3], 0);  // never outside the mask
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(counts[static_cast<std::size_t>(a)], 8000 / 3.0, 200);
  EXPECT_EQ(explore.SelectAction(0, 0, rng), -1);
}

TEST(QLearner, StrictGreedyRefusesTies) {
  QLearner q(1, 3, {});
  EXPECT_EQ(q.GreedyAction(0, 0b111), 0);  // lowest index on ties
  EXPECT_EQ(q.StrictGreedyAction(0, 0b111), -1);
  q.set_q(0, 1, 0.5);
  EXPECT_EQ(q.StrictGreedyAction(0, 0b111), 1);
  EXPECT_EQ(q.StrictGreedyAction(0, 0b101), -1);
}

// Plain Q-learning against breadth-first search: after enough episodes the
// greedy policy's path from S to G is a shortest one.
void ExpectLearnsAShortestPath(std::string_view text, std::uint64_t seed) {
  models::Maze maze = models::Maze::Parse(text, "maze");
  SelfRecoverableLearner learner(maze.num_states(), 4, QLearningParams::Maze(),
                                 SrrOptions::Standard());
  Rng rng(seed);
  RunCounts counts;
  for (int e = 0; e < 3000; ++e) {
    maze.Reset();
    CountEpisodeEnd(RunEpisode(maze, learner, 1000, rng, counts), counts);
  }
  // Greedy with the lowest index on ties, not strict: where two routes are
  // equally short (maze4, the third maze) their values converge to the same
  // gamma^k, and a strict policy would refuse the tie that both answers share.
  EXPECT_EQ(GreedyPathLength(maze, learner, maze.num_states()), models::ShortestPathLength(maze)) << text;
  // ε = 0.1 keeps exploring into walls (on maze11 about 70% of the episodes
  // end in a failure even after learning), but the goal is reached often.
  EXPECT_GT(counts.goals, 500) << text;
}

TEST(QLearner, FindsShortestPathsOnSmallMazes) {
  ExpectLearnsAShortestPath("S.\n#G\n", 1);
  ExpectLearnsAShortestPath("S..\n##.\nG..\n", 2);
  ExpectLearnsAShortestPath("S...\n.##.\n.#G.\n....\n", 3);  // two routes of 6 moves
  ExpectLearnsAShortestPath(models::kMaze4Text, 4);
  ExpectLearnsAShortestPath(models::kMaze11Text, 5);
}

}  // namespace
}  // namespace sera::learning
