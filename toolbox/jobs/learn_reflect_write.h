#pragma once
// What `sera learn reflect` writes from the studies of seed ch. 2
// (toolbox/jobs/reflect_study.h, reflect_retune.h): the tables of every
// study computed from the results (Tabulate...), their CSV files and plots
// (Write...), and results.json with every case of every run. The command
// prints each table before writing its files, so each table is its own step.
//
//   const ReflectStudyResult r = RunReflectStudy(s, {true, false, false}, nullptr);
//   const IndependentTables t = TabulateIndependent(r);
//   const PlotOutcome alpha = WriteAlpha(t, r.settings, out);    // alpha.csv, alpha.png
//   WriteTermination(t, out);                                    // termination.csv
//   WriteReflectResults(settings_json, r, {true, false, false}, {}, std::nullopt, out);

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sera/learning/statistics.h"
#include "sera/toolbox/jobs/plot_outcome.h"
#include "sera/toolbox/jobs/reflect_costs.h"
#include "sera/toolbox/jobs/reflect_retune.h"
#include "sera/toolbox/jobs/reflect_study.h"

namespace sera::toolbox {

/// Figures 2.3, 2.4 at one payload: α against the designed policy for the
/// loose and the strict critical CoG change, per run, and (2.6) at their
/// mean α for both thresholds.
struct AlphaRow {
  double weight_kg = 0.0;
  std::vector<double> loose, strict, performance;  ///< per run
  int failed_runs = 0;                             ///< monitored flights with a failure
  /// episode_max for (loose, alpha_th), (loose, aggressive), (strict, alpha_th), (strict, aggressive).
  long long episode_max[4] = {0, 0, 0, 0};
};

/// Table 2.3 at one variant and payload, per run.
struct TerminationRow {
  TerminationVariant variant{};
  double weight_kg = 0.0;
  std::vector<double> alpha, episode_max, episodes, failures, tc;
  int new_runs = 0;
  int finished = 0, stable = 0, unstable = 0, not_new = 0;
  std::vector<learning::MissionCost> cost;  ///< per run: every flight of the reflection
};

/// Does the learner learn the task at one payload (issue 23, item 1): the
/// share of greedy checks in the second half of each run's budget with
/// TC <= TC_th, per run, beside the fixed feed-forward baselines.
struct LearningRow {
  double weight_kg = 0.0;
  std::vector<double> settled_fraction;  ///< per run
  std::vector<double> final_tc;          ///< per run, the last check's TC
  int checks = 0, settled_checks = 0;    ///< pooled over runs (second halves)
  double fixed_true_tc = 0.0, fixed_designed_tc = 0.0;
};

struct IndependentTables {
  std::vector<AlphaRow> alpha;               ///< per payload
  std::vector<TerminationRow> termination;  ///< per variant, per payload
  std::vector<LearningRow> learning;         ///< per payload
};

IndependentTables TabulateIndependent(const ReflectStudyResult& result);
/// alpha.csv, then alpha.png (Figures 2.3, 2.4), in `out_dir`.
PlotOutcome WriteAlpha(const IndependentTables& tables, const ReflectStudySettings& settings,
                       const std::filesystem::path& out_dir);
/// learning.csv (every learning check: run, weight, episode, TC, whether that
/// episode failed, failures so far), then learning_curves.png (run 0: the
/// greedy TC and the failures so far against the episode, per weight).
PlotOutcome WriteLearningCurves(const ReflectStudyResult& result, const std::filesystem::path& out_dir);
/// termination.csv (Table 2.3) in `out_dir`.
void WriteTermination(const IndependentTables& tables, const std::filesystem::path& out_dir);

/// Table 2.4 at one change of the mission, per run.
struct MissionChangeRow {
  double from_kg = 0.0, to_kg = 0.0;
  std::vector<double> alpha;
  std::vector<double> always_failures, always_episodes, always_tc, always_performance;
  std::vector<double> reflective_failures, reflective_episodes, reflective_tc;
  std::vector<double> performance_before, performance_after;  ///< of the self-reflective policy
  int new_runs = 0;
  /// Runs whose self-reflective policy finished the task: a finished
  /// reflection, or a kept policy whose own flight meets TC_th.
  int finished = 0;
  /// Runs whose deployed (or kept) policy's flight failed, per strategy.
  int reflective_deployed_failures = 0, always_deployed_failures = 0;
  /// Per run, every flight of the change (issue 23, item 3), per strategy.
  std::vector<learning::MissionCost> reflective_cost, always_cost;
};

/// §2.6.6 at one payload: α of the policy adapted at retest_after_kg, per run that reached it.
struct RetestRow {
  double weight_kg = 0.0;
  std::vector<double> alpha;
  int new_runs = 0;
};

struct MissionTables {
  std::vector<MissionChangeRow> changes;
  /// Per run, summed over the changes.
  std::vector<double> total_always_failures, total_always_episodes;
  std::vector<double> total_reflective_failures, total_reflective_episodes;
  /// Per run, every flight of the mission, per strategy.
  std::vector<learning::MissionCost> total_reflective_cost, total_always_cost;
  std::vector<RetestRow> retest;  ///< empty when run 0 never reached retest_after_kg
};

MissionTables TabulateMission(const ReflectStudyResult& result);
/// costs.csv (a row per change, then "total": every flight's cost per
/// strategy, mean and sd over runs), then costs.png (Table 2.4: flights,
/// failures by kind, and runs whose deployed policy crashed), in `out_dir`.
PlotOutcome WriteCosts(const MissionTables& tables, const std::filesystem::path& out_dir);
/// link1.csv, performance.csv, then link1.png (Figures 2.5, 2.6, run 0), in `out_dir`.
PlotOutcome WriteLink1(const ReflectStudyResult& result, const std::filesystem::path& out_dir);
/// retest.csv (§2.6.6) in `out_dir`; nothing when tables.retest is empty.
void WriteRetest(const MissionTables& tables, const std::filesystem::path& out_dir);

/// Whether self-reflective re-tuning flies within `margin` of always
/// re-tuning's performance after every change where always's gains fly.
struct RetuneVerdict {
  double margin = 0.0;
  bool within = true;
  int both_failed = 0;  ///< changes where always's gains fail too (not judged)
};

/// `timelines` are self-reflective, always and never (RunRetuneStudy's order).
RetuneVerdict JudgeRetune(const std::vector<RetuneTimeline>& timelines, double margin);
/// retune.csv in `out_dir`.
void WriteRetuneCsv(const std::vector<RetuneTimeline>& timelines, const std::filesystem::path& out_dir);

/// Per run, the summed cost of every reflection of the max-payload search.
std::vector<learning::MissionCost> MaxPayloadCosts(const ReflectStudyResult& result);

/// TC of the deployed gains: the kept gains' own TC when the change was not
/// new (the seed reports 0 there, L187; a kept gain set can still fail).
double DeployedTc(const learning::ReflectionReport& report);

/// results.json in `out_dir`: `settings` (the options as given), then every
/// case of the studies run; `retune` is set when the re-tuning study ran.
void WriteReflectResults(const nlohmann::json& settings, const ReflectStudyResult& result,
                         const ReflectStudies& studies, const std::vector<RetuneTimeline>& timelines,
                         const std::optional<RetuneVerdict>& retune, const std::filesystem::path& out_dir);

}  // namespace sera::toolbox
