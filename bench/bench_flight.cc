// Times one 32 s flight of the seed's case (set 4 and sets 5, 6): median and
// minimum wall and thread-CPU ms over repeats, G1 and the right-hand sides.
// Uses only ClosedLoopSimulator's oldest API unless NEW_API is defined (the
// CMake build defines it, for the arguments), so the same file compiles
// against this starting point (commit e811e8e) for the speed-up
// measured on the same machine in the same run (both record the trajectory):
//   g++ -O3 -DNDEBUG -std=c++20 -I<tree> -isystem /usr/include/eigen3 bench/bench_flight.cc
//       <tree>/build/release/{tuning,models,solvers}/lib*.a -lsundials_* -fopenmp
// Usage (NEW_API): bench_flight [repeats=20] [integrator] [rtol (atol = rtol / 100)] [rk4_steps]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <string>
#include <vector>
#include "sera/tuning/cascaded_pid_controller.h"
#include "sera/tuning/closed_loop_simulator.h"
using namespace sera;
static double Cpu() { timespec t{}; clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t); return t.tv_sec + 1e-9 * t.tv_nsec; }
int main(int argc, char** argv) {
  const int repeats = argc > 1 ? std::atoi(argv[1]) : 20;
  const auto params = models::AerialManipulatorParameters::Seed();
  tuning::SimulationOptions options;
#ifdef NEW_API
  if (argc > 2) options.integrator = tuning::ParseIntegratorKind(argv[2]);
  options.embedded_rk.relative_tolerance = argc > 3 ? std::atof(argv[3]) : options.embedded_rk.relative_tolerance;
  options.embedded_rk.absolute_tolerance = 1e-2 * options.embedded_rk.relative_tolerance;
  if (argc > 4) options.rk4.steps_per_interval = std::atoi(argv[4]);
#endif
  const tuning::ClosedLoopSimulator sim(params, {}, tuning::Scenario::Seed(3), options);
  for (const std::string set : {"set4", "set5", "set6"}) {
    std::vector<double> wall, cpu;
    double g1 = 0; long evals = 0;
    for (int r = 0; r < repeats; ++r) {
      tuning::CascadedPidController pid(tuning::PidGains::Named(set, 3), params, {});
      const auto t0 = std::chrono::steady_clock::now();
      const double c0 = Cpu();
      const auto res = sim.Run(pid);  // records the trajectory, as the oldest API always did
      cpu.push_back(1e3 * (Cpu() - c0));
      wall.push_back(1e3 * std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
      g1 = res.metrics.g1; evals = res.derivative_evaluations;
    }
    std::sort(wall.begin(), wall.end()); std::sort(cpu.begin(), cpu.end());
    std::printf("{\"gains\": \"%s\", \"median_wall_ms\": %.3f, \"min_wall_ms\": %.3f, \"median_thread_cpu_ms\": %.3f, \"min_thread_cpu_ms\": %.3f, \"g1\": %.12g, \"derivative_evaluations\": %ld}\n",
                set.c_str(), wall[wall.size() / 2], wall[0], cpu[cpu.size() / 2], cpu[0], g1, evals);
  }
}
