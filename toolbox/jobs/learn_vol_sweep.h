#pragma once
// `sera learn vol-sweep` as a library job: the learning gain, the learning
// cost and the decision of eq. (3.5) for the policies learned in the initial
// dynamic block stacking, against p_e (Figure 3.5) and against ε (Figure
// 3.6), 0..1 by 0.1, for every form; then sweep.csv and the two plots.
//
//   VolSweepSettings s;                      // s.vol.learning.epsilon: ε of Figure 3.5
//   s.pe = 0.1;                              // p_e of Figure 3.6
//   const VolSweep sweep = SweepVolIndicators(s);   // writes nothing
//   PlotOutcome pe = WriteVolSweepPlot(sweep, VolSweepAxis::kChangeProbability, out);
//   WriteVolSweepCsv(sweep, out);

#include <cstdint>
#include <filesystem>
#include <vector>

#include "sera/learning/statistics.h"
#include "sera/learning/vol_experiment.h"
#include "sera/toolbox/jobs/plot_outcome.h"

namespace sera::toolbox {

struct VolSweepSettings {
  learning::VolSettings vol;  ///< its learning.epsilon is the ε of the p_e sweep
  double pe = 0.1;            ///< p_e of the ε sweep
  int runs = 20;
  std::uint64_t seed = 1;
  int threads = 0;  ///< OpenMP threads across runs, 0 = all cores
};

struct VolSweepPoint {
  double pe = 0.0;
  double epsilon = 0.0;
  learning::VolForm form = learning::VolForm::kOptimistic;
  learning::MeanSd gain, cost;
  double decision = 0.0;  ///< share of the policies for which (3.5) says learn
};

/// What a sweep varies: p_e (Figure 3.5) or ε (Figure 3.6).
enum class VolSweepAxis { kChangeProbability, kEpsilon };
inline constexpr VolSweepAxis kAllVolSweepAxes[] = {VolSweepAxis::kChangeProbability, VolSweepAxis::kEpsilon};

struct VolSweep {
  VolSweepSettings settings;
  /// Per run: the policy learned in the initial environment, with ε 0.1.
  std::vector<learning::IndicatorInputs> inputs;
  /// Per axis: form by form, each over the grid.
  std::vector<VolSweepPoint> against_pe, against_epsilon;
  const std::vector<VolSweepPoint>& points(VolSweepAxis axis) const {
    return axis == VolSweepAxis::kChangeProbability ? against_pe : against_epsilon;
  }
};

/// The sweep's values of p_e and ε: 0, 0.1, ..., 1.
std::vector<double> VolSweepGrid();

/// settings.pe in [0, 1], checked by the caller.
VolSweep SweepVolIndicators(const VolSweepSettings& settings);

/// sweep_pe.png or sweep_epsilon.png in `out_dir`.
PlotOutcome WriteVolSweepPlot(const VolSweep& sweep, VolSweepAxis axis, const std::filesystem::path& out_dir);

/// sweep.csv (both sweeps) in `out_dir`.
void WriteVolSweepCsv(const VolSweep& sweep, const std::filesystem::path& out_dir);

}  // namespace sera::toolbox
