#pragma once
// Grid maze of seed §4.6.1 (Figure 4.5): the robot moves north, south, east
// or west; +1 at the goal (the episode ends), a failure (-5) for running into
// a wall or the boundary, -0.02 for every other step.

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "sera/models/discrete_environment.h"

namespace sera::models {

// Rewards and the boundary rule of a maze (seed §4.6.1 defaults).
struct MazeRules {
  double goal = 1.0;       // reaching G; the episode ends
  double failure = -5.0;   // running into a wall (and the boundary, see below); the robot stays
  double step = -0.02;     // every other move
  // True: running off the grid is a failure like a wall (the issue's
  // reading of §4.6.1). False: the robot stays where it is at the cost of a
  // step (the seed names only obstacles as failures).
  bool boundary_is_failure = true;
};

// A maze read from text: one line per row, `#` wall, `.` free, `S` start,
// `G` goal (exactly one of each), all rows the same width. States are
// row * cols + col (walls included, never reached); actions are kNorth,
// kSouth, kEast, kWest. A move into a wall is a failure and leaves the robot
// where it was; so is a move off the grid unless
// MazeRules::boundary_is_failure is false (then it is a wasted step).
//
// Use it as the environment of the ch. 4 recovery experiments; the shipped
// designs are in models/maze_designs.h and examples/mazes/.
//
//   models::Maze maze = models::Maze::Parse("S.\n#G\n", "tiny");
//   maze.Reset();
//   maze.Step(models::Maze::kEast);                 // -0.02, now at (0, 1)
//   models::StepResult r = maze.Step(models::Maze::kSouth);  // +1, goal
//   // r.terminal && r.goal; ShortestPathLength(maze) == 2
class Maze final : public DiscreteEnvironment {
 public:
  enum Action : int { kNorth = 0, kSouth = 1, kEast = 2, kWest = 3 };
  static constexpr int kNumActions = 4;

  // Parses `text`. Throws std::invalid_argument naming `source`, the line and
  // the column of the first problem (unknown character, ragged row, missing
  // or repeated S/G, size outside 1..kMaxSide, goal unreachable).
  static Maze Parse(std::string_view text, std::string_view source = "maze",
                    const MazeRules& rules = {});
  static constexpr int kMaxSide = 256;

  int rows() const { return rows_; }
  int cols() const { return cols_; }
  int wall_count() const;
  int free_count() const { return rows_ * cols_ - wall_count(); }
  bool is_wall(int row, int col) const { return walls_[Index(row, col)] != 0; }
  int StateOf(int row, int col) const { return row * cols_ + col; }
  int RowOf(int state) const { return state / cols_; }
  int ColOf(int state) const { return state % cols_; }
  int goal_state() const { return goal_; }
  const MazeRules& rules() const { return rules_; }
  // The maze as text, in the format Parse() reads.
  std::string ToText() const;

  // DiscreteEnvironment
  std::string name() const override { return name_; }
  int num_states() const override { return rows_ * cols_; }
  int num_actions() const override { return kNumActions; }
  int start_state() const override { return start_; }
  int state() const override { return state_; }
  ActionMask available_actions(int) const override { return 0xFu; }
  double failure_reward() const override { return rules_.failure; }
  StepResult Step(int action) override {
    const StepResult r = Simulate(state_, action);
    state_ = r.next_state;
    return r;
  }
  void Reset() override { state_ = start_; }
  bool StepBack(const SafeStep& step) override;
  StepResult Simulate(int state, int action) const override {
    const Transition& t = transitions_[static_cast<std::size_t>(state * kNumActions + action)];
    return StepResult{t.next, kind_reward_[t.kind], t.kind == kFail, t.kind == kGoal,
                      t.kind == kGoal};
  }
  std::unique_ptr<DiscreteEnvironment> Clone() const override {
    return std::make_unique<Maze>(*this);
  }
  std::string StateLabel(int state) const override;
  std::string ActionLabel(int action) const override;

 private:
  enum Kind : std::uint8_t { kMove = 0, kFail = 1, kGoal = 2 };
  struct Transition {
    std::int32_t next;
    std::uint8_t kind;
  };

  Maze() = default;
  std::size_t Index(int row, int col) const {
    return static_cast<std::size_t>(row * cols_ + col);
  }
  void BuildTransitions();

  std::string name_;
  int rows_ = 0;
  int cols_ = 0;
  int start_ = 0;
  int goal_ = 0;
  int state_ = 0;
  MazeRules rules_;
  std::array<double, 3> kind_reward_{};
  std::vector<std::uint8_t> walls_;
  std::vector<Transition> transitions_;  // num_states * 4
};

}  // namespace sera::models
