#include "sera/models/maze.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace sera::models {
namespace {

std::string Where(std::string_view source, int line, int column) {
  return std::string(source) + ":" + std::to_string(line) + ":" + std::to_string(column) + ": ";
}

std::string Printable(char c) {
  if (c >= 32 && c < 127) return std::string("'") + c + "'";
  return "byte " + std::to_string(static_cast<unsigned char>(c));
}

}  // namespace

Maze Maze::Parse(std::string_view text, std::string_view source, const MazeRules& rules) {
  for (double v : {rules.goal, rules.failure, rules.step}) {
    if (!std::isfinite(v)) {
      throw std::invalid_argument(std::string(source) + ": maze rewards must be finite numbers");
    }
  }
  // Split into lines, dropping '\r' of CRLF files and trailing empty lines.
  std::vector<std::string_view> lines;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(pos, end - pos);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    lines.push_back(line);
    pos = end + 1;
  }
  while (!lines.empty() && lines.back().empty()) lines.pop_back();
  if (lines.empty()) {
    throw std::invalid_argument(std::string(source) +
                                ": empty maze (expected rows of '#', '.', 'S', 'G')");
  }
  if (static_cast<int>(lines.size()) > kMaxSide) {
    throw std::invalid_argument(Where(source, kMaxSide + 1, 1) + "maze has " +
                                std::to_string(lines.size()) + " rows, allowed 1.." +
                                std::to_string(kMaxSide));
  }

  Maze maze;
  maze.name_ = std::string(source);
  maze.rows_ = static_cast<int>(lines.size());
  maze.cols_ = static_cast<int>(lines[0].size());
  if (maze.cols_ == 0) {
    throw std::invalid_argument(Where(source, 1, 1) + "empty first row (expected 1.." +
                                std::to_string(kMaxSide) + " cells)");
  }
  if (maze.cols_ > kMaxSide) {
    throw std::invalid_argument(Where(source, 1, kMaxSide + 1) + "row has " +
                                std::to_string(maze.cols_) + " cells, allowed 1.." +
                                std::to_string(kMaxSide));
  }
  maze.walls_.assign(static_cast<std::size_t>(maze.rows_ * maze.cols_), 0);
  int start_line = 0, start_col = 0, goal_line = 0, goal_col = 0;
  for (int r = 0; r < maze.rows_; ++r) {
    const std::string_view line = lines[static_cast<std::size_t>(r)];
    if (static_cast<int>(line.size()) != maze.cols_) {
      const int col = static_cast<int>(std::min(line.size(), static_cast<std::size_t>(maze.cols_))) + 1;
      throw std::invalid_argument(Where(source, r + 1, col) + "row has " +
                                  std::to_string(line.size()) + " cells, expected " +
                                  std::to_string(maze.cols_) +
                                  " (all rows must be as wide as the first)");
    }
    for (int c = 0; c < maze.cols_; ++c) {
      const char ch = line[static_cast<std::size_t>(c)];
      switch (ch) {
        case '#':
          maze.walls_[maze.Index(r, c)] = 1;
          break;
        case '.':
          break;
        case 'S':
          if (start_line != 0) {
            throw std::invalid_argument(Where(source, r + 1, c + 1) + "second start 'S' (first at " +
                                        std::to_string(start_line) + ":" +
                                        std::to_string(start_col) + "); expected exactly one");
          }
          start_line = r + 1;
          start_col = c + 1;
          maze.start_ = maze.StateOf(r, c);
          break;
        case 'G':
          if (goal_line != 0) {
            throw std::invalid_argument(Where(source, r + 1, c + 1) + "second goal 'G' (first at " +
                                        std::to_string(goal_line) + ":" +
                                        std::to_string(goal_col) + "); expected exactly one");
          }
          goal_line = r + 1;
          goal_col = c + 1;
          maze.goal_ = maze.StateOf(r, c);
          break;
        default:
          throw std::invalid_argument(Where(source, r + 1, c + 1) + "unexpected character " +
                                      Printable(ch) + " (expected '#', '.', 'S' or 'G')");
      }
    }
  }
  if (start_line == 0) {
    throw std::invalid_argument(std::string(source) + ": no start 'S' (expected exactly one)");
  }
  if (goal_line == 0) {
    throw std::invalid_argument(std::string(source) + ": no goal 'G' (expected exactly one)");
  }
  maze.rules_ = rules;
  maze.BuildTransitions();
  maze.state_ = maze.start_;
  if (ShortestPathLength(maze) < 0) {
    throw std::invalid_argument(Where(source, goal_line, goal_col) +
                                "goal 'G' cannot be reached from the start 'S' at " +
                                std::to_string(start_line) + ":" + std::to_string(start_col));
  }
  return maze;
}

void Maze::BuildTransitions() {
  kind_reward_ = {rules_.step, rules_.failure, rules_.goal};
  transitions_.assign(static_cast<std::size_t>(num_states() * kNumActions), Transition{0, kFail});
  constexpr int kDr[kNumActions] = {-1, 1, 0, 0};
  constexpr int kDc[kNumActions] = {0, 0, 1, -1};
  for (int r = 0; r < rows_; ++r) {
    for (int c = 0; c < cols_; ++c) {
      const int s = StateOf(r, c);
      for (int a = 0; a < kNumActions; ++a) {
        Transition& t = transitions_[static_cast<std::size_t>(s * kNumActions + a)];
        const int nr = r + kDr[a];
        const int nc = c + kDc[a];
        const bool off_grid = nr < 0 || nr >= rows_ || nc < 0 || nc >= cols_;
        // A wall cell is never entered; from one every move is a failure.
        if (walls_[Index(r, c)] != 0) {
          t = Transition{s, kFail};
        } else if (off_grid) {
          t = Transition{s, rules_.boundary_is_failure ? kFail : kMove};
        } else if (walls_[Index(nr, nc)] != 0) {
          t = Transition{s, kFail};
        } else {
          const int n = StateOf(nr, nc);
          t = Transition{n, n == goal_ ? kGoal : kMove};
        }
      }
    }
  }
}

int Maze::wall_count() const {
  return static_cast<int>(std::count(walls_.begin(), walls_.end(), std::uint8_t{1}));
}

bool Maze::StepBack(const SafeStep& step) {
  if (step.state < 0 || step.state >= num_states() || step.action < 0 ||
      step.action >= kNumActions || step.next_state != state_) {
    return false;
  }
  const StepResult forward = Simulate(step.state, step.action);
  if (forward.failure || forward.next_state != step.next_state) return false;
  // The reverse move is the opposite direction, always free because it leads
  // back to where the robot came from.
  state_ = step.state;
  return true;
}

std::string Maze::ToText() const {
  std::string text;
  for (int r = 0; r < rows_; ++r) {
    for (int c = 0; c < cols_; ++c) {
      const int s = StateOf(r, c);
      text += s == start_ ? 'S' : s == goal_ ? 'G' : is_wall(r, c) ? '#' : '.';
    }
    text += '\n';
  }
  return text;
}

std::string Maze::StateLabel(int state) const {
  // Appending (rather than "(" + ...) sidesteps GCC 12's false -Wrestrict.
  std::string label(1, '(');
  label += std::to_string(RowOf(state));
  label += ',';
  label += std::to_string(ColOf(state));
  label += ')';
  return label;
}

std::string Maze::ActionLabel(int action) const {
  static constexpr const char* kNames[kNumActions] = {"north", "south", "east", "west"};
  return action >= 0 && action < kNumActions ? kNames[action] : "action " + std::to_string(action);
}

}  // namespace sera::models
