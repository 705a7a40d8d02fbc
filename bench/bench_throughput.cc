// Flights per second per core of the default tune's workload, in one run:
// the embedded default's (x500, rotor limits) generation-0 population, its
// warm start plus gain sets drawn uniformly in its bounds (many diverge, so
// flights end at different times, as in a tuning), flown
//   - one at a time (PidTuningProblem with lanes 0), on 1 thread;
//   - the pool in SIMD lanes on 1 and 2 threads (PidTuningProblem::SimulateBatch,
//     as the tuner flies a generation), with the lanes' use on 1 thread;
//   - by an independent reference: the same controller and rotor-limited
//     input (PlantDynamics::SetCommand), integrated by classic RK4 over the
//     generic model AerialManipulator<double> (not the fixed-link kernels),
//     with no stepper, lanes or metrics, at rk4_steps steps per sample, on 1
//     thread; its right-hand sides per sample are printed beside sera's.
// sera's flights run at the default tolerance (dp54, rtol 1e-8), the one the
// accuracy panel validates (docs/speed.md). The three sera modes give
// bit-identical results (tested); this checks their completed-flight counts
// agree. Prints JSON with the load average before and after; quote ratios
// from one run on a quiet machine.
//
// Usage: bench_throughput [repeats=3] [population=120] [rk4_steps=4] [seed=1]
//        bench_throughput --pool-only [repeats=3] [population=120] [seed=1] [lanes=0: the default] [threads=1]
//        bench_throughput --kernels
//        bench_throughput --critical-path [repeats=3] [threads=2] [front.csv]
// --pool-only flies the pool alone (on 1 thread unless told), `repeats`
// times, and prints its median wall time and the arithmetic limit measured
// in the same run (for a profiler: nothing else runs meanwhile; the limit /
// pool ratio is that of 1 thread). On 1 thread it then flies the pool
// `repeats` times more, each run followed by the right-hand side's cost
// (`paired`): kept apart from the first runs, so that those stay the
// pool's alone. --kernels prints each instruction set's kernel costs per
// call by lane count. --critical-path sets a population's work per lane
// beside its longest flight (the generation-0 population, or the gains of a
// front's rows such as a `sera tune` pareto.csv) and times its pool on 1
// and `threads` threads.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <limits>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "bench/bench_common.h"
#include "bench/lane_rhs.h"
#include "sera/models/aerial_manipulator.h"
#include "sera/models/fixed_link_dynamics.h"
#include "sera/models/fixed_link_lanes.h"
#include "sera/solvers/embedded_rk_lanes.h"
#include "sera/solvers/random_stream.h"
#include "sera/toolbox/config/simulation_config.h"
#include "sera/toolbox/io/front_table.h"
#include "sera/toolbox/jobs/tune_case.h"
#include "sera/tuning/cascaded_pid_controller.h"
#include "sera/tuning/lane_flights.h"
#include "sera/tuning/pid_tuning_problem.h"
#include "sera/tuning/plant_dynamics.h"

using namespace sera;
using Clock = std::chrono::steady_clock;

using sera::bench::LoadAverage;
using sera::bench::Median;
using sera::bench::NanosecondsPer;
using sera::bench::Population;
using sera::bench::HoverLanes;
using sera::bench::LaneRightHandSideNs;
using sera::bench::LaneStates;

