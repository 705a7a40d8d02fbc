#include <iostream>
#include <stdexcept>
#include <string>

#include "sera/toolbox/cli/cli_checks.h"
#include "sera/toolbox/cli/learn_commands.h"
#include "sera/toolbox/jobs/learn_environment.h"

namespace sera::toolbox {

void AddCommonOptions(CLI::App* cmd, LearnCommonArgs& a, bool with_env) {
  if (with_env) {
    cmd->add_option("--env", a.env, "maze4|maze11|blocks or a maze file (default maze4)");
  }
  cmd->add_option("--runs", a.runs, "seeded runs (default 50 for mazes, 20 for blocks)")
      ->check(IntegerWithin(1, 100000));
  cmd->add_option("--seed", a.seed, "seed of the experiment; run i uses stream i (default 1)")->check(SeedValue());
  cmd->add_option("--max-episodes", a.max_episodes,
                  "episodes after which a run that has not converged stops (default 5000)")
      ->check(IntegerWithin(1, 10'000'000));
  cmd->add_option("--converge-window", a.converge_window,
                  "K: converged once the greedy policy is a shortest path at the end of K "
                  "consecutive episodes; 0 = run all episodes (default 10)")
      ->check(IntegerWithin(0, 10'000'000));
  cmd->add_option("--epsilon", a.epsilon, "exploration rate (default 0.1)")
      ->check(Within(0.0, 1.0));
  cmd->add_option("--alpha", a.alpha, "learning rate in (0, 1] (default 0.5 mazes, 0.2 blocks)")
      ->check(Within(0.0, 1.0, Bound::kOpen));
  cmd->add_option("--gamma", a.gamma, "discount (default 0.9)")->check(Within(0.0, 1.0));
  cmd->add_option("--q-min", a.q_min, "reset-policy abort threshold (default 0.4)")
      ->check(Within(-1e6, 1e6));
  cmd->add_option("--boundary", a.boundary,
                  "mazes: fail = running off the grid is a failure like a wall (default), "
                  "stay = a wasted step")
      ->check(CLI::IsMember({"fail", "stay"}))
      ->each([&a](const std::string&) { a.boundary_given = true; });
  cmd->add_option("--threads", a.threads, "OpenMP threads across runs (default: all cores)")
      ->check(ThreadCount());
}

void CheckBoundaryApplies(const LearnCommonArgs& a, const LearnEnvironment& e) {
  if (a.boundary_given && !e.is_maze) {
    throw std::invalid_argument("--boundary: only for mazes; '" + e.spec + "' has no grid boundary");
  }
}

void ApplyCommonArgs(const LearnCommonArgs& a, learning::ResetExperimentSettings& s) {
  if (a.max_episodes) s.max_episodes = *a.max_episodes;
  if (a.converge_window) s.converge_window = *a.converge_window;
  if (a.epsilon) s.learning.epsilon = *a.epsilon;
  if (a.alpha) s.learning.alpha = *a.alpha;
  if (a.gamma) s.learning.gamma = *a.gamma;
  if (a.q_min) s.q_min = *a.q_min;
}

void PrintPlot(const PlotOutcome& plot) {
  if (plot.drawn) {
    std::cout << "wrote " << plot.png.string() << "\n";
  } else {
    std::cout << "note: " << plot.png.filename().string() << " not drawn: " << plot.why_not << "\n";
  }
}

}  // namespace sera::toolbox
