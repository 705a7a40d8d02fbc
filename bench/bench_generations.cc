// Where the default tune's time goes on T threads, generation by generation.
//
// Runs the embedded default's NSGA-II as `sera tune --threads T` does (its
// options, warm start and problem), keeping every batch it asks for and the
// batch's wall time. Then replays each batch's flights as one pool on 1
// thread and on T threads (`repeats` times, alternating), each of the T
// fliers on its own thread with the time its last flight ended, and splits
// the T-thread wall time into:
//   - busy: the fliers' time up to their last flight's end (core-seconds);
//   - idle at the generation's end: the time a flier waits for the others'
//     last flights (the generation's barrier: NSGA-II needs every result).
// So scaling = T x (1-thread time / busy) x (busy / (T x wall)): the first
// factor is what the flights cost on T threads against one, the second the
// fliers' use of the generation's wall time. The first splits into three:
//   - fewer lanes per thread: one thread in the T-thread pool's lanes per
//     thread, alone;
//   - the cores' cost to each other: T threads each flying the whole batch
//     in its own pool at once (whole_batch_on_each_thread), against one
//     alone in the same lanes;
//   - each flier's own tail: its share of the flights leaves its lanes part
//     filled sooner (busy against whole_batch_on_each_thread, both with
//     every core flying; the fliers' ticks together against one thread's in
//     the same lanes count it without a clock).
// The bare right-hand side alone and on T threads at once shows what the
// cores cost each other in the kernel alone, without any flight. Beside them,
// per generation, the ticks' bound: the flights' lane evaluations over the
// lanes against the longest flight's (one flight is one lane's ticks).
//
// Usage: bench_generations [threads=2] [repeats=3]
#include <algorithm>
#include <atomic>
#include <chrono>
#include <iostream>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "bench/bench_common.h"
#include "bench/lane_rhs.h"
#include "sera/solvers/nsga2.h"
#include "sera/solvers/wrapped_problem.h"
#include "sera/toolbox/config/simulation_config.h"
#include "sera/toolbox/jobs/tune_case.h"
#include "sera/tuning/cascaded_pid_controller.h"
#include "sera/tuning/lane_flights.h"
#include "sera/tuning/pid_tuning_problem.h"

using namespace sera;
using Clock = std::chrono::steady_clock;

namespace {

double Since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// The tuning problem as NSGA-II sees it, keeping each batch and its wall time.
class RecordedProblem final : public solvers::WrappedProblem {
 public:
  using WrappedProblem::WrappedProblem;
  void EvaluateBatch(const Eigen::MatrixXd& x, int num_threads, Eigen::MatrixXd* f, Eigen::MatrixXd* g,
                     std::vector<std::uint8_t>* ok) const override {
    const auto t0 = Clock::now();
    WrappedProblem::EvaluateBatch(x, num_threads, f, g, ok);
    const std::lock_guard<std::mutex> lock(mutex_);
    batches_.push_back(x);
    wall_s_.push_back(Since(t0));
  }
  const std::vector<Eigen::MatrixXd>& batches() const { return batches_; }
  const std::vector<double>& wall_s() const { return wall_s_; }

