#pragma once
// `sera learn vol-estimate` as a library job: the change-probability
// estimators of seed ch. 3 (MLE (3.3), the neural model (3.4) with several
// K, Bayes) against the episodes observed (Figure 3.3), then estimate.csv
// and estimate.png.
//
//   VolEstimateSettings s;
//   s.vol.change_probability = 0.3;
//   s.replays = {1, 4};
//   const VolEstimate e = EstimateChangeProbability(s);   // writes nothing
//   const PlotOutcome plot = WriteVolEstimate(e, out);

#include <cstdint>
#include <filesystem>
#include <vector>

#include "sera/learning/statistics.h"
#include "sera/learning/vol_experiment.h"
#include "sera/toolbox/jobs/plot_outcome.h"

namespace sera::toolbox {

struct VolEstimateSettings {
  learning::VolSettings vol;  ///< its change_probability is the true p_e
  int episodes = 50;          ///< observed transitions
  std::vector<int> replays = {1, 2, 3, 4};  ///< K of the neural curves
  int runs = 20;
  std::uint64_t seed = 1;
  int threads = 0;  ///< OpenMP threads across runs, 0 = all cores
};

/// One estimator after one episode, over the runs.
struct VolEstimatePoint {
  learning::MeanSd estimate;
  double mean_abs_error = 0.0;  ///< mean |estimate - p_e|
  double rmse = 0.0;
  double run0 = 0.0;  ///< run 0's estimate, the seed's single run
};

struct VolEstimate {
  VolEstimateSettings settings;
  std::vector<learning::EstimatorSpec> estimators;  ///< MLE, NN K=..., Bayes
  std::vector<std::vector<VolEstimatePoint>> points;  ///< per estimator, per episode
};

VolEstimate EstimateChangeProbability(const VolEstimateSettings& settings);

/// estimate.csv, then estimate.png, in `out_dir`.
PlotOutcome WriteVolEstimate(const VolEstimate& estimate, const std::filesystem::path& out_dir);

}  // namespace sera::toolbox
