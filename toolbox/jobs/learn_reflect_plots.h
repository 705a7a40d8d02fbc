#pragma once
// The pictures of seed ch. 2 over every run (issue 23, item 6), each with
// the CSV of exactly what it draws:
//   learning_bands   per payload and greedy check: the greedy TC (2.7) over
//                    the runs (median and quartiles; a crash is TC = inf),
//                    the share of runs that settle or crash, and the failed
//                    learning episodes so far (mean ± sd); the seed has
//                    no such figure, it reports episode counts only;
//   alpha_runs       α (2.1) of every run's monitoring flight against the
//                    payload for both ΔC_Qe, their means, α_th and the
//                    aggressive threshold (Figure 2.3, per run);
//   mission_timeline along the mission's changes, self-reflective against
//                    always re-learning: payload, α, the decision (keep or
//                    learn, with its status), episodes, failures and whether
//                    the deployed (or kept) policy's flight crashed
//                    (Figures 2.5, 2.6, Table 2.4, per run).
// The learning curve holds no episode return (learning::LearningCurve keeps
// each episode's failure only), so none is drawn.
//
// Tabulate... computes the rows; Write... writes <name>.csv, then draws
// <name>.png through gnuplot (io/gnuplot.h: every file name through
// GnuplotPath, every text through GnuplotString), in `out_dir`.
//
//   const ReflectStudyResult r = RunReflectStudy(s, {true, true, false}, nullptr);
//   WriteLearningBands(r, out);     // learning_bands.csv, learning_bands.png
//   WriteAlphaRuns(r, out);         // alpha_runs.csv, alpha_runs.png
//   const PlotOutcome t = WriteMissionTimeline(r, out);  // mission_timeline.csv, .png
//   if (!t.drawn) std::cout << "mission_timeline.png not drawn: " << t.why_not << "\n";

#include <filesystem>
#include <string>
#include <vector>

#include "sera/toolbox/jobs/plot_outcome.h"
#include "sera/toolbox/jobs/reflect_study.h"

namespace sera::toolbox {

/// One greedy check of the learning curves at one payload, over the runs
/// whose (2.6) budget reached it (budgets differ between runs with α).
struct LearningBandRow {
  double weight_kg = 0.0;
  long long episode = 0;  ///< learning episodes done when the check was taken
  int runs = 0;           ///< runs with a check at this episode
  /// Greedy TC over those runs: median and quartiles (linear interpolation
  /// between order statistics; inf where the middle checks crashed).
  double tc_median = 0.0, tc_q25 = 0.0, tc_q75 = 0.0;
  int settled = 0;  ///< runs whose check has TC <= TC_th
  int crashed = 0;  ///< runs whose greedy flight crashed (TC = inf)
  /// Failed learning episodes up to and including `episode`, over the runs.
  double failures_mean = 0.0, failures_sd = 0.0;
  /// The return of learning episode `episode` (the sum of its rewards) over
  /// the runs that report one: median and quartiles; NaN when none does.
  double return_median = 0.0, return_q25 = 0.0, return_q75 = 0.0;
};

/// Per payload (the study's weights), the checks in increasing episode order.
/// Empty when the independent study did not run.
std::vector<LearningBandRow> TabulateLearningBands(const ReflectStudyResult& result);
/// learning_bands.csv, then learning_bands.png.
PlotOutcome WriteLearningBands(const ReflectStudyResult& result, const std::filesystem::path& out_dir);

/// α of one run's monitoring flight (the designed policy at one payload).
struct AlphaRunRow {
  int run = 0;
  double weight_kg = 0.0;
  double alpha_loose = 0.0;   ///< ΔC_Qe = reflection.necessity.cog_change_e_m
  double alpha_strict = 0.0;  ///< ΔC_Qe = strict_cog_change_e_m
  bool failed = false;        ///< the monitored flight crashed
};

/// Run-major (run 0's payloads, then run 1's, ...). Empty when the
/// independent study did not run.
std::vector<AlphaRunRow> TabulateAlphaRuns(const ReflectStudyResult& result);
/// alpha_runs.csv, then alpha_runs.png.
PlotOutcome WriteAlphaRuns(const ReflectStudyResult& result, const std::filesystem::path& out_dir);

/// One strategy at one change of the mission in one run.
struct MissionTimelineRow {
  int run = 0;
  int change = 0;  ///< 1 for weights[0] -> weights[1], ...
  double from_kg = 0.0, to_kg = 0.0;
  std::string strategy;  ///< "self-reflective" or "always"
  double alpha = 0.0;    ///< (2.1) of the incoming policy's monitoring flight
  /// "learn" when the strategy learned (always re-learning always does),
  /// "keep" when the self-reflective strategy kept its policy (α <= α_th).
  std::string decision;
  std::string status;  ///< learning::ReflectionStatusName
  long long episodes = 0, failures = 0;  ///< learning episodes and failed ones
  double tc = 0.0;  ///< TC of the deployed policy (the kept one's own when kept; inf: crashed)
  bool deployed_failed = false;  ///< the deployed (or kept) policy's flight crashed
  double deployed_performance = 0.0;  ///< 100 / Σ ITSE of that flight
};

/// Change-major, then run, then self-reflective before always. Empty when
/// the mission did not run.
std::vector<MissionTimelineRow> TabulateMissionTimeline(const ReflectStudyResult& result);
/// mission_timeline.csv, then mission_timeline.png.
PlotOutcome WriteMissionTimeline(const ReflectStudyResult& result, const std::filesystem::path& out_dir);

}  // namespace sera::toolbox