 private:
  mutable std::mutex mutex_;
  mutable std::vector<Eigen::MatrixXd> batches_;
  mutable std::vector<double> wall_s_;
};

// One replay of a batch on `threads` fliers: each flier's end, in seconds
// from the start, in increasing order (the last is the batch's wall time),
// the fliers' ticks together, and the flights' lane evaluations (all of
// them, the longest flight's; the same in every replay, bit-identical).
struct Flown {
  std::vector<double> ends;
  long ticks = 0, work = 0, longest = 0;
};
Flown FlyOnThreads(const toolbox::SimulationConfig& config, const tuning::PidTuningProblem& problem,
                   const Eigen::MatrixXd& x, int threads, int lanes) {
  const int count = static_cast<int>(x.cols());
  tuning::LaneFlights::Pool pool(count);
  std::vector<tuning::SimulationResult> results(count);
  std::vector<double> ends(threads);
  std::atomic<long> ticks{0};
  auto fly = [&](int me, Clock::time_point t0) {
    tuning::LaneFlights flier(problem.plant(0).simulator, lanes, false);
    flier.FlyPool(pool, [&](int i) {
      return std::make_unique<tuning::CascadedPidController>(tuning::PidGains::FromVector(x.col(i)),
                                                             config.nominal_model, config.controller_options);
    }, &results);
    ends[me] = Since(t0);
    ticks.fetch_add(flier.usage().ticks);
  };
  const auto t0 = Clock::now();
  std::vector<std::thread> others;
  for (int t = 1; t < threads; ++t) others.emplace_back(fly, t, t0);
  fly(0, t0);
  for (std::thread& t : others) t.join();
  std::sort(ends.begin(), ends.end());
  Flown flown{ends, ticks.load()};
  for (const tuning::SimulationResult& r : results)
    flown.work += r.derivative_evaluations, flown.longest = std::max(flown.longest, r.derivative_evaluations);
  return flown;
}

// work(t) on threads t = 0..threads-1, all started together (this thread is 0).
template <typename Work>
void OnThreadsAtOnce(int threads, Work&& work) {
  std::atomic<int> ready{0};
  auto run = [&](int me) {
    ready.fetch_add(1);
    while (ready.load() < threads) std::this_thread::yield();
    work(me);
  };
  std::vector<std::thread> others;
  for (int t = 1; t < threads; ++t) others.emplace_back(run, t);
  run(0);
  for (std::thread& t : others) t.join();
}

// Each of `threads` threads flies the whole batch in its own pool and lanes,
// all at once: the mean of their wall times (the flights' cost when every
// core flies, with one flier's tail each).
double FlyWholeOnEachThread(const toolbox::SimulationConfig& config, const tuning::PidTuningProblem& problem,
                            const Eigen::MatrixXd& x, int threads, int lanes) {
  std::vector<double> wall(threads);
  OnThreadsAtOnce(threads, [&](int me) { wall[me] = FlyOnThreads(config, problem, x, 1, lanes).ends.back(); });
  double sum = 0.0;
  for (double w : wall) sum += w;
  return sum / threads;
}

struct Generation {
  long work = 0, longest = 0;  // lane evaluations: all flights', the longest flight's
  long ticks_one_in_fewer = 0, ticks = 0;  // of the last repeat: 1 thread in the T-thread lanes; T threads
  // Per repeat: 1-thread wall, in its own lanes and in the T-thread pool's
  // count per thread; the mean wall of T threads each flying the whole
  // batch at once in those lanes; T-thread wall and core-seconds busy.
  std::vector<double> one, one_in_fewer, whole_on_each, wall, busy;
};

Generation Replay(const toolbox::SimulationConfig& config, const tuning::PidTuningProblem& problem,
                  const Eigen::MatrixXd& x, int threads, int repeats) {
  Generation g;
  const int count = static_cast<int>(x.cols());
  const int lanes_1 = problem.LanesPerThread(count, 1), lanes_t = problem.LanesPerThread(count, threads);
  for (int r = 0; r < repeats; ++r) {
    const Flown one = FlyOnThreads(config, problem, x, 1, lanes_1);
    g.one.push_back(one.ends.back());
    g.work = one.work, g.longest = one.longest;
    const Flown fewer = FlyOnThreads(config, problem, x, 1, lanes_t);
    g.one_in_fewer.push_back(fewer.ends.back());
    g.whole_on_each.push_back(FlyWholeOnEachThread(config, problem, x, threads, lanes_t));
    const Flown flown = FlyOnThreads(config, problem, x, threads, lanes_t);
    const std::vector<double>& ends = flown.ends;
    g.ticks_one_in_fewer = fewer.ticks, g.ticks = flown.ticks;
    double busy = 0.0;
    for (double e : ends) busy += e;
    g.wall.push_back(ends.back());
    g.busy.push_back(busy);
  }
  return g;
}

// The bare right-hand side's ns per state in `lanes` lanes on one thread
// alone, then on `threads` threads at once (each its own states; the mean
// of theirs), `repeats` times alternating: what the machine's cores give
// each other, with no flight, pool or allocation in it.
nlohmann::json RightHandSideAloneAndTogether(const toolbox::SimulationConfig& config, int lanes, int threads,
                                             int repeats) {
  std::vector<double> alone, together;
  for (int r = 0; r < repeats; ++r) {
    alone.push_back(bench::LaneRightHandSideNs(config, lanes));
    std::vector<double> ns(threads);
    OnThreadsAtOnce(threads, [&](int me) { ns[me] = bench::LaneRightHandSideNs(config, lanes); });
    double sum = 0.0;
    for (double v : ns) sum += v;
    together.push_back(sum / threads);
  }
  const double a = bench::Median(alone), t = bench::Median(together);
  return {{"lanes", lanes},
          {"alone_ns_per_state", alone},
          {"together_ns_per_state", together},
          {"alone_over_together", a / t}};
}

// Every batch the tune asked for, replayed: the sums over the generations
// of the medians over the repeats, and the per-generation figures.
nlohmann::json ReplayAll(const toolbox::SimulationConfig& config, const tuning::PidTuningProblem& problem,
                         const RecordedProblem& recorded, int threads, int repeats) {
  nlohmann::json per;
  double one = 0.0, fewer = 0.0, whole = 0.0, wall = 0.0, busy = 0.0;
  long ticks_work = 0, ticks_bound = 0, ticks_one_in_fewer = 0, ticks_threads = 0;
  for (size_t b = 0; b < recorded.batches().size(); ++b) {
    const Eigen::MatrixXd& x = recorded.batches()[b];
    const Generation g = Replay(config, problem, x, threads, repeats);
    const int count = static_cast<int>(x.cols()), lanes = problem.LanesPerThread(count, threads);
    const long share = (g.work + threads * lanes - 1) / (threads * lanes);
    ticks_work += share, ticks_bound += std::max(share, g.longest);
    ticks_one_in_fewer += g.ticks_one_in_fewer, ticks_threads += g.ticks;
    const double o = bench::Median(g.one), v = bench::Median(g.one_in_fewer);
    const double w = bench::Median(g.wall), u = bench::Median(g.busy);
    const double e = bench::Median(g.whole_on_each);
    one += o, fewer += v, whole += e, wall += w, busy += u;
    per["flights"].push_back(count);
    per["lane_evaluations"].push_back(g.work);
    per["longest_flight_evaluations"].push_back(g.longest);
    per["longest_over_work_per_lane"].push_back(static_cast<double>(g.longest) / share);
    per["tune_batch_wall_s"].push_back(recorded.wall_s()[b]);
    per["replay_1_thread_s"].push_back(o);
    per["replay_1_thread_in_fewer_lanes_s"].push_back(v);
    per["replay_whole_batch_on_each_thread_s"].push_back(e);
    per["replay_wall_s"].push_back(w);
    per["replay_busy_core_s"].push_back(u);
  }
  return {{"replay",
           {{"one_thread_s", one},
            {"wall_s", wall},
            {"busy_core_s", busy},
            {"scaling", one / wall},
            {"one_thread_in_fewer_lanes_s", fewer},
            {"one_thread_over_busy", one / busy},
            {"one_thread_over_one_thread_in_fewer_lanes", one / fewer},
            {"one_thread_in_fewer_lanes_over_busy", fewer / busy},
            {"whole_batch_on_each_thread_s", whole},
            {"one_thread_in_fewer_lanes_over_whole_batch_on_each_thread", fewer / whole},
            {"whole_batch_on_each_thread_over_busy", whole / busy},
            {"busy_over_threads_x_wall", busy / (threads * wall)},
            {"idle_at_generation_end_fraction", 1.0 - busy / (threads * wall)}}},
          {"ticks",
           {{"work_per_lane", ticks_work},
            {"bound_with_longest_flights", ticks_bound},
            {"bound_over_work_per_lane", static_cast<double>(ticks_bound) / ticks_work},
            {"one_thread_in_fewer_lanes", ticks_one_in_fewer},
            {"threads_together", ticks_threads},
            {"threads_together_over_one_thread_in_fewer_lanes",
             static_cast<double>(ticks_threads) / ticks_one_in_fewer}}},
          {"per_generation", per}};
}

}  // namespace

