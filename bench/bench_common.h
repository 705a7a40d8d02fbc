#pragma once
// What every bench reports beside its timings: the machine's load and the
// median of repeated runs, and a tuning's generation-0 population.
// Header-only, for the bench programs alone.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "sera/solvers/random_stream.h"
#include "sera/toolbox/config/simulation_config.h"
#include "sera/toolbox/jobs/tune_case.h"
#include "sera/tuning/pid_tuning_problem.h"

namespace sera::bench {

/// Positional argument i as an integer in [lo, hi], `fallback` when absent;
/// exits 2 naming it when out of range.
inline long Argument(int argc, char** argv, int i, long fallback, long lo, long hi) {
  const long v = argc > i ? std::atol(argv[i]) : fallback;
  if (v < lo || v > hi) {
    std::fprintf(stderr, "argument %d: expected %ld..%ld, got %ld\n", i, lo, hi, v);
    std::exit(2);
  }
  return v;
}

/// A tuning's generation-0 population: the warm start, then uniform draws in
/// the bounds (seeded per member) up to `population`.
inline Eigen::MatrixXd Population(const toolbox::SimulationConfig& config, const tuning::PidTuningProblem& problem,
                                  int population, std::uint64_t seed) {
  const Eigen::MatrixXd warm = toolbox::InitialPopulation(config);
  const Eigen::VectorXd lo = problem.LowerBounds(), hi = problem.UpperBounds();
  Eigen::MatrixXd x(problem.NumVariables(), population);
  for (int i = 0; i < population; ++i) {
    if (i < warm.cols()) {
      x.col(i) = warm.col(i).cwiseMax(lo).cwiseMin(hi);
      continue;
    }
    solvers::RandomStream rng(seed, 0, static_cast<std::uint64_t>(i));
    for (int j = 0; j < x.rows(); ++j) x(j, i) = lo[j] + (hi[j] - lo[j]) * rng.Uniform01();
  }
  return x;
}

/// /proc/loadavg as it reads now (the 1, 5 and 15 min loads, tasks, last pid).
inline std::string LoadAverage() {
  std::ifstream in("/proc/loadavg");
  std::string line;
  std::getline(in, line);
  return line;
}

/// The median (the mean of the middle two for an even count); NaN when empty.
inline double Median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

/// Wall nanoseconds per call of f(i), over count calls.
template <typename F>
double NanosecondsPer(int count, F&& f) {
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < count; ++i) f(i);
  return 1e9 * std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / count;
}

}  // namespace sera::bench
