// Cost of value of learning (seed ch. 3): one observation of each
// environment-change model (the neural one is a Ceres fit per observation),
// the indicators of one decision, and one 100-step VOL run per model. Run
// alone on a quiet machine: `make bench`.
#include <benchmark/benchmark.h>

#include <cstdint>
#include <vector>

#include "sera/learning/environment_model.h"
#include "sera/learning/neural_change_model.h"
#include "sera/learning/random.h"
#include "sera/learning/value_of_learning.h"
#include "sera/learning/vol_experiment.h"
#include "sera/models/dynamic_block_stacking.h"

namespace {

using namespace sera;

// A stream of block-stacking transitions with p_e = 0.3.
std::vector<learning::EnvironmentTransition> Transitions(int n) {
  models::DynamicBlockStacking env;
  learning::Rng rng(7);
  std::vector<learning::EnvironmentTransition> out;
  for (int i = 0; i < n; ++i) {
    const std::vector<int> before = env.environment_state();
    const int m = rng.Bernoulli(0.3) ? rng.UniformInt(env.num_changes()) + 1 : 0;
    if (m != 0) env.ApplyChange(m);
    out.push_back({env.EnvironmentFeatures(before), m, env.num_changes()});
  }
  return out;
}

// 100 observations into a fresh model: one Figure 3.3 curve.
template <class Make>
void Observe100(benchmark::State& state, Make make) {
  const std::vector<learning::EnvironmentTransition> ts = Transitions(100);
  double sink = 0.0;
  for (auto _ : state) {
    auto model = make();
    for (const auto& t : ts) model->Observe(t);
    sink += model->ChangeProbability();
  }
  benchmark::DoNotOptimize(sink);
  state.SetItemsProcessed(state.iterations() * 100);
}

void BM_Observe100_Mle(benchmark::State& state) {
  Observe100(state, [] { return std::make_unique<learning::MleChangeModel>(); });
}
void BM_Observe100_Bayes(benchmark::State& state) {
  Observe100(state, [] { return std::make_unique<learning::BayesChangeModel>(); });
}
// state.range(0) = K.
void BM_Observe100_Neural(benchmark::State& state) {
  learning::NeuralChangeModelOptions options;
  options.replay = static_cast<int>(state.range(0));
  const std::vector<learning::EnvironmentTransition> ts = Transitions(100);
  double sink = 0.0;
  long iterations = 0;
  for (auto _ : state) {
    learning::NeuralChangeModel model(options, 3);
    for (const auto& t : ts) {
      model.Observe(t);
      iterations += model.last_fit().iterations;
    }
    sink += model.ChangeProbability();
  }
  benchmark::DoNotOptimize(sink);
  state.SetItemsProcessed(state.iterations() * 100);
  state.counters["lm_iterations_per_fit"] =
      static_cast<double>(iterations) / (100.0 * static_cast<double>(state.iterations()));
}

// The inputs of I_G and I_C for one decision: 7 plannings and roll-outs.
void BM_IndicatorInputs(benchmark::State& state) {
  const models::DynamicBlockStacking env;
  const learning::VolSettings settings;
  // A greedy policy on A-B-C-D: Q = 1 along positions 1, 2, 3, 4.
  learning::QLearner q(env.num_states(), env.num_actions(), settings.learning);
  int s = env.start_state();
  for (int a = 0; a < 4; ++a) {
    q.set_q(s, a, 1.0);
    s = env.Simulate(s, a).next_state;
  }
  double sink = 0.0;
  for (auto _ : state) {
    const learning::IndicatorInputs in = learning::EvaluateIndicatorInputs(env, q, 0.3, 0.1, 0.99);
    sink += learning::ComputeIndicators(in).Net(learning::VolForm::kRealistic);
  }
  benchmark::DoNotOptimize(sink);
}

// One 100-step run of the realistic strategy with each model.
void BM_VolRun(benchmark::State& state) {
  const models::DynamicBlockStacking env;
  const learning::VolSettings settings;
  const auto kind = static_cast<learning::ChangeModelKind>(state.range(0));
  std::uint64_t seed = 1;
  int failures = 0;
  for (auto _ : state) {
    failures += learning::RunVol(env, learning::VolStrategy::kRealistic, kind, settings, seed++).failures;
  }
  benchmark::DoNotOptimize(failures);
  state.SetLabel(std::string(learning::ChangeModelName(kind)));
}

BENCHMARK(BM_Observe100_Mle);
BENCHMARK(BM_Observe100_Bayes);
BENCHMARK(BM_Observe100_Neural)->Arg(1)->Arg(4)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_IndicatorInputs)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_VolRun)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
