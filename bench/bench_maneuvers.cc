// A multi-scenario tuning's workload (issue 21): one generation of
// examples/configs/maneuvers.yaml (6 maneuvers, so 6 flight cases per gain
// set, all in SIMD lanes, the pick-up's payload event splitting its lane's
// sample interval), its generation-0 population flown
//   - as the tuner flies a generation (PidTuningProblem::SimulateBatch) on 1
//     and 2 threads: wall time and flights per second;
//   - case by case in lanes on 1 thread (LaneFlights::FlyPool): the lanes'
//     use, running lane evaluations over offered ones.
// Prints JSON with the load average before and after; quote ratios from one
// run on a quiet machine.
//
// Usage: bench_maneuvers [repeats=3] [population=60] [seed=1]
#include <chrono>
#include <cstdlib>
#include <iostream>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>

#include "bench/bench_common.h"
#include "sera/tuning/cascaded_pid_controller.h"
#include "sera/tuning/lane_flights.h"

using namespace sera;
using Clock = std::chrono::steady_clock;

namespace {

// The lanes' use over every case that flies in lanes, on 1 thread.
nlohmann::json LaneUse(const tuning::PidTuningProblem& problem, const Eigen::MatrixXd& x) {
  tuning::LaneFlights::Usage total;
  int cases = 0;
  for (int p = 0; p < problem.num_plants(); ++p) {
    const tuning::PlantCase& c = problem.plant(p);
    if (!tuning::LaneFlights::Supports(c.simulator)) continue;
    ++cases;
    tuning::LaneFlights flier(c.simulator, problem.lanes(), false);
    flier.Fly(static_cast<int>(x.cols()), [&](int i) -> std::unique_ptr<tuning::Controller> {
      return std::make_unique<tuning::CascadedPidController>(tuning::PidGains::FromVector(x.col(i)), c.nominal_model,
                                                             problem.controller_options());
    });
    const tuning::LaneFlights::Usage u = flier.usage();
    total.ticks += u.ticks, total.offered += u.offered, total.evaluated += u.evaluated, total.running += u.running;
  }
  return {{"cases_in_lanes", cases},
          {"ticks", total.ticks},
          {"offered", total.offered},
          {"evaluated", total.evaluated},
          {"running", total.running},
          {"running_of_offered", static_cast<double>(total.running) / static_cast<double>(total.offered)}};
}

}  // namespace

int main(int argc, char** argv) {
  if (argc > 1 && std::string(argv[1]) == "--help") {
    std::cout << "usage: bench_maneuvers [repeats=3] [population=60] [seed=1]\n";
    return 0;
  }
  auto arg = [&](int i, long fallback, long lo, long hi) { return bench::Argument(argc, argv, i, fallback, lo, hi); };
  const int repeats = static_cast<int>(arg(1, 3, 1, 100));
  const int population = static_cast<int>(arg(2, 60, 2, 10000));
  const std::uint64_t seed = static_cast<std::uint64_t>(arg(3, 1, 0, 1L << 40));

  nlohmann::json out;
  out["load_average_at_start"] = bench::LoadAverage();
  out["cpus"] = std::thread::hardware_concurrency();
  const toolbox::SimulationConfig config =
      toolbox::LoadSimulationConfig(std::string(SERA_SOURCE_DIR) + "/examples/configs/maneuvers.yaml");
  const tuning::PidTuningProblem problem = toolbox::MakeTuningProblem(config);
  const Eigen::MatrixXd x = bench::Population(config, problem, population, seed);
  out["config"] = "examples/configs/maneuvers.yaml";
  out["population"] = population;
  out["flight_cases_per_gain_set"] = problem.num_plants();
  out["flights_per_generation"] = population * problem.num_plants();
  out["lanes"] = problem.lanes();
  out["repeats"] = repeats;
  out["notes"] = {{"generation", "SimulateBatch of the whole population over every flight case, median wall time"},
                  {"lane_use", "lane evaluations on 1 thread, case by case: offered = ticks x lanes, running = used by "
                               "a flight; running_of_offered is the share that did work"}};
  std::vector<double> medians;
  for (int threads : {1, 2}) {
    std::vector<double> wall;
    for (int r = 0; r < repeats; ++r) {
      const auto t0 = Clock::now();
      problem.SimulateBatch(x, threads, false);
      wall.push_back(std::chrono::duration<double>(Clock::now() - t0).count());
    }
    medians.push_back(bench::Median(wall));
    out["generation"][std::to_string(threads) + "_threads"] = {
        {"wall_s", wall}, {"median_s", medians.back()},
        {"flights_per_s", population * problem.num_plants() / medians.back()}};
  }
  out["generation"]["speedup_2_threads"] = medians[0] / medians[1];
  out["lane_use"] = LaneUse(problem, x);
  out["load_average_at_end"] = bench::LoadAverage();
  std::cout << out.dump(2) << "\n";
  return 0;
}