namespace {

template <typename F>
double Seconds(F&& f) {
  const auto t0 = Clock::now();
  f();
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// One flight of the reference loop: hold the controller's input over each
// sample, RK4 at `steps` steps; stops where the state leaves the stepper's
// tilt and position bounds or is non-finite (not its speed and rate bounds,
// so a few flights sera ends may fly on here).
struct ReferenceFlight {
  bool completed = false;
  long samples = 0;
};

ReferenceFlight FlyReference(const toolbox::SimulationConfig& config, const Eigen::VectorXd& gains, int steps) {
  const models::AerialManipulator<double> model(config.plant);
  tuning::PlantDynamics plant(config.plant, config.plant_options);
  tuning::CascadedPidController controller(tuning::PidGains::FromVector(gains), config.nominal_model,
                                           config.controller_options);
  const tuning::Scenario& s = config.scenario;
  const tuning::DivergenceLimits& lim = config.simulation.divergence;
  const int dofs = static_cast<int>(s.initial_q.size());
  Eigen::VectorXd q = s.initial_q, qd = s.initial_qd;
  tuning::ReferenceSample reference;
  tuning::ControlCommand command;
  auto derivative = [&](const Eigen::VectorXd& x, const Eigen::VectorXd& w, Eigen::VectorXd& dx) {
    dx.head(dofs) = x.tail(dofs);
    dx.tail(dofs) = model.Acceleration(x.head(dofs), x.tail(dofs), w);
  };
  Eigen::VectorXd x(2 * dofs), k1(2 * dofs), k2(2 * dofs), k3(2 * dofs), k4(2 * dofs);
  ReferenceFlight flight;
  const int samples = s.num_samples();
  const double ts = s.sample_time_s, h = ts / steps;
  for (int k = 0; k <= samples; ++k) {
    const double t = k * ts;
    const bool out = !q.allFinite() || !qd.allFinite() || std::abs(q[3]) > lim.max_tilt_rad ||
                     std::abs(q[4]) > lim.max_tilt_rad ||
                     (q.head<3>() - s.initial_q.head<3>()).norm() > lim.max_position_m;
    if (out) return flight;
    ++flight.samples;
    if (k == samples) break;
    s.Sample(t, &reference);
    controller.UpdateInto({k, t, ts, q, qd, reference}, &command);
    const Eigen::VectorXd w = plant.SetCommand(command.w);
    x << q, qd;
    for (int i = 0; i < steps; ++i) {
      derivative(x, w, k1);
      derivative(x + 0.5 * h * k1, w, k2);
      derivative(x + 0.5 * h * k2, w, k3);
      derivative(x + h * k3, w, k4);
      x += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    }
    q = x.head(dofs);
    qd = x.tail(dofs);
  }
  flight.completed = true;
  return flight;
}

int Completed(const std::vector<tuning::SimulationResult>& runs) {
  return static_cast<int>(std::count_if(runs.begin(), runs.end(), [](const tuning::SimulationResult& r) {
    return r.status == tuning::SimulationStatus::kCompleted;
  }));
}

long DerivativeEvaluations(const std::vector<tuning::SimulationResult>& runs) {
  long sum = 0;
  for (const auto& r : runs) sum += r.derivative_evaluations;
  return sum;
}

// LaneRightHandSideNs in 2, 3 and 4 batches of the widest set, and the
// cheapest of them: the strictest limit, whatever count the pool flies in.
nlohmann::json RightHandSideNsByLanes(const toolbox::SimulationConfig& config, double* cheapest) {
  nlohmann::json out;
  *cheapest = std::numeric_limits<double>::infinity();
  for (int batches : {2, 3, 4}) {
    const int lanes = batches * models::FixedLinkDynamics::LaneWidth();
    const double ns = LaneRightHandSideNs(config, lanes);
    out[std::to_string(lanes)] = ns;
    *cheapest = std::min(*cheapest, ns);
  }
  return out;
}

// Nanoseconds per call of each instruction set's right-hand-side kernel
// (models::lanes::Available(), bit-identical to each other) over the first
// `count` of 16 lanes, count 1, 2, 4, 8, 16, at the same states: what a tick
// with few lanes costs in a batch of each width (a batch is paid whole).
nlohmann::json KernelNsPerCall(const toolbox::SimulationConfig& config) {
  constexpr int kLanes = 16;
  const models::FixedLinkDynamics dynamics(config.plant);
  LaneStates s = HoverLanes(config, kLanes);
  const int dofs = s.dofs, inputs = s.inputs;
  solvers::LaneValues &q = s.q, &qd = s.qd, &w = s.w, qdd(dofs * kLanes);
  const auto points = dynamics.points();
  nlohmann::json out;
  for (const models::lanes::InstructionSet& set : models::lanes::Available()) {
    nlohmann::json per_count;
    for (int count : {1, 2, 4, 8, 16})
      per_count[std::to_string(count)] = NanosecondsPer(20000, [&](int) {
        q[0] += 1e-12;
        set.kernel(config.plant, points.data(), static_cast<int>(points.size()), q.data(), qd.data(), w.data(),
                   qdd.data(), kLanes, count, nullptr);
      });
    out[set.name] = {{"batch_width", set.width}, {"ns_per_call_by_lanes", per_count}};
  }
  // One state through the scalar path (what a phase-0 lane evaluated alone
  // would cost), at lane 0's state.
  std::vector<double> q1(dofs), qd1(dofs, 0.1), w1(inputs, 0.0), qdd1(dofs);
  for (int i = 0; i < dofs; ++i) q1[i] = q[i * kLanes];
  w1[0] = w[0];
  out["scalar_ns_per_state"] = NanosecondsPer(20000, [&](int) {
    q1[0] += 1e-12;
    dynamics.Acceleration(q1.data(), qd1.data(), w1.data(), qdd1.data());
  });
  return out;
}

// Nanoseconds per call of each instruction set's inverse dynamics in lanes
// and of its q'' from the kept terms, over the first count of 16 lanes
// (count 1, 2, 4, 8, 16): the controllers' sample hands them the few lanes
// that reach a sample on one tick.
nlohmann::json TorqueKernelNsPerCall(const toolbox::SimulationConfig& config) {
  constexpr int kLanes = 16;
  const models::FixedLinkDynamics dynamics(config.plant);
  LaneStates s = HoverLanes(config, kLanes);
  const int dofs = s.dofs;
  solvers::LaneValues &q = s.q, &qd = s.qd, &w = s.w, qdd(dofs * kLanes, 0.5), force(dofs * kLanes),
                      sn(3 * kLanes), cs(3 * kLanes), kept(dynamics.KeptValuesPerLane() * kLanes);
  const auto points = dynamics.points();
  nlohmann::json out;
  for (const models::lanes::InstructionSet& set : models::lanes::Available()) {
    nlohmann::json inverse, from_kept;
    for (int count : {1, 2, 4, 8, 16}) {
      inverse[std::to_string(count)] = NanosecondsPer(20000, [&](int) {
        q[0] += 1e-12;
        set.inverse_dynamics_lanes(config.plant, points.data(), static_cast<int>(points.size()), q.data(), qd.data(),
                                   qdd.data(), force.data(), sn.data(), cs.data(), kLanes, count, kept.data());
      });
      from_kept[std::to_string(count)] = NanosecondsPer(20000, [&](int) {
        w[0] += 1e-12;
        set.acceleration_kept_lanes(config.plant, kept.data(), w.data(), qdd.data(), kLanes, count, nullptr);
      });
    }
    out[set.name] = {{"batch_width", set.width},
                     {"inverse_dynamics_ns_per_call_by_lanes", inverse},
                     {"acceleration_kept_ns_per_call_by_lanes", from_kept}};
  }
  return out;
}

// The limit / pool ratio measured in pairs: each of `repeats` 1-thread pool
// runs is followed at once by the bare right-hand side's cost in its lanes,
// and the ratio taken within the pair. On a machine whose speed drifts
// (this one's bare right-hand side has read 33 to 61 ns within an hour) the
// pair sees one speed; the median of the pairs' ratios is the figure.
nlohmann::json PairedLimitRatios(const toolbox::SimulationConfig& config, tuning::PidTuningProblem& problem,
                                 const Eigen::MatrixXd& x, int lanes, long evaluations, int repeats) {
  std::vector<double> ratios, wall, ns;
  for (int r = 0; r < repeats; ++r) {
    wall.push_back(Seconds([&] { problem.SimulateBatch(x, 1, false); }));
    ns.push_back(LaneRightHandSideNs(config, lanes));
    ratios.push_back(wall.back() / (1e-9 * ns.back() * double(evaluations)));
  }
  return {{"pool_1_thread_wall_s", wall},
          {"right_hand_side_ns_per_state", ns},
          {"limit_over_pool_1_thread", ratios},
          {"median_limit_over_pool_1_thread", Median(ratios)}};
}

// --pool-only: the pool on `threads` threads `repeats` times, then the lane
// use of one flier and the arithmetic limit (as main's arithmetic_limit), as
// one JSON object.
int PoolOnly(int repeats, int population, std::uint64_t seed, int lanes_asked, int threads) {
  const toolbox::SimulationConfig config = toolbox::DefaultSimulationConfig();
  tuning::PidTuningProblem problem = toolbox::MakeTuningProblem(config);
  const Eigen::MatrixXd x = Population(config, problem, population, seed);
  if (lanes_asked > 0) problem.set_lanes(lanes_asked);
  const int lanes = problem.LanesPerThread(population, 1);  // the 1-thread pool's
  std::vector<double> wall;
  std::vector<tuning::SimulationResult> runs;
  for (int r = 0; r < repeats; ++r)
    wall.push_back(Seconds([&] { runs = problem.SimulateBatch(x, threads, false); }));
  tuning::LaneFlights flier(problem.plant(0).simulator, lanes, false);
  flier.Fly(population, [&](int i) {
    return std::make_unique<tuning::CascadedPidController>(tuning::PidGains::FromVector(x.col(i)),
                                                           config.nominal_model, config.controller_options);
  });
  const double ns = LaneRightHandSideNs(config, lanes);
  const tuning::LaneFlights::Usage u = flier.usage();
  const double limit_s = 1e-9 * ns * double(u.running + u.given_starts);
  double cheapest_ns = 0.0;
  const nlohmann::json by_lanes = RightHandSideNsByLanes(config, &cheapest_ns);
  const double median = Median(wall);
  nlohmann::json out = {{"load_average", LoadAverage()},
                        {"threads", threads},
                        {"lanes_per_thread", problem.LanesPerThread(population, threads)},
                        {"pool_median_wall_s", median},
                        {"wall_s", wall},
                        {"completed_flights", Completed(runs)},
                        {"lanes", lanes},
                        {"right_hand_side_ns_per_state", ns},
                        {"limit_s", limit_s},
                        {"lane_evaluations", u.running + u.given_starts},
                        {"given_starts", u.given_starts},
                        {"phase0_ticks", u.phase0_ticks},
                        {"ticks", u.ticks},
                        {"lanes_handed", u.evaluated},
                        {"lanes_waiting", u.waiting},
                        {"right_hand_side_ns_per_state_by_lanes", by_lanes}};
  if (threads == 1) {  // the limit is one core's
    out["pool_1_thread_median_wall_s"] = median;
    out["limit_over_pool_1_thread"] = median / limit_s;
    out["limit_over_pool_1_thread_cheapest_lanes"] = median / limit_s * ns / cheapest_ns;
    out["paired"] = PairedLimitRatios(config, problem, x, lanes, u.running + u.given_starts, repeats);
  }
  std::cout << out.dump(2) << "\n";
  return 0;
}

// What bounds a generation's pool: its flights' lane evaluations (from the
// one-at-a-time results, which the pool reproduces bit for bit) against the
// longest flight's. One flight is one lane's sequence of ticks, so a pool of
// T threads x L lanes takes at least max(work / (T L), longest) ticks; where
// the longest flight is the larger, more threads cannot shorten it. Flies
// the pool on 1 and `threads` threads (`repeats` times each, alternating)
// and reports the ticks' bounds beside the wall times.
int CriticalPath(int repeats, int threads, const std::string& front_csv) {
  const toolbox::SimulationConfig config = toolbox::DefaultSimulationConfig();
  tuning::PidTuningProblem problem = toolbox::MakeTuningProblem(config);
  const Eigen::MatrixXd x = front_csv.empty() ? Population(config, problem, 120, 1)
                                              : toolbox::ReadFrontTable(front_csv).Gains(config.plant.num_links());
  const int count = static_cast<int>(x.cols());
  const std::vector<tuning::SimulationResult> runs = problem.SimulateBatch(x, 1, false);
  long work = 0, longest = 0;
  for (const tuning::SimulationResult& r : runs) work += r.derivative_evaluations, longest = std::max(longest, r.derivative_evaluations);
  nlohmann::json by_threads;
  std::vector<double> wall[2];
  for (int r = 0; r < repeats; ++r)
    for (int k = 0; k < 2; ++k) wall[k].push_back(Seconds([&] { problem.SimulateBatch(x, k ? threads : 1, false); }));
  for (int k = 0; k < 2; ++k) {
    const int t = k ? threads : 1, lanes = problem.LanesPerThread(count, t);
    const double work_ticks = static_cast<double>(work) / (t * lanes);
    by_threads[std::to_string(t)] = {{"lanes_per_thread", lanes},
                                     {"work_per_lane", work_ticks},
                                     {"longest_over_work_per_lane", static_cast<double>(longest) / work_ticks},
                                     {"pool_wall_s", wall[k]},
                                     {"pool_median_wall_s", Median(wall[k])}};
  }
  const nlohmann::json out = {{"load_average", LoadAverage()},
                              {"population", front_csv.empty() ? "the default's generation 0 (120 gain sets)" : front_csv},
                              {"flights", count},
                              {"completed_flights", Completed(runs)},
                              {"lane_evaluations", work},
                              {"longest_flight_evaluations", longest},
                              {"threads", by_threads},
                              {"scaling", Median(wall[0]) / Median(wall[1])}};
  std::cout << out.dump(2) << "\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc > 1 && std::string(argv[1]) == "--help") {
    std::cout << "usage: bench_throughput [repeats=3] [population=120] [rk4_steps=4] [seed=1]\n"
                 "       bench_throughput --pool-only [repeats=3] [population=120] [seed=1] [lanes=0: the default] "
                 "[threads=1]\n"
                 "       bench_throughput --kernels\n"
                 "       bench_throughput --critical-path [repeats=3] [threads=2] [front.csv: its rows' gains]\n";
    return 0;
  }
  if (argc > 1 && std::string(argv[1]) == "--kernels") {  // the kernels' costs per call alone
    const toolbox::SimulationConfig config = toolbox::DefaultSimulationConfig();
    const nlohmann::json out = {{"load_average", LoadAverage()},
                                {"right_hand_side_kernels", KernelNsPerCall(config)},
                                {"torque_kernels", TorqueKernelNsPerCall(config)}};
    std::cout << out.dump(2) << "\n";
    return 0;
  }
  auto arg = [&](int i, long fallback, long lo, long hi) { return bench::Argument(argc, argv, i, fallback, lo, hi); };
  if (argc > 1 && std::string(argv[1]) == "--critical-path")
    return CriticalPath(static_cast<int>(arg(2, 3, 1, 100)), static_cast<int>(arg(3, 2, 2, 64)), argc > 4 ? argv[4] : "");
  if (argc > 1 && std::string(argv[1]) == "--pool-only") return PoolOnly(static_cast<int>(arg(2, 3, 1, 1000)),
                                                                         static_cast<int>(arg(3, 120, 2, 10000)),
                                                                         static_cast<std::uint64_t>(arg(4, 1, 0, 1L << 40)),
                                                                         static_cast<int>(arg(5, 0, 0, 64)),
                                                                         static_cast<int>(arg(6, 1, 1, 64)));
  const int repeats = static_cast<int>(arg(1, 3, 1, 100));
  const int population = static_cast<int>(arg(2, 120, 2, 10000));
  const int rk4_steps = static_cast<int>(arg(3, 4, 1, 1000));
  const std::uint64_t seed = static_cast<std::uint64_t>(arg(4, 1, 0, 1L << 40));

  nlohmann::json out;
  out["load_average_at_start"] = LoadAverage();
  out["cpus"] = std::thread::hardware_concurrency();
  out["lanes"] = tuning::LaneFlights::DefaultLanes();
  out["population"] = population;
  out["repeats"] = repeats;
  out["notes"] = {
      {"lanes", "0: one at a time; else the SIMD lanes per thread"},
      {"lane_use", "pool_1_thread's lane evaluations: offered = ticks x lanes, evaluated = handed to the right-hand "
                   "side (up to the last lane doing work), running = used by a flight, waiting = a flight's lane waiting "
                   "for its stage's phase (the lanes move in step); running_of_offered is the share that did work; "
                   "phase0_ticks: the ticks that evaluate f(x) of the lanes starting an interval while the others "
                   "wait, with phase0_running_per_tick lanes each; given_starts: the intervals' f(x) formed instead "
                   "from their controllers' kept terms, outside the ticks (exact measurement, the plant's model)"},
      {"arithmetic_limit", "the pool_1_thread lane evaluations (lane_use.running + given_starts) at the bare right-hand side's "
                           "cost in as many lanes, measured in this run: the most flights per second per core "
                           "an integrator with free stages, controller and metrics could reach; "
                           "limit_over_pool_1_thread_cheapest_lanes takes the cheapest cost of 2, 3 or 4 "
                           "batches instead; paired: each of `repeats` 1-thread pool runs followed at once by the "
                           "right-hand side's cost, the ratio taken within each pair (one machine speed per pair), "
                           "and their median"},
      {"torque_kernels", "each instruction set's inverse dynamics in lanes and q'' from its kept terms, ns per "
                         "call over the first 1, 2, 4, 8 or 16 of 16 lanes (a controllers' sample hands them the "
                         "few lanes at a sample on one tick)"},
      {"right_hand_side_kernels", "each instruction set's kernel (bit-identical to the others), ns per call over the "
                                  "first 1, 2, 4, 8 or 16 of 16 lanes: a batch is paid whole; scalar_ns_per_state: one state "
                                  "through the scalar path (FixedLinkDynamics::Acceleration, bit-identical)"},
      {"ratios", "quotients of median wall times in this run (a speed-up), not of flights per second per core"},
      {"independent_rk4_1_thread.completed_flights",
       "may differ from sera's count: the reference stops a flight only for tilt, position and non-finite states, "
       "not for speed or angular rate"}};
  const toolbox::SimulationConfig config = toolbox::DefaultSimulationConfig();
  tuning::PidTuningProblem problem = toolbox::MakeTuningProblem(config);
  const Eigen::MatrixXd x = Population(config, problem, population, seed);
  const int lanes = problem.LanesPerThread(population, 1);  // the 1-thread pool's (the default count)

  struct Mode {
    std::string name;
    int threads;
    int lanes;  // -1: the default, as a tune flies (PidTuningProblem::LanesPerThread)
  };
  const std::vector<Mode> modes = {
      {"one_at_a_time_1_thread", 1, 0}, {"pool_1_thread", 1, -1}, {"pool_2_threads", 2, -1}};
  nlohmann::json results;
  std::vector<double> medians;
  int completed = -1;
  for (const Mode& m : modes) {
    problem.set_lanes(m.lanes);
    std::vector<double> wall;
    std::vector<tuning::SimulationResult> runs;
    for (int r = 0; r < repeats; ++r) wall.push_back(Seconds([&] { runs = problem.SimulateBatch(x, m.threads, false); }));
    const double median = Median(wall);
    medians.push_back(median);
    if (completed >= 0 && Completed(runs) != completed) {
      std::cerr << m.name << ": " << Completed(runs) << " flights completed, the first mode " << completed << "\n";
      return 1;
    }
    completed = Completed(runs);
    results[m.name] = {{"threads", m.threads},
                       {"lanes", m.lanes < 0 ? problem.LanesPerThread(population, m.threads) : m.lanes},
                       {"wall_s", wall},
                       {"median_wall_s", median},
                       {"flights_per_s", population / median},
                       {"flights_per_s_per_core", population / median / m.threads},
                       {"right_hand_sides_per_sample",
                        double(DerivativeEvaluations(runs)) / (population * (config.scenario.num_samples() + 1.0))}};
    std::cerr << m.name << " done\n";
  }
  // The lanes' use once the pool empties, from one flier on this thread.
  {
    const tuning::ClosedLoopSimulator& simulator = problem.plant(0).simulator;
    tuning::LaneFlights flier(simulator, lanes, false);
    flier.Fly(population, [&](int i) {
      return std::make_unique<tuning::CascadedPidController>(tuning::PidGains::FromVector(x.col(i)),
                                                             config.nominal_model, config.controller_options);
    });
    const tuning::LaneFlights::Usage u = flier.usage();
    results["pool_1_thread"]["lane_use"] = {{"ticks", u.ticks},
                                             {"offered", u.offered},
                                             {"evaluated", u.evaluated},
                                             {"running", u.running},
                                             {"waiting", u.waiting},
                                             {"running_of_offered", double(u.running) / u.offered},
                                             {"phase0_ticks", u.phase0_ticks},
                                             {"phase0_running_per_tick",
                                              u.phase0_ticks > 0 ? double(u.phase0_running) / u.phase0_ticks : 0.0},
                                             {"given_starts", u.given_starts}};
    // The arithmetic limit: the pool's lane evaluations at the bare right-hand
    // side's cost, nothing else (no integrator, controller or metrics).
    // Every evaluation a flight needs, in a tick or given at an interval's
    // start (those cost the pool less than a whole right-hand side).
    const long needed = u.running + u.given_starts;
    const double ns = LaneRightHandSideNs(config, lanes);
    const double limit_s = 1e-9 * ns * double(needed);
    const double measured = results["pool_1_thread"]["flights_per_s_per_core"].get<double>();
    double cheapest_ns = 0.0;
    const nlohmann::json by_lanes = RightHandSideNsByLanes(config, &cheapest_ns);
    results["arithmetic_limit"] = {{"lanes", lanes},
                                   {"right_hand_side_ns_per_state", ns},
                                   {"right_hand_side_ns_per_state_by_lanes", by_lanes},
                                   {"limit_over_pool_1_thread_cheapest_lanes",
                                    population / limit_s / measured * ns / cheapest_ns},
                                   {"lane_evaluations", needed},
                                   {"seconds", limit_s},
                                   {"flights_per_s_per_core", population / limit_s},
                                   {"limit_over_pool_1_thread", population / limit_s / measured}};
    problem.set_lanes(-1);  // the default, as pool_1_thread flew
    results["arithmetic_limit"]["paired"] = PairedLimitRatios(config, problem, x, lanes, needed, repeats);
    results["right_hand_side_kernels"] = KernelNsPerCall(config);
    results["torque_kernels"] = TorqueKernelNsPerCall(config);
  }
  // The independent reference.
  {
    std::vector<double> wall;
    long samples = 0;
    int reference_completed = 0;
    for (int r = 0; r < repeats; ++r) {
      samples = 0;
      reference_completed = 0;
      wall.push_back(Seconds([&] {
        for (int i = 0; i < population; ++i) {
          const ReferenceFlight f = FlyReference(config, x.col(i), rk4_steps);
          samples += f.samples;
          reference_completed += f.completed;
        }
      }));
    }
    const double median = Median(wall);
    results["independent_rk4_1_thread"] = {{"rk4_steps_per_sample", rk4_steps},
                                           {"right_hand_sides_per_sample", 4 * rk4_steps},
                                           {"wall_s", wall},
                                           {"median_wall_s", median},
                                           {"flights_per_s", population / median},
                                           {"flights_per_s_per_core", population / median},
                                           {"completed_flights", reference_completed},
                                           {"samples_flown", samples}};
    medians.push_back(median);
  }
  out["results"] = results;
  out["completed_flights"] = completed;
  out["ratios"] = {{"pool_1_thread_over_one_at_a_time", medians[0] / medians[1]},
                   {"pool_2_threads_over_pool_1_thread", medians[1] / medians[2]},
                   {"pool_1_thread_over_independent_rk4", medians[3] / medians[1]},
                   {"pool_2_threads_over_independent_rk4", medians[3] / medians[2]}};
  out["load_average_at_end"] = LoadAverage();
  std::cout << out.dump(2) << "\n";
  return 0;
}
