// Cost of the self-reflective strategy on the payload task (seed ch. 2): one
// learning episode (a 15 s flight with AVI on the stepping closed loop), one
// greedy execution (a TC check or the monitor) and the default study at
// episode scale 0.01 (every study, one run, one thread). Run alone on a quiet
// machine: `make bench`; the load average belongs beside any figure quoted.
#include <benchmark/benchmark.h>

#include "sera/learning/random.h"
#include "sera/toolbox/reflect_study.h"
#include "sera/toolbox/reflect_task.h"

namespace {

using namespace sera;

void BM_LearningEpisode(benchmark::State& state) {
  toolbox::PayloadReflectionTask task(toolbox::ReflectTaskSettings{}, 0.1);
  learning::Rng rng(1);
  for (auto _ : state) benchmark::DoNotOptimize(task.RunEpisode(rng).failed);
}
BENCHMARK(BM_LearningEpisode)->Unit(benchmark::kMillisecond);

void BM_GreedyExecution(benchmark::State& state) {
  toolbox::PayloadReflectionTask task(toolbox::ReflectTaskSettings{}, 0.2);
  for (auto _ : state) benchmark::DoNotOptimize(task.ExecuteGreedy().outcome.performance);
}
BENCHMARK(BM_GreedyExecution)->Unit(benchmark::kMillisecond);

void BM_DefaultStudyScale001(benchmark::State& state) {
  toolbox::ReflectStudySettings s;
  s.episode_scale = 0.01;
  s.threads = 1;
  for (auto _ : state) {
    const toolbox::ReflectStudyResult r = toolbox::RunReflectStudy(s, {true, true, true}, {});
    benchmark::DoNotOptimize(r.max_payload_kg.data());
  }
}
BENCHMARK(BM_DefaultStudyScale001)->Unit(benchmark::kSecond)->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
