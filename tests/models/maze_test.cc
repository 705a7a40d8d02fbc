#include "sera/models/maze.h"

#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "sera/models/maze_designs.h"
#include "tests/common/test_files.h"

namespace sera::models {
namespace {

using sera::testing::ReadText;

using ::testing::HasSubstr;

std::string ParseError(std::string_view text) {
  try {
    Maze::Parse(text, "bad.txt");
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "no error";
}

TEST(Maze, ShippedDesignsHaveTheSeedsSizesAndWallCounts) {
  const Maze m4 = Maze::Parse(kMaze4Text, "maze4");
  EXPECT_EQ(m4.rows(), 4);
  EXPECT_EQ(m4.cols(), 4);
  EXPECT_EQ(m4.wall_count(), 4);
  EXPECT_EQ(m4.start_state(), m4.StateOf(0, 0));
  EXPECT_EQ(m4.goal_state(), m4.StateOf(3, 3));
  const Maze m11 = Maze::Parse(kMaze11Text, "maze11");
  EXPECT_EQ(m11.rows(), 11);
  EXPECT_EQ(m11.cols(), 11);
  EXPECT_EQ(m11.wall_count(), 43);
  EXPECT_EQ(m11.free_count(), 78);
  EXPECT_EQ(m11.start_state(), m11.StateOf(0, 0));
  EXPECT_EQ(m11.goal_state(), m11.StateOf(10, 10));
}

TEST(Maze, ShippedFilesMatchTheEmbeddedDesigns) {
  EXPECT_EQ(ReadText(std::string(SERA_SOURCE_DIR) + "/examples/mazes/maze4.txt"), kMaze4Text);
  EXPECT_EQ(ReadText(std::string(SERA_SOURCE_DIR) + "/examples/mazes/maze11.txt"), kMaze11Text);
}

TEST(Maze, ShortestPathsAreTheHandCountedOnes) {
  EXPECT_EQ(ShortestPathLength(Maze::Parse("SG\n")), 1);
  EXPECT_EQ(ShortestPathLength(Maze::Parse("S.\n#G\n")), 2);
  // A U-turn around a wall: right, down, down, left, left.
  EXPECT_EQ(ShortestPathLength(Maze::Parse("S..\n##.\nG..\n")), 6);
  EXPECT_EQ(ShortestPathLength(Maze::Parse(kMaze4Text)), 6);
  EXPECT_EQ(ShortestPathLength(Maze::Parse(kMaze11Text)), 24);
}

TEST(Maze, StepsFollowTheRewardsOfSection461) {
  Maze maze = Maze::Parse("S.\n#G\n");
  EXPECT_EQ(maze.state(), maze.start_state());
  StepResult r = maze.Step(Maze::kSouth);  // into the wall
  EXPECT_TRUE(r.failure);
  EXPECT_DOUBLE_EQ(r.reward, -5.0);
  EXPECT_EQ(r.next_state, maze.start_state());
  EXPECT_EQ(maze.state(), maze.start_state());
  r = maze.Step(Maze::kNorth);  // off the grid
  EXPECT_TRUE(r.failure);
  r = maze.Step(Maze::kEast);
  EXPECT_FALSE(r.failure);
  EXPECT_FALSE(r.terminal);
  EXPECT_DOUBLE_EQ(r.reward, -0.02);
  EXPECT_EQ(r.next_state, maze.StateOf(0, 1));
  r = maze.Step(Maze::kSouth);
  EXPECT_TRUE(r.terminal);
  EXPECT_TRUE(r.goal);
  EXPECT_DOUBLE_EQ(r.reward, 1.0);
  maze.Reset();
  EXPECT_EQ(maze.state(), maze.start_state());
}

TEST(Maze, BoundaryCanBeAWastedStepInstead) {
  MazeRules rules;
  rules.boundary_is_failure = false;
  Maze maze = Maze::Parse("S.\n#G\n", "m", rules);
  StepResult r = maze.Step(Maze::kWest);
  EXPECT_FALSE(r.failure);
  EXPECT_DOUBLE_EQ(r.reward, -0.02);
  EXPECT_EQ(r.next_state, maze.start_state());
  EXPECT_TRUE(maze.Step(Maze::kSouth).failure);  // the wall still is one
}

TEST(Maze, StepBackUndoesOnlyRecordedSafeSteps) {
  Maze maze = Maze::Parse(kMaze4Text);
  const int start = maze.start_state();
  const StepResult r = maze.Step(Maze::kEast);
  EXPECT_FALSE(maze.StepBack({start, Maze::kSouth, r.next_state}));  // not the step taken
  EXPECT_FALSE(maze.StepBack({start, Maze::kEast, start}));          // not where we are
  EXPECT_TRUE(maze.StepBack({start, Maze::kEast, r.next_state}));
  EXPECT_EQ(maze.state(), start);
}

TEST(Maze, GoToRecordedStateReplaysTheReverseOfTheRecordedSteps) {
  Maze maze = Maze::Parse(kMaze4Text);
  std::vector<SafeStep> recorded;
  for (int a : {Maze::kSouth, Maze::kSouth, Maze::kSouth, Maze::kEast}) {
    const int s = maze.state();
    const StepResult r = maze.Step(a);
    ASSERT_FALSE(r.failure);
    recorded.push_back({s, a, r.next_state});
  }
  EXPECT_EQ(maze.state(), maze.StateOf(3, 1));
  EXPECT_EQ(GoToRecordedState(maze, recorded, 1), 3);  // back to after the first step
  EXPECT_EQ(maze.state(), maze.StateOf(1, 0));
  EXPECT_EQ(GoToRecordedState(maze, std::span(recorded).first(1), 1), 0);  // already there
  // A record that does not end where the robot is breaks the caller's invariant.
  EXPECT_THROW(GoToRecordedState(maze, recorded, 0), std::logic_error);
}

TEST(Maze, ToTextRoundTrips) {
  EXPECT_EQ(Maze::Parse(kMaze11Text).ToText(), kMaze11Text);
  EXPECT_EQ(Maze::Parse("S.\r\n.G\r\n\n\n").ToText(), "S.\n.G\n");
}

TEST(Maze, MalformedFilesNameLineAndColumn) {
  EXPECT_THAT(ParseError("S.\n.x\n.G\n"), HasSubstr("bad.txt:2:2: unexpected character 'x'"));
  EXPECT_THAT(ParseError("S..\n.G\n"), HasSubstr("bad.txt:2:3: row has 2 cells, expected 3"));
  EXPECT_THAT(ParseError("S.\n.S\nG.\n"), HasSubstr("bad.txt:2:2: second start 'S' (first at 1:1)"));
  EXPECT_THAT(ParseError("SG\nG.\n"), HasSubstr("bad.txt:2:1: second goal 'G'"));
  EXPECT_THAT(ParseError("..\n.G\n"), HasSubstr("no start 'S'"));
  EXPECT_THAT(ParseError("S.\n..\n"), HasSubstr("no goal 'G'"));
  EXPECT_THAT(ParseError(""), HasSubstr("empty maze"));
  EXPECT_THAT(ParseError("S#.\n##G\n"), HasSubstr("bad.txt:2:3: goal 'G' cannot be reached"));
  EXPECT_THAT(ParseError("S\tG\n"), HasSubstr("bad.txt:1:2: unexpected character byte 9"));
  EXPECT_THAT(ParseError(std::string(300, '.') + "\n"), HasSubstr("allowed 1..256"));
}

TEST(Maze, NonFiniteRewardsAreRejected) {
  MazeRules rules;
  rules.step = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(Maze::Parse("SG\n", "m", rules), std::invalid_argument);
}

}  // namespace
}  // namespace sera::models
