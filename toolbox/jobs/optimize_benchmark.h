#pragma once
// `sera optimize` as a library job: NSGA-II on a standard benchmark problem
// with a known front (ZDT, DTLZ) under Deb et al. 2002's settings, measured
// by hypervolume, IGD and spread against the true front; then front.csv and
// summary.json written into the run's folder.
//
//   OptimizeSettings s;
//   s.problem = "zdt1";
//   OptimizeJob job(s);                       // checks, claims checkpoint and folder
//   const OptimizeResult r = job.Compute();   // writes nothing but the checkpoint
//   WriteOptimize(r, job.run().out_dir());

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>

#include <Eigen/Core>

#include "sera/solvers/benchmark_problems.h"
#include "sera/toolbox/jobs/nsga2_run.h"

namespace sera::toolbox {

struct OptimizeSettings {
  std::string problem;  ///< zdt1..zdt6, dtlz1, dtlz2
  int population = 100;
  int generations = 250;
  std::uint64_t seed = 1;
  int threads = 1;  ///< benchmark evaluations take microseconds: one thread is fastest
  std::string checkpoint;
  bool resume = false;
  bool overwrite = false;
  std::string out;  ///< empty: a new runs/optimize-<problem>-<time>
  const std::atomic<bool>* stop_requested = nullptr;
};

struct OptimizeResult {
  std::string problem_name;
  int variables = 0, objectives = 0, constraints = 0;
  solvers::Summary summary;
  solvers::Nsga2Options options;
  std::optional<int> resumed_from_generation;
  std::string checkpoint;
  Eigen::VectorXd reference;           ///< the problem's hypervolume reference point
  double hypervolume = 0.0;            ///< of the front against `reference`
  double true_hypervolume = 0.0;       ///< of the true front
  double igd = 0.0;                    ///< against kTrueFrontSamples points of the true front
  int true_front_points = 0;
  std::optional<double> spread;        ///< unset for a one-point front
  int knee = 0;                        ///< index into summary.solutions
};

class OptimizeJob {
 public:
  /// Throws std::invalid_argument naming the option for a bad problem name,
  /// population, generations, threads, checkpoint or output folder.
  explicit OptimizeJob(const OptimizeSettings& settings);
  /// Runs NSGA-II and measures its front; observers are not owned.
  OptimizeResult Compute(const std::vector<solvers::Nsga2Observer*>& observers = {});
  const Nsga2Run& run() const { return *run_; }

 private:
  OptimizeSettings settings_;
  std::unique_ptr<solvers::BenchmarkProblem> problem_;
  std::unique_ptr<Nsga2Run> run_;
};

/// front.csv and summary.json in `out_dir`.
void WriteOptimize(const OptimizeResult& result, const std::filesystem::path& out_dir);

}  // namespace sera::toolbox
