#include "sera/toolbox/jobs/learn_environment.h"

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "sera/models/block_stacking.h"
#include "sera/models/maze.h"
#include "sera/toolbox/io/atomic_file.h"
#include "sera/models/maze_designs.h"

namespace sera::toolbox {
namespace {

LearnEnvironment FromMaze(models::Maze maze, const std::string& spec, int max_steps) {
  LearnEnvironment e;
  e.spec = spec;
  e.description = std::to_string(maze.rows()) + "x" + std::to_string(maze.cols()) + " maze, " +
                  std::to_string(maze.wall_count()) + " walls";
  e.is_maze = true;
  e.defaults.learning = learning::QLearningParams::Maze();
  e.defaults.max_steps = max_steps;
  e.default_runs = 50;
  e.env = std::make_unique<models::Maze>(std::move(maze));
  return e;
}

}  // namespace

LearnEnvironment ResolveLearnEnvironment(const std::string& spec, bool boundary_is_failure) {
  models::MazeRules rules;
  rules.boundary_is_failure = boundary_is_failure;
  if (spec == "maze4") return FromMaze(models::Maze::Parse(models::kMaze4Text, "maze4", rules), spec, 200);
  if (spec == "maze11") {
    return FromMaze(models::Maze::Parse(models::kMaze11Text, "maze11", rules), spec, 600);
  }
  if (spec == "blocks") {
    LearnEnvironment e;
    e.spec = spec;
    e.description = "block stacking A-D (A at the bottom, D directly on C, D never on B)";
    e.env = std::make_unique<models::BlockStacking>(models::BlockStackingConfig::Chapter4());
    e.defaults.learning = learning::QLearningParams::Blocks();
    e.defaults.max_steps = 50;
    e.default_runs = 20;
    return e;
  }
  std::error_code ec;
  if (!std::filesystem::is_regular_file(spec, ec)) {
    throw std::invalid_argument("--env: '" + spec +
                                "' is neither maze4, maze11, blocks nor a readable maze file");
  }
  return FromMaze(models::Maze::Parse(ReadInputFile(spec, "--env"), spec, rules), spec, 200);
}

void CheckResetSettings(const learning::ResetExperimentSettings& s) {
  std::string why;
  if (s.IsValid(&why)) return;
  // IsValid names the settings field; the user knows the option.
  static const std::pair<const char*, const char*> kOptions[] = {
      {"converge_window", "--converge-window"}, {"max_episodes", "--max-episodes"},
      {"max_steps", "--max-steps"},             {"recovery_limit", "--recovery-limit"},
      {"alpha", "--alpha"},                     {"gamma", "--gamma"},
      {"epsilon", "--epsilon"},                 {"q_min", "--q-min"}};
  for (const auto& [field, option] : kOptions) {
    const std::string prefix = std::string(field) + ":";
    if (why.rfind(prefix, 0) == 0) {
      why = std::string(option) + why.substr(std::string(field).size());
      break;
    }
  }
  throw std::invalid_argument(why);
}

}  // namespace sera::toolbox
