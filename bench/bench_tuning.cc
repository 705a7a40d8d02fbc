// Wall time of the full default tuning run (seed Table 5.1 plant, §5.5
// scenario, Table 5.2 NSGA-II: population 60, 50 generations, 3060
// simulations) with 1 and 2 threads, and the speed-up. Prints JSON.
// Usage: bench_tuning [generations] [integrator]   (default 50, the default integrator)
// The load average is recorded before and after (timings on a shared machine
// mean little without it).
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <string>

#include <nlohmann/json.hpp>

#include "sera/solvers/nsga2.h"
#include "bench/bench_common.h"
#include "bench/seed_case.h"
#include "sera/tuning/pid_tuning_problem.h"

using namespace sera;

using sera::bench::LoadAverage;

int main(int argc, char** argv) {
  if (argc > 1 && std::string(argv[1]) == "--help") {
    std::cout << "usage: bench_tuning [generations=50] [integrator]\n";
    return 0;
  }
  const int generations = argc > 1 ? std::max(0, std::atoi(argv[1])) : 50;
  bench::SeedCase config;
  if (argc > 2) config.simulation.integrator = tuning::ParseIntegratorKind(argv[2]);
  nlohmann::json out;
  out["load_average_at_start"] = LoadAverage();
  out["case"] = "seed default: Table 5.1 plant, 5.5 scenario, population 60";
  out["generations"] = generations;
  out["integrator"] = tuning::ToString(config.simulation.integrator);
  out["rk4_steps_per_sample"] = config.simulation.rk4.steps_per_interval;
  double one_thread = 0.0;
  std::string first_front;
  for (int threads : {1, 2}) {
    const tuning::PidTuningProblem problem(config.MakeSimulator(), config.nominal_model,
                                           config.controller_options, {});
    solvers::Nsga2Options options;
    options.generations = generations;
    options.num_threads = threads;
    const auto t0 = std::chrono::steady_clock::now();
    const solvers::Summary summary = solvers::Nsga2(options).Solve(problem);
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (threads == 1) one_thread = wall;
    std::string front;
    char number[64];
    for (const auto& s : summary.solutions) {
      std::snprintf(number, sizeof number, "%.17g,%.17g;", s.f[0], s.f[1]);
      front += number;
    }
    if (threads == 1) first_front = front;
    out["runs"].push_back({{"threads", threads},
                           {"wall_time_s", wall},
                           {"evaluations", summary.evaluations},
                           {"diverged_evaluations", problem.diverged_evaluations()},
                           {"ms_per_simulation_per_thread", 1e3 * wall * threads / summary.evaluations},
                           {"front_size", summary.solutions.size()},
                           {"front_identical_to_1_thread", front == first_front}});
    if (threads == 2) out["speedup_2_threads"] = one_thread / wall;
  }
  out["load_average_at_end"] = LoadAverage();
  std::cout << out.dump(2) << "\n";
}
