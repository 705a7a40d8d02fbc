// Speed of the ch. 4 learning core: environment steps per second of plain
// Q-learning (the goal: 50 million per second on one core), of SRR,
// and the wall time of the whole Table 4.2 reproduction (4 methods x 2 mazes x
// 50 runs until convergence). Run alone on a quiet machine: `make bench`.
#include <benchmark/benchmark.h>

#include <cstdint>

#include "sera/learning/reset_experiment.h"
#include "sera/learning/run_loop.h"
#include "sera/learning/self_recoverable_learner.h"
#include "sera/models/maze.h"
#include "sera/models/maze_designs.h"

namespace {

using namespace sera;

// Episodes of one learner on one maze, on the calling thread; counts every
// environment step (recovery moves included).
void LearnerSteps(benchmark::State& state, std::string_view text, learning::SrrOptions options) {
  models::Maze maze = models::Maze::Parse(text, "maze");
  learning::SelfRecoverableLearner learner(maze.num_states(), 4, learning::QLearningParams::Maze(),
                                           options);
  learning::Rng rng(1);
  learning::RunCounts counts;
  constexpr int kEpisodes = 1000;
  for (auto _ : state) {
    for (int e = 0; e < kEpisodes; ++e) {
      maze.Reset();
      learning::CountEpisodeEnd(learning::RunEpisode(maze, learner, 600, rng, counts), counts);
    }
  }
  benchmark::DoNotOptimize(counts);
  state.SetItemsProcessed(counts.total_steps);
  state.counters["steps_per_episode"] =
      static_cast<double>(counts.total_steps) / static_cast<double>(counts.episodes);
}

void BM_QLearningSteps_Maze4(benchmark::State& state) {
  LearnerSteps(state, models::kMaze4Text, learning::SrrOptions::Standard());
}
void BM_QLearningSteps_Maze11(benchmark::State& state) {
  LearnerSteps(state, models::kMaze11Text, learning::SrrOptions::Standard());
}
void BM_SrrSteps_Maze11(benchmark::State& state) {
  LearnerSteps(state, models::kMaze11Text, learning::SrrOptions::SelfRecoverableReset(3));
}

// Table 4.2 end to end: every method, both mazes, 50 seeded runs each, until
// convergence (the reproduction the example program prints), on
// state.range(0) threads (0 = all cores).
void BM_Table42Reproduction(benchmark::State& state) {
  const models::Maze maze4 = models::Maze::Parse(models::kMaze4Text, "maze4");
  const models::Maze maze11 = models::Maze::Parse(models::kMaze11Text, "maze11");
  learning::ResetExperimentSettings s4;
  learning::ResetExperimentSettings s11;
  s11.max_steps = 600;
  std::int64_t steps = 0;
  for (auto _ : state) {
    for (learning::ResetMethod m :
         {learning::ResetMethod::kStandard, learning::ResetMethod::kFailurePrevention,
          learning::ResetMethod::kMultiStateRecovery,
          learning::ResetMethod::kSelfRecoverableReset}) {
      for (const auto& [maze, settings] : {std::pair{&maze4, s4}, std::pair{&maze11, s11}}) {
        for (const learning::RunCounts& c : learning::RunResetMethodRepeated(
                 *maze, m, settings, 50, 1, static_cast<int>(state.range(0)))) {
          steps += c.total_steps;
        }
      }
    }
  }
  state.SetItemsProcessed(steps);
}

}  // namespace

BENCHMARK(BM_QLearningSteps_Maze4)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_QLearningSteps_Maze11)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SrrSteps_Maze11)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Table42Reproduction)->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond)->UseRealTime();

BENCHMARK_MAIN();
