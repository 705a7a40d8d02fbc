#pragma once
// `sera learn vol` as a library job: when-to-learn strategies of seed ch. 3
// (always, never, and the optimistic, realistic and pessimistic value of
// learning with the MLE, neural and Bayes change models) on the dynamic
// block stacking (§3.6.1, Table 3.1, Figure 3.4), then results.json,
// runs.csv, timeline.csv and timeline.png.
//
//   VolComparisonSettings s;
//   s.strategies = {learning::VolStrategy::kRealistic};
//   s.models = {learning::ChangeModelKind::kMle};
//   const VolComparison c = CompareVolStrategies(s);   // writes nothing
//   const PlotOutcome timeline = WriteVolComparison(c, out);

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "sera/learning/vol_experiment.h"
#include "sera/toolbox/jobs/plot_outcome.h"

namespace sera::toolbox {

struct VolComparisonSettings {
  learning::VolSettings vol;  ///< checked by the caller
  std::vector<learning::VolStrategy> strategies;
  std::vector<learning::ChangeModelKind> models;  ///< for the strategies that have a form
  int runs = 20;
  std::uint64_t seed = 1;
  int threads = 0;  ///< OpenMP threads across runs, 0 = all cores
};

/// One row of Table 3.1: a strategy with a change model (always and never
/// have none and take the first), its runs and their summary.
struct VolRow {
  learning::VolStrategy strategy;
  learning::ChangeModelKind model;
  std::string label;  ///< "always learning", "realistic, NN (K=4)", ...
  std::vector<learning::VolRun> runs;
  learning::VolSummary summary;
};

struct VolComparison {
  VolComparisonSettings settings;
  std::string environment_name;
  int environment_changes = 0;
  std::vector<VolRow> rows;
};

VolComparison CompareVolStrategies(const VolComparisonSettings& settings);

/// results.json, runs.csv and timeline.csv, then timeline.png (run 0 of
/// every row with a form; not drawn when no row has one) in `out_dir`.
PlotOutcome WriteVolComparison(const VolComparison& comparison, const std::filesystem::path& out_dir);

}  // namespace sera::toolbox