int main(int argc, char** argv) {
  if (argc > 1 && std::string(argv[1]) == "--help") {
    std::cout << "usage: bench_generations [threads=2] [repeats=3]\n";
    return 0;
  }
  const int threads = static_cast<int>(bench::Argument(argc, argv, 1, 2, 2, 64));
  const int repeats = static_cast<int>(bench::Argument(argc, argv, 2, 3, 1, 20));
  const toolbox::SimulationConfig config = toolbox::DefaultSimulationConfig();
  const tuning::PidTuningProblem problem = toolbox::MakeTuningProblem(config);
  if (problem.num_plants() != 1 || !tuning::LaneFlights::Supports(problem.plant(0).simulator)) {
    std::cerr << "bench_generations: the default should be one plant flying in lanes\n";
    return 1;
  }
  const RecordedProblem recorded(problem);
  const auto t0 = Clock::now();
  const solvers::Summary summary = solvers::Nsga2(toolbox::TuneNsga2Options(config, threads)).Solve(recorded);
  const double solve_s = Since(t0);
  double batches_s = 0.0;
  for (double s : recorded.wall_s()) batches_s += s;
  nlohmann::json out = ReplayAll(config, problem, recorded, threads, repeats);
  const int lanes = problem.LanesPerThread(static_cast<int>(recorded.batches().front().cols()), threads);
  out.update({{"load_average", bench::LoadAverage()},
              {"threads", threads},
              {"repeats", repeats},
              {"generations_completed", summary.iterations},
              {"batches", recorded.batches().size()},
              {"tune_solve_wall_s", solve_s},
              {"tune_batches_wall_s", batches_s},
              {"right_hand_side", RightHandSideAloneAndTogether(config, lanes, threads, repeats)},
              {"note", "medians over the repeats per generation, summed; scaling = threads x one_thread_over_busy x "
                       "busy_over_threads_x_wall, and one_thread_over_busy = one_thread_over_one_thread_in_fewer_lanes "
                       "(fewer lanes per thread) x one_thread_in_fewer_lanes_over_whole_batch_on_each_thread (what "
                       "the cores cost each other: every thread flying the whole batch at once) x "
                       "whole_batch_on_each_thread_over_busy (each flier's own tail). The replay flies each batch as "
                       "SimulateBatch's lane pool does, without the tune's scoring of loop goals."}});
  std::cout << out.dump(2) << "\n";
  return 0;
}
