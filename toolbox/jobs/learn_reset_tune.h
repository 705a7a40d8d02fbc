#pragma once
// `sera learn reset-tune` as a library job: NSGA-II over the recovery limit
// N, the step limit and ε of MSR/SRR (learning::ResetTuningProblem), its
// front decoded into distinct settings, then front.csv, summary.json and
// front.png.
//
//   learning::ResetTuningOptions o;   // bounds, method, base settings, runs
//   solvers::Nsga2Options nsga;       // population, generations, seed
//   ResetTuneJob job(*e.env, o, nsga);                      // checks
//   const ResetTuneResult r = job.Compute();                // writes nothing
//   const PlotOutcome plot = WriteResetTune(r, "maze4", out);

#include <filesystem>
#include <string>
#include <vector>

#include "sera/learning/reset_tuning_problem.h"
#include "sera/solvers/nsga2.h"
#include "sera/toolbox/jobs/plot_outcome.h"

namespace sera::toolbox {

/// One distinct setting of the front and its seeded-average outcome.
struct ResetTunePoint {
  int recovery_limit;
  int max_steps;
  double epsilon;
  double resets;
  double total_steps;
};

struct ResetTuneResult {
  learning::ResetTuningOptions options;
  solvers::Nsga2Options nsga2;
  solvers::Summary summary;
  /// By mean resets, then total steps; settings with the same outcome on the
  /// same seeds are one point, the one with the smallest N and step limit.
  std::vector<ResetTunePoint> front;
};

class ResetTuneJob {
 public:
  /// Throws std::invalid_argument naming the field or option for invalid
  /// options, an environment whose goal cannot be reached, or NSGA-II options.
  ResetTuneJob(const models::DiscreteEnvironment& env, const learning::ResetTuningOptions& options,
               const solvers::Nsga2Options& nsga2);
  /// Runs NSGA-II (Nsga2Run: no checkpoint, no folder of its own).
  ResetTuneResult Compute() const;

 private:
  learning::ResetTuningProblem problem_;
  solvers::Nsga2Options nsga2_;
};

/// front.csv and summary.json, then front.png, in `out_dir`; `env_spec` is
/// the environment as the user named it.
PlotOutcome WriteResetTune(const ResetTuneResult& result, const std::string& env_spec,
                           const std::filesystem::path& out_dir);

}  // namespace sera::toolbox
