// Cost of the self-reflective strategy on the payload task (seed ch. 2): one
// learning episode (a 15 s flight with AVI on the stepping closed loop), one
// greedy execution (a TC check or the monitor), one AVI fit over a full
// replay (50000 transitions), one re-tuning "episode" (a default NSGA-II
// re-tuning of the re-tuning learner), and the default study (every study
// of `sera learn reflect --study all`) at episode scale 0.01 on one thread
// and at 0.05 (the command) on two. Run alone on a quiet machine:
// `make bench`; the load average belongs beside any figure quoted.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <string>

#include "sera/learning/linear_fitted_q.h"
#include "sera/learning/random.h"
#include "sera/toolbox/jobs/reflect_retune.h"
#include "sera/toolbox/jobs/reflect_study.h"
#include "sera/toolbox/jobs/reflect_task.h"

namespace {

using namespace sera;

void BM_LearningEpisode(benchmark::State& state) {
  toolbox::PayloadReflectionTask task(toolbox::ReflectTaskSettings{}, 0.1);
  learning::Rng rng(1);
  for (auto _ : state) benchmark::DoNotOptimize(task.RunEpisode(rng).failed);
}
BENCHMARK(BM_LearningEpisode)->Unit(benchmark::kMillisecond);

void BM_GreedyExecution(benchmark::State& state) {
  // A fresh task per flight: the reuse of an unchanged greedy flight is not timed.
  for (auto _ : state) {
    toolbox::PayloadReflectionTask task(toolbox::ReflectTaskSettings{}, 0.2);
    benchmark::DoNotOptimize(task.ExecuteGreedy().outcome.performance);
  }
}
BENCHMARK(BM_GreedyExecution)->Unit(benchmark::kMillisecond);

void BM_AviFitFullReplay(benchmark::State& state) {
  learning::LinearAviOptions o;
  learning::LinearFittedQ q(5, 9, o);
  learning::Rng rng(2);
  std::vector<double> f(5), g(5);
  for (int i = 0; i < o.replay_capacity; ++i) {
    for (int j = 0; j < 5; ++j) f[j] = rng.Uniform01(), g[j] = rng.Uniform01();
    q.Observe(f, rng.UniformInt(9), -rng.Uniform01(), g, i % 150 == 149);
  }
  for (auto _ : state) benchmark::DoNotOptimize(q.EndEpisode());
}
BENCHMARK(BM_AviFitFullReplay)->Unit(benchmark::kMillisecond);

void BM_RetuneEpisode(benchmark::State& state) {
  const auto dir = std::filesystem::temp_directory_path() / "sera-bench-retune";
  std::filesystem::remove_all(dir);
  toolbox::RetuningLearner learner(toolbox::RetuneSettings{}, 0.2, dir);
  learning::Rng rng(3);
  for (auto _ : state) benchmark::DoNotOptimize(learner.RunEpisode(rng).failed);
  state.counters["simulations_per_tuning"] =
      static_cast<double>(learner.simulations()) / static_cast<double>(learner.tunings());
}
BENCHMARK(BM_RetuneEpisode)->Unit(benchmark::kSecond)->Iterations(2);

void DefaultStudy(benchmark::State& state, double scale, int threads, int runs = 1) {
  toolbox::ReflectStudySettings s;
  s.episode_scale = scale;
  s.threads = threads;
  s.runs = runs;
  for (auto _ : state) {
    const toolbox::ReflectStudyResult r = toolbox::RunReflectStudy(s, {true, true, true}, {});
    benchmark::DoNotOptimize(r.max_payload_kg.data());
  }
}
void BM_DefaultStudyScale001OneThread(benchmark::State& state) { DefaultStudy(state, 0.01, 1); }
BENCHMARK(BM_DefaultStudyScale001OneThread)->Unit(benchmark::kSecond)->Iterations(1);
void BM_DefaultStudyScale005TwoThreads(benchmark::State& state) { DefaultStudy(state, 0.05, 2); }
BENCHMARK(BM_DefaultStudyScale005TwoThreads)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();
// Issue 23 item 7's size: 10 runs at episode scale 0.1 (the target: within
// 10 minutes on 2 cores), and one run at the seed's full budgets. The
// re-tuning learner of `sera learn reflect --study all` is not included
// (BM_RetuneEpisode times one of its tunings).
void BM_StudyTenRunsScale01TwoThreads(benchmark::State& state) { DefaultStudy(state, 0.1, 2, 10); }
BENCHMARK(BM_StudyTenRunsScale01TwoThreads)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();
void BM_StudyFullScaleOneRunTwoThreads(benchmark::State& state) { DefaultStudy(state, 1.0, 2, 1); }
BENCHMARK(BM_StudyFullScaleOneRunTwoThreads)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
