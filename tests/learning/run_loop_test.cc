#include "sera/learning/run_loop.h"

#include <vector>

#include <gtest/gtest.h>

#include "sera/learning/recovery.h"
#include "sera/models/maze.h"
#include "sera/models/maze_designs.h"

namespace sera::learning {
namespace {

// A learner of the run loop's shape that plays a script: actions in order
// (-1 = "no allowed action") and, on a failure, recovers to a fixed index of
// its history when recovering at all.
class ScriptedLoopLearner {
 public:
  ScriptedLoopLearner(std::vector<int> actions, bool recovers, int recovery_target = -1)
      : actions_(std::move(actions)), recovers_(recovers), target_(recovery_target), history_(8) {}

  void BeginEpisode(int s, ActionMask available) { history_.Begin(s, available); }
  int SelectAction(int, ActionMask, Rng&) {
    return next_ < actions_.size() ? actions_[next_++] : -1;
  }
  void Learn(int s, int a, const models::StepResult& r, ActionMask next_available) {
    if (!r.failure && !r.terminal) history_.Record({s, a, r.next_state}, next_available);
  }
  bool self_recovers() const { return recovers_; }
  int RecoveryTarget() const { return target_ < 0 ? history_.size() - 1 : target_; }
  const RecoveryHistory& history() const { return history_; }
  void Recovered(int index) { history_.TruncateTo(index); }

