#pragma once
// `sera learn reset` as a library job: the reset strategies of seed ch. 4
// (standard Q-learning, FP, MSR, SRR, the reset-policy baseline) on one
// environment over seeded runs (Tables 4.1-4.4), then results.json and
// runs.csv.
//
//   LearnEnvironment e = ResolveLearnEnvironment("maze4", true);
//   ResetComparison c = PrepareResetComparison(e, e.defaults, "all", e.default_runs, 1, 0);
//   ComputeResetComparison(e, c);           // writes nothing
//   WriteResetComparison(c, e, "fail", out);

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "sera/learning/reset_experiment.h"
#include "sera/toolbox/io/learn_report.h"
#include "sera/toolbox/jobs/learn_environment.h"

namespace sera::toolbox {

struct ResetComparison {
  learning::ResetExperimentSettings settings;
  int runs = 0;
  std::uint64_t seed = 1;
  int threads = 0;  ///< OpenMP threads across runs, 0 = all cores
  std::vector<learning::ResetMethod> methods;
  /// Why a method of "all" was left out; empty when none was.
  std::string skipped;
  int shortest_path_length = 0;
  std::vector<MethodResult> results;  ///< one per method, filled by ComputeResetComparison
};

/// The comparison of `method` (a method name or "all": every method the
/// environment allows, the reset policy only where the robot's own actions
/// bring it back to the start) with `settings`, checked by the caller.
ResetComparison PrepareResetComparison(const LearnEnvironment& environment,
                                       const learning::ResetExperimentSettings& settings, const std::string& method,
                                       int runs, std::uint64_t seed, int threads);

/// Runs every method; fills comparison.results.
void ComputeResetComparison(const LearnEnvironment& environment, ResetComparison& comparison);

/// results.json and runs.csv in `out_dir`; `boundary` is the maze's --boundary
/// (fail or stay), written as "n/a" for an environment that is not a maze.
void WriteResetComparison(const ResetComparison& comparison, const LearnEnvironment& environment,
                          const std::string& boundary, const std::filesystem::path& out_dir);

}  // namespace sera::toolbox
