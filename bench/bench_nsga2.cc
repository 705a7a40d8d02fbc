// NSGA-II bench, printed as one JSON document on stdout:
//  1. sera's NSGA-II against pagmo2's (when built with pagmo) on ZDT1-4,
//     ZDT6 and DTLZ2 at equal settings, evaluations and seeds: wall time per
//     generation and final hypervolume (as a fraction of the true front's);
//  2. the non-dominated sort alone, sera's O(N log N)-class sort against the
//     O(M N^2) one of Deb et al. 2002, for 1,000 and 10,000 points;
//  3. the speed-up of 2 threads over 1 on a problem whose evaluation costs
//     about as much as a short simulation.
// Timings are only meaningful on a quiet machine: the JSON records the load.
//
// Run: build/release/bench/bench_nsga2 [--only pagmo|sort|threads] > nsga2.json
// (all parts: about a minute)

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <iostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "bench/bench_common.h"
#include "sera/solvers/benchmark_problems.h"
#include "sera/solvers/dominance.h"
#include "sera/solvers/indicators.h"
#include "sera/solvers/nsga2.h"
#include "sera/solvers/random_stream.h"

#ifdef SERA_HAVE_PAGMO
#include <pagmo/algorithms/nsga2.hpp>
#include <pagmo/population.hpp>
#include <pagmo/problem.hpp>
#include <pagmo/problems/dtlz.hpp>
#include <pagmo/problems/zdt.hpp>
#include <pagmo/utils/hypervolume.hpp>
#endif

using sera::bench::LoadAverage;
using sera::bench::Median;

