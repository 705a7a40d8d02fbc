// Wall time of the full default tuning run (seed Table 5.1 plant, §5.5
// scenario, Table 5.2 NSGA-II: population 60, 50 generations, 3060
// simulations) with 1 and 2 threads, and the speed-up. Prints JSON.
// Usage: bench_tuning [generations]   (default 50)
#include <chrono>
#include <cstdlib>
#include <iostream>

#include <nlohmann/json.hpp>

#include "solvers/nsga2.h"
#include "toolbox/simulation_config.h"
#include "tuning/pid_tuning_problem.h"

using namespace sera;

int main(int argc, char** argv) {
  const int generations = argc > 1 ? std::max(0, std::atoi(argv[1])) : 50;
  toolbox::SimulationConfig config;
  nlohmann::json out;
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
    for (const auto& s : summary.solutions) front += std::to_string(s.f[0]) + "," + std::to_string(s.f[1]) + ";";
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
  std::cout << out.dump(2) << "\n";
}
