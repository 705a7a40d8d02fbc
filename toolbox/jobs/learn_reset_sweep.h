#pragma once
// `sera learn reset-sweep` as a library job: MSR or SRR over a grid of the
// recovery limit N and the step limit, on one or more environments (seed
// Figures 4.6, 4.7), then sweep.csv and sweep.png.
//
//   LearnEnvironment e = ResolveLearnEnvironment("maze4", true);
//   ResetSweepSettings s;
//   s.recovery_limits = {1, 2, 3};
//   s.step_limits = {100, 200};
//   const ResetSweep sweep = SweepReset(s, {{&e, e.defaults, e.default_runs}});
//   const PlotOutcome plot = WriteResetSweep(sweep, out);

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "sera/learning/reset_experiment.h"
#include "sera/toolbox/jobs/learn_environment.h"
#include "sera/toolbox/jobs/plot_outcome.h"

namespace sera::toolbox {

struct ResetSweepSettings {
  learning::ResetMethod method = learning::ResetMethod::kMultiStateRecovery;  ///< msr or srr
  std::vector<int> recovery_limits;  ///< values of N
  std::vector<int> step_limits;      ///< values of the step limit per episode
  std::uint64_t seed = 1;
  int threads = 0;  ///< OpenMP threads across runs, 0 = all cores
};

/// One environment of the sweep with its settings (all but N and the step
/// limit, which the sweep sets) and its runs per point. Not owned.
struct ResetSweepCase {
  const LearnEnvironment* environment = nullptr;
  learning::ResetExperimentSettings base;
  int runs = 0;
};

/// The runs at one (N, step limit).
struct ResetSweepPoint {
  int recovery_limit = 0;
  int max_steps = 0;
  learning::ResetMethodSummary summary;
};

struct ResetSweep {
  ResetSweepSettings settings;
  std::vector<std::string> specs;                   ///< per environment
  std::vector<int> runs;                            ///< per environment
  std::vector<std::vector<ResetSweepPoint>> points;  ///< per environment, N by N, each over the step limits
};

/// What the sweep has done so far, in its order: per environment, per N,
/// per step limit.
class ResetSweepObserver {
 public:
  virtual ~ResetSweepObserver() = default;
  virtual void OnEnvironment(const ResetSweepCase& /*c*/) {}
  virtual void OnRecoveryLimit(int /*n*/) {}  ///< before its points
  virtual void OnPoint(const ResetSweepPoint& /*point*/) {}
  virtual void OnRecoveryLimitDone(int /*n*/) {}
};

/// Runs every point; throws std::invalid_argument naming the option when a
/// point's settings are invalid (CheckResetSettings), when it is reached.
ResetSweep SweepReset(const ResetSweepSettings& settings, const std::vector<ResetSweepCase>& cases,
                      ResetSweepObserver* observer = nullptr);

/// sweep.csv and sweep.png (Figures 4.6, 4.7) in `out_dir`.
PlotOutcome WriteResetSweep(const ResetSweep& sweep, const std::filesystem::path& out_dir);

}  // namespace sera::toolbox