namespace {

using sera::solvers::BenchmarkProblem;
using Clock = std::chrono::steady_clock;

constexpr int kPopulation = 100;
constexpr int kGenerations = 250;
constexpr int kSeeds = 21;

double Seconds(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

double Mean(const std::vector<double>& v) {
  double total = 0.0;
  for (double x : v) total += x;
  return total / static_cast<double>(v.size());
}

// Hypervolume of the non-dominated points of a final population (m x N).
double FrontHypervolume(const Eigen::MatrixXd& f, const Eigen::VectorXd& reference) {
  const std::vector<int> front = sera::solvers::NonDominatedIndices(f);
  Eigen::MatrixXd points(f.rows(), static_cast<Eigen::Index>(front.size()));
  for (std::size_t k = 0; k < front.size(); ++k) points.col(k) = f.col(front[k]);
  return sera::solvers::Hypervolume(points, reference);
}

nlohmann::json CompareWithPagmo() {
  nlohmann::json rows = nlohmann::json::array();
  for (const std::string name : {"zdt1", "zdt2", "zdt3", "zdt4", "zdt6", "dtlz2"}) {
    const auto problem = sera::solvers::MakeBenchmarkProblem(name);
    const Eigen::VectorXd reference = problem->ReferencePoint();
    const double best = problem->TrueFrontHypervolume(reference);
    const double mutation = 1.0 / problem->NumVariables();
    std::vector<double> ours_time, ours_hv;
    for (int seed = 1; seed <= kSeeds; ++seed) {
      sera::solvers::Nsga2Options options;
      options.population_size = kPopulation;
      options.generations = kGenerations;
      options.crossover_probability = 0.9;
      options.crossover_eta = 20.0;
      options.mutation_probability = mutation;
      options.mutation_eta = 20.0;
      options.seed = static_cast<std::uint64_t>(seed);
      options.num_threads = 1;
      const auto start = Clock::now();
      const sera::solvers::Summary summary = sera::solvers::Nsga2(options).Solve(*problem);
      ours_time.push_back(Seconds(start) / kGenerations);
      Eigen::MatrixXd f(problem->NumObjectives(), static_cast<Eigen::Index>(summary.solutions.size()));
      for (std::size_t k = 0; k < summary.solutions.size(); ++k) f.col(k) = summary.solutions[k].f;
      ours_hv.push_back(sera::solvers::Hypervolume(f, reference) / best);
    }
    nlohmann::json row = {
        {"problem", name},
        {"true_front_hypervolume", best},
        {"reference_point", std::vector<double>(reference.data(), reference.data() + reference.size())},
        {"sera", {{"median_time_per_generation_s", Median(ours_time)},
                  {"median_hypervolume_ratio", Median(ours_hv)},
                  {"mean_hypervolume_ratio", Mean(ours_hv)},
                  {"hypervolume_ratios", ours_hv}}},
    };
#ifdef SERA_HAVE_PAGMO
    pagmo::problem pagmo_problem = name == "dtlz2"
                                       ? pagmo::problem(pagmo::dtlz(2, 12, 3))
                                       : pagmo::problem(pagmo::zdt(static_cast<unsigned>(name[3] - '0'),
                                                                   static_cast<unsigned>(problem->NumVariables())));
    std::vector<double> their_time, their_hv;
    double max_objective_difference = 0.0;
    double pagmo_hv_difference = 0.0;
    for (int seed = 1; seed <= kSeeds; ++seed) {
      pagmo::population population(pagmo_problem, kPopulation, static_cast<unsigned>(seed));
      pagmo::nsga2 algorithm(kGenerations, 0.9, 20.0, mutation, 20.0, static_cast<unsigned>(seed));
      const auto start = Clock::now();
      population = algorithm.evolve(population);
      their_time.push_back(Seconds(start) / kGenerations);
      const auto& xs = population.get_x();
      const auto& fs = population.get_f();
      Eigen::MatrixXd f(problem->NumObjectives(), static_cast<Eigen::Index>(fs.size()));
      for (std::size_t k = 0; k < fs.size(); ++k) {
        // Re-evaluate with sera's definition: both must agree on the problem.
        Eigen::VectorXd x = Eigen::Map<const Eigen::VectorXd>(xs[k].data(), static_cast<Eigen::Index>(xs[k].size()));
        Eigen::VectorXd mine(problem->NumObjectives()), g(0);
        problem->Evaluate(x, mine, g);
        for (Eigen::Index r = 0; r < f.rows(); ++r) {
          f(r, k) = fs[k][r];
          max_objective_difference = std::max(max_objective_difference, std::abs(mine[r] - fs[k][r]));
        }
      }
      const double hv = FrontHypervolume(f, reference);
      their_hv.push_back(hv / best);
      // Cross-check sera's hypervolume with pagmo's own on pagmo's front.
      std::vector<std::vector<double>> inside;
      for (const auto& point : fs) {
        bool within = true;
        for (std::size_t r = 0; r < point.size(); ++r) within = within && point[r] < reference[r];
        if (within) inside.push_back(point);
      }
      if (!inside.empty()) {
        const double theirs = pagmo::hypervolume(inside).compute(
            std::vector<double>(reference.data(), reference.data() + reference.size()));
        pagmo_hv_difference = std::max(pagmo_hv_difference, std::abs(theirs - hv));
      }
    }
    row["pagmo"] = {{"median_time_per_generation_s", Median(their_time)},
                    {"median_hypervolume_ratio", Median(their_hv)},
                    {"mean_hypervolume_ratio", Mean(their_hv)},
                    {"hypervolume_ratios", their_hv}};
    row["check_max_objective_difference_sera_vs_pagmo_problem"] = max_objective_difference;
    row["check_max_hypervolume_difference_sera_vs_pagmo_hypervolume"] = pagmo_hv_difference;
    row["time_ratio_sera_over_pagmo"] = Median(ours_time) / Median(their_time);
#endif
    rows.push_back(row);
    std::cerr << "  " << name << " done\n";
  }
  return rows;
}

Eigen::MatrixXd SortInput(int m, int n, bool one_front, std::uint64_t seed) {
  sera::solvers::RandomStream rng(seed, m, n);
  Eigen::MatrixXd f(m, n);
  for (int c = 0; c < n; ++c) {
    for (int r = 0; r < m; ++r) f(r, c) = rng.Uniform01();
    // Points on the simplex sum f = 1 are mutually non-dominated.
    if (one_front) f.col(c) /= f.col(c).sum();
  }
  return f;
}

double TimeSort(const std::function<sera::solvers::NonDominatedSorting(const Eigen::MatrixXd&)>& sort,
                const Eigen::MatrixXd& f, int repeats, int* fronts) {
  std::vector<double> times;
  for (int k = 0; k < repeats; ++k) {
    const auto start = Clock::now();
    const sera::solvers::NonDominatedSorting result = sort(f);
    times.push_back(Seconds(start));
    *fronts = static_cast<int>(result.fronts.size());
  }
  return Median(times);
}

nlohmann::json CompareSorts() {
  nlohmann::json rows = nlohmann::json::array();
  for (int m : {2, 3}) {
    for (int n : {1000, 10000}) {
      for (bool one_front : {false, true}) {
        const Eigen::MatrixXd f = SortInput(m, n, one_front, 99);
        const int repeats = n == 1000 ? 21 : 3;
        int fast_fronts = 0, deb_fronts = 0;
        const double fast = TimeSort([](const Eigen::MatrixXd& x) { return sera::solvers::NonDominatedSort(x); },
                                     f, repeats, &fast_fronts);
        const double deb = TimeSort([](const Eigen::MatrixXd& x) { return sera::solvers::DebNonDominatedSort(x); },
                                    f, repeats, &deb_fronts);
        const bool same = sera::solvers::NonDominatedSort(f).rank == sera::solvers::DebNonDominatedSort(f).rank;
        rows.push_back({{"objectives", m},
                        {"points", n},
                        {"input", one_front ? "one front (simplex)" : "uniform in the unit cube"},
                        {"fronts", fast_fronts},
                        {"sera_sort_s", fast},
                        {"deb_2002_sort_s", deb},
                        {"speed_up", deb / fast},
                        {"same_ranks", same}});
        std::cerr << "  sort m=" << m << " n=" << n << (one_front ? " one front" : " cube") << " done\n";
      }
    }
  }
  return rows;
}

// ZDT1 whose every evaluation also burns a fixed amount of arithmetic, to
// stand for an evaluation that runs a simulation.
class ExpensiveZdt1 final : public sera::solvers::Problem {
 public:
  explicit ExpensiveZdt1(int work) : work_(work) {}
  std::string Name() const override { return "expensive_zdt1"; }
  int NumObjectives() const override { return 2; }
  Eigen::VectorXd LowerBounds() const override { return zdt1_.LowerBounds(); }
  Eigen::VectorXd UpperBounds() const override { return zdt1_.UpperBounds(); }
  bool Evaluate(sera::solvers::ConstVectorRef x, sera::solvers::VectorRef f,
                sera::solvers::VectorRef g) const override {
    double acc = 0.0;
    for (int i = 0; i < work_; ++i) acc += std::sin(acc + x[i % x.size()]);
    if (!zdt1_.Evaluate(x, f, g)) return false;
    f[0] += 0.0 * acc;  // keeps the work from being optimised away
    return std::isfinite(acc);
  }

 private:
  sera::solvers::Zdt zdt1_{1};
  int work_;
};

nlohmann::json ThreadSpeedUp() {
  const ExpensiveZdt1 problem(5000);
  sera::solvers::Nsga2Options options;  // Table 5.2: population 60
  options.generations = 20;
  std::vector<double> times[2];
  sera::solvers::Summary last[2];
  for (int repeat = 0; repeat < 3; ++repeat) {
    for (int t = 0; t < 2; ++t) {
      options.num_threads = t + 1;
      const auto start = Clock::now();
      last[t] = sera::solvers::Nsga2(options).Solve(problem);
      times[t].push_back(Seconds(start));
    }
  }
  // Cost of one evaluation, measured alone.
  Eigen::VectorXd x = Eigen::VectorXd::Constant(30, 0.5), f(2), g(0);
  const auto start = Clock::now();
  for (int k = 0; k < 200; ++k) problem.Evaluate(x, f, g);
  const double evaluation = Seconds(start) / 200;
  bool identical = last[0].solutions.size() == last[1].solutions.size();
  for (std::size_t k = 0; identical && k < last[0].solutions.size(); ++k) {
    identical = last[0].solutions[k].x == last[1].solutions[k].x;
  }
  return {{"problem", "ZDT1 + ~" + std::to_string(static_cast<int>(evaluation * 1e6)) + " us of arithmetic per evaluation"},
          {"evaluation_s", evaluation},
          {"population", options.population_size},
          {"generations", options.generations},
          {"evaluations", last[0].evaluations},
          {"median_wall_s_1_thread", Median(times[0])},
          {"median_wall_s_2_threads", Median(times[1])},
          {"speed_up", Median(times[0]) / Median(times[1])},
          {"identical_fronts", identical}};
}

}  // namespace

int main(int argc, char** argv) {
  // No argument: every part. "--only pagmo|sort|threads": one part.
  const std::string only = argc == 3 && std::string(argv[1]) == "--only" ? argv[2] : "";
  if ((argc != 1 && only.empty()) || (!only.empty() && only != "pagmo" && only != "sort" && only != "threads")) {
    std::cout << "usage: bench_nsga2 [--only pagmo|sort|threads] > nsga2.json\n"
                 "Compares sera's NSGA-II with pagmo2's, times the non-dominated sorts and the\n"
                 "1- vs 2-thread speed-up; prints JSON.\n";
    return argc == 2 && std::string(argv[1]) == "--help" ? 0 : 2;
  }
  nlohmann::json out;
  out["load_average_before"] = LoadAverage();
  out["settings"] = {{"population", kPopulation}, {"generations", kGenerations}, {"seeds", kSeeds},
                     {"crossover_probability", 0.9}, {"crossover_eta", 20.0},
                     {"mutation_probability", "1/n"}, {"mutation_eta", 20.0}, {"threads", 1}};
#ifdef SERA_HAVE_PAGMO
  out["pagmo"] = "pagmo2 (Debian libpagmo-dev), serial evaluation";
#else
  out["pagmo"] = "not available at build time: sera's figures only";
#endif
  if (only.empty() || only == "pagmo") {
    std::cerr << "NSGA-II vs pagmo2\n";
    out["nsga2_vs_pagmo"] = CompareWithPagmo();
  }
  if (only.empty() || only == "sort") {
    std::cerr << "non-dominated sorts\n";
    out["non_dominated_sort"] = CompareSorts();
  }
  if (only.empty() || only == "threads") {
    std::cerr << "thread speed-up\n";
    out["thread_speed_up"] = ThreadSpeedUp();
  }
  out["load_average_after"] = LoadAverage();
  std::cout << out.dump(2) << "\n";
  return 0;
}