 private:
  std::vector<int> actions_;
  std::size_t next_ = 0;
  bool recovers_;
  int target_;
  RecoveryHistory history_;
};

using M = models::Maze;

struct Outcome {
  EpisodeEnd end;
  RunCounts counts;
};

Outcome Play(std::string_view maze_text, std::vector<int> actions, bool recovers,
             int max_steps = 100, int target = -1) {
  models::Maze maze = models::Maze::Parse(maze_text);
  ScriptedLoopLearner learner(std::move(actions), recovers, target);
  Rng rng(1);
  RunCounts counts;
  maze.Reset();
  const EpisodeEnd end = RunEpisode(maze, learner, max_steps, rng, counts);
  CountEpisodeEnd(end, counts);
  return {end, counts};
}

TEST(RunLoop, AFailureWithoutRecoveryIsOneReset) {
  const Outcome o = Play("S.\n#G\n", {M::kEast, M::kEast}, false);
  EXPECT_EQ(o.end, EpisodeEnd::kFailure);
  EXPECT_EQ(o.counts.resets, 1);
  EXPECT_EQ(o.counts.failures, 1);
  EXPECT_EQ(o.counts.total_steps, 2);
  EXPECT_EQ(o.counts.episodes, 1);
}

TEST(RunLoop, TheGoalIsNoReset) {
  const Outcome o = Play("S.\n#G\n", {M::kEast, M::kSouth}, false);
  EXPECT_EQ(o.end, EpisodeEnd::kGoal);
  EXPECT_EQ(o.counts.resets, 0);
  EXPECT_EQ(o.counts.goals, 1);
  EXPECT_EQ(o.counts.total_steps, 2);
}

TEST(RunLoop, MissingTheGoalWithinTheStepLimitIsOneReset) {
  const Outcome o = Play("S.\n#G\n", {M::kEast, M::kWest, M::kEast, M::kWest, M::kEast}, false, 4);
  EXPECT_EQ(o.end, EpisodeEnd::kTimeout);
  EXPECT_EQ(o.counts.resets, 1);
  EXPECT_EQ(o.counts.timeouts, 1);
  EXPECT_EQ(o.counts.failures, 0);
  EXPECT_EQ(o.counts.total_steps, 4);
}

TEST(RunLoop, ARecoveredFailureIsNoReset) {
  // Bump north, recover in place (0 steps), go on to the goal.
  const Outcome o = Play("S.\n#G\n", {M::kEast, M::kNorth, M::kSouth}, true);
  EXPECT_EQ(o.end, EpisodeEnd::kGoal);
  EXPECT_EQ(o.counts.resets, 0);
  EXPECT_EQ(o.counts.failures, 1);
  EXPECT_EQ(o.counts.recovered_failures, 1);
  EXPECT_EQ(o.counts.total_steps, 3);
  EXPECT_EQ(o.counts.recovery_steps, 0);
}

TEST(RunLoop, RecoveryMovesCountAsSteps) {
  // maze4: east twice, then east into the wall at (0,3); recover to the
  // start (index 0: two moves back), then down the left column to the goal.
  const Outcome o = Play(models::kMaze4Text,
                         {M::kEast, M::kEast, M::kEast, M::kSouth, M::kSouth, M::kSouth, M::kEast,
                          M::kEast, M::kEast},
                         true, 100, 0);
  EXPECT_EQ(o.end, EpisodeEnd::kGoal);
  EXPECT_EQ(o.counts.failures, 1);
  EXPECT_EQ(o.counts.resets, 0);
  EXPECT_EQ(o.counts.recovery_steps, 2);
  EXPECT_EQ(o.counts.total_steps, 3 + 2 + 6);
}

TEST(RunLoop, RecoveryMovesCountAgainstTheStepLimit) {
  const Outcome o = Play(models::kMaze4Text, {M::kEast, M::kEast, M::kEast, M::kSouth}, true, 4, 0);
  EXPECT_EQ(o.end, EpisodeEnd::kTimeout);  // 3 steps + 2 back > 4
  EXPECT_EQ(o.counts.resets, 1);
  EXPECT_EQ(o.counts.total_steps, 5);
}

TEST(RunLoop, NoAllowedActionWithoutRecoveryIsOneReset) {
  const Outcome o = Play("S.\n#G\n", {M::kEast, -1}, false);
  EXPECT_EQ(o.end, EpisodeEnd::kStuck);
  EXPECT_EQ(o.counts.resets, 1);
  EXPECT_EQ(o.counts.stuck, 1);
  // With recovery but nowhere else to go (the target is where the robot is).
  const Outcome stay = Play("S.\n#G\n", {M::kEast, -1}, true);
  EXPECT_EQ(stay.end, EpisodeEnd::kStuck);
  EXPECT_EQ(stay.counts.resets, 1);
  // With recovery to the start: back one move, then on to the goal.
  const Outcome back = Play("S.\n#G\n", {M::kEast, -1, M::kEast, M::kSouth}, true, 100, 0);
  EXPECT_EQ(back.end, EpisodeEnd::kGoal);
  EXPECT_EQ(back.counts.resets, 0);
  EXPECT_EQ(back.counts.total_steps, 4);
}

TEST(ConvergenceCheck, NeedsAStrictShortestGreedyPathForTheWholeWindow) {
  struct Table {
    std::vector<int> policy;  // action per state, -1 = undecided
    int GreedyAction(int s, ActionMask) const { return policy[static_cast<std::size_t>(s)]; }
    int StrictGreedyAction(int s, ActionMask) const { return policy[static_cast<std::size_t>(s)]; }
  };
  const models::Maze maze = models::Maze::Parse("S..\n.#G\n");
  // East, east, south: a shortest path (3).
  Table shortest{{M::kEast, M::kEast, M::kSouth, -1, -1, -1}};
  // South, then east into the wall: fails.
  Table broken{{M::kSouth, -1, -1, M::kEast, -1, -1}};
  EXPECT_EQ(GreedyPathLength(maze, shortest, 10), 3);
  EXPECT_EQ(GreedyPathLength(maze, broken, 10), -1);
  ConvergenceCheck check(3, 2);
  EXPECT_FALSE(check.AfterEpisode(maze, shortest));
  EXPECT_FALSE(check.AfterEpisode(maze, broken));  // the streak restarts
  EXPECT_FALSE(check.AfterEpisode(maze, shortest));
  EXPECT_TRUE(check.AfterEpisode(maze, shortest));
}

}  // namespace
}  // namespace sera::learning
