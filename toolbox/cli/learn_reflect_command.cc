// `sera learn reflect --study independent|mission|max-payload|retune|all`: the
// self-reflective strategy of seed ch. 2 on the payload task. Writes
// alpha.csv (Figures 2.3, 2.4), termination.csv (Table 2.3), costs.csv
// (Table 2.4), performance.csv and link1.csv (Figures 2.5, 2.6), retest.csv
// (§2.6.6), retune.csv (re-tuning as the learner, toolbox/jobs/reflect_retune.h),
// results.json (settings, every case of every run) and PNGs.
#include "sera/toolbox/cli/learn_reflect_command.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sera/learning/statistics.h"
#include "sera/toolbox/cli/cli_checks.h"
#include "sera/toolbox/cli/learn_commands.h"
#include "sera/toolbox/io/csv_table.h"
#include "sera/toolbox/io/learn_report.h"
#include "sera/toolbox/io/progress.h"
#include "sera/toolbox/io/run_folder.h"
#include "sera/toolbox/jobs/learn_reflect_plots.h"
#include "sera/toolbox/jobs/learn_reflect_write.h"
#include "sera/toolbox/jobs/reflect_claims.h"
#include "sera/toolbox/jobs/reflect_retune.h"
#include "sera/toolbox/jobs/reflect_study.h"
#include "sera/toolbox/jobs/reflect_tc_survey.h"
#include "sera/toolbox/jobs/learn_reflect_write_roc.h"
#include "sera/toolbox/jobs/learn_reflect_write_tc.h"
#include "sera/toolbox/jobs/reflect_alpha_roc.h"

namespace sera::toolbox {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

struct ReflectArgs {
  std::string study = "all";
  std::string out_dir;
  bool overwrite = false;
  std::string gains = "set4";
  std::vector<double> weights = {0.1, 0.15, 0.2, 0.25, 0.3};
  std::vector<double> levels = {0.0, 0.05, 0.10, 0.15, 0.20, 0.25, 0.30, 0.35, 0.40};
  double designed = 0.1;
  double duration = 15.0;
  int decision_period = 0;
  std::string de_reading = "progress";
  std::string normalisation = "relative";
  std::vector<double> a = {1, 1, 1, 1};
  double phi_e_deg = 60, theta_e_deg = 60, dcq_e_strict = 0.05, de_e = 0.01;
  // The strategy's ΔC_Qe and α_th: --thresholds names a pair (measured, the
  // ROC's choice on separate runs, or seed, Table 2.2); --dcq-e and
  // --alpha-th, when given, win over it.
  std::string thresholds = "measured";
  std::optional<double> dcq_e, alpha_th;
  double alpha_th_aggressive = 0.3, b = 2.0;
  double c1 = 80, c2 = 20, tc_th = 0.7, tc_th_max = 0.95, ts_ref = 10.0;
  std::string tc_time = "one-sided";
  std::vector<double> beta = {10000, 800, 50};
  double floor_tolerance = 0.01;
  double settle_band = 0.015;
  double settle_ramp = 0.5;
  int flights = 300;
  int roc_calibration_runs = 0;  // 0: the first half of --runs
  double spec_band = 0.02;
  double gamma = 0.99, epsilon = 0.1, ridge = 1e-6, converge_tol = 1e-3;
  int replay = 50000, fits = 1, converge_window = 10;
  long long episode_max_init = 10000, always_cap = 30000;
  double episode_scale = 1.0;
  int tc_check_every = 1;
  std::string relearn = "warm";
  double max_payload_step = 0.01, max_payload_limit = 0.5;
  int runs = 1;
  std::uint64_t seed = 1;
  int threads = 0;
  // Re-tuning as the learner (study retune).
  int retune_population = 40, retune_generations = 15, retune_design = 3, retune_tunings = 3;
  std::vector<double> retune_timeline = {0.1, 0.15, 0.2, 0.25, 0.3, 0.1};
  double retune_margin = 0.2;
  double retune_dcq_e = 0.01;
  std::optional<double> retune_alpha_th;  // unset: the critical-CoG threshold
};

// Onto the study's defaults.
void ApplyTaskArgs(const ReflectArgs& a, ReflectTaskSettings& t) {
  t.gains = a.gains;
  t.duration_s = a.duration;
  t.decision_period_samples = a.decision_period;
  t.levels = a.levels;
  t.position_band_m = a.settle_band;
  t.settle_ramp = a.settle_ramp;
  t.end_effector_change =
      a.de_reading == "body" ? EndEffectorChange::kBodyTravel : EndEffectorChange::kProgress;
  if (a.beta.size() != 3) throw std::invalid_argument("--beta: expected 3 values (beta1 beta2 beta3)");
  t.reward.beta1 = a.beta[0];
  t.reward.beta2 = a.beta[1];
  t.reward.beta3 = a.beta[2];
  t.reward.floor_tolerance_m = a.floor_tolerance;
  t.avi.gamma = a.gamma;
  t.avi.epsilon = a.epsilon;
  t.avi.ridge = a.ridge;
  t.avi.replay_capacity = a.replay;
  t.avi.fits_per_episode = a.fits;
  t.avi.convergence_tolerance = a.converge_tol;
  t.avi.convergence_window = a.converge_window;
}

void ApplyReflectionArgs(const ReflectArgs& a, learning::SelfReflectionSettings& r) {
  learning::NecessityDegreeParameters& n = r.necessity;
  if (a.a.size() != 4) throw std::invalid_argument("--a: expected 4 weights (a1 a2 a3 a4)");
  for (int i = 0; i < 4; ++i) n.a[i] = a.a[i];
  n.phi_e_rad = a.phi_e_deg * kDeg;
  n.theta_e_rad = a.theta_e_deg * kDeg;
  const NecessityThresholds pair = NamedThresholds(a.thresholds, "--thresholds");
  n.cog_change_e_m = a.dcq_e.value_or(pair.cog_change_e_m);
  n.end_effector_change_e_m = a.de_e;
  n.alpha_threshold = a.alpha_th.value_or(pair.alpha_threshold);
  n.normalisation = learning::ParseNecessityNormalisation(a.normalisation, "--normalisation");
  learning::TerminationParameters& t = r.termination;
  t.c1 = a.c1;
  t.c2 = a.c2;
  t.tc_threshold = a.tc_th;
  t.tc_threshold_max = a.tc_th_max;
  t.settling_time_ref_s = a.ts_ref;
  t.time_form = learning::ParseTimePenaltyForm(a.tc_time, "--tc-time");
  r.b = a.b;
  r.episode_max_init = a.episode_max_init;
  r.tc_check_every = a.tc_check_every;
  r.relearn_fresh = a.relearn == "fresh";
}

ReflectStudySettings SettingsFrom(const ReflectArgs& a) {
  ReflectStudySettings s;
  ApplyTaskArgs(a, s.task);
  ApplyReflectionArgs(a, s.reflection);
  s.strict_cog_change_e_m = a.dcq_e_strict;
  s.aggressive_alpha_threshold = a.alpha_th_aggressive;
  s.designed_payload_kg = a.designed;
  s.weights = a.weights;
  s.episode_scale = a.episode_scale;
  s.always_relearn_cap = a.always_cap;
  s.max_payload_step_kg = a.max_payload_step;
  s.max_payload_limit_kg = a.max_payload_limit;
  s.runs = a.runs;
  s.seed = a.seed;
  s.threads = a.threads;
  s.Validate();
  s.Validate();
  return s;
}

std::string Fixed(double v, int digits) { return std::isfinite(v) ? FormatFixed(v, digits) : "failed"; }

std::string MeanSdText(const std::vector<double>& v, int digits) {
  const learning::MeanSd s = learning::Summarize(v);
  if (!std::isfinite(s.mean)) {
    // TC is infinite for a greedy flight with a failure: say how many runs failed.
    int failed = 0;
    for (double x : v) failed += !std::isfinite(x);
    return "failed in " + std::to_string(failed) + "/" + std::to_string(v.size());
  }
  return v.size() > 1 ? Fixed(s.mean, digits) + " ± " + Fixed(s.sd, digits) : Fixed(s.mean, digits);
}

double Mean(const std::vector<double>& v) { return learning::Summarize(v).mean; }

// "mean ± sd" of one cost field over runs.
std::string CostText(const std::vector<learning::MissionCost>& runs, CostField field) {
  return MeanSdText(CostPerRun(runs, field), 1);
}

int DeployedCrashes(const std::vector<learning::MissionCost>& runs) {
  int n = 0;
  for (const learning::MissionCost& c : runs) n += static_cast<int>(c.deployed_failures);
  return n;
}

// "crashed/flown" deployed flights over the runs (one per change and run).
std::string DeployedText(const std::vector<learning::MissionCost>& runs) {
  long long flown = 0;
  for (const learning::MissionCost& c : runs) flown += c.deployed_flights;
  return std::to_string(DeployedCrashes(runs)) + "/" + std::to_string(flown);
}


void PrintAlphaTable(const IndependentTables& t, const ReflectStudySettings& s) {
  const double th = s.figure_alpha_threshold, th2 = s.aggressive_alpha_threshold;
  std::cout << "\nFigure 2.3/2.4 (at the seed's thresholds): alpha against the " << s.designed_payload_kg << " kg policy (dCQ_e "
            << s.figure_cog_change_e_m << " | " << s.strict_cog_change_e_m
            << "), episode_max (alpha_th " << th << " | " << th2 << ")\n";
  std::cout << "  weight  alpha(loose)     alpha(strict)    emax l/" << th << "  l/" << th2 << "  s/" << th
            << "  s/" << th2 << "  perf\n";
  for (const AlphaRow& a : t.alpha) {
    // A monitored flight with a failure (tilt, floor, divergence) is named, not scored.
    const std::string failures = a.failed_runs > 0 ? "  (flight failed in " + std::to_string(a.failed_runs) + "/" +
                                                         std::to_string(s.runs) + ")"
                                                   : "";
    std::printf("  %5.2f   %-15s  %-15s  %6lld %6lld %6lld %6lld  %.4f%s\n", a.weight_kg,
                MeanSdText(a.loose, 3).c_str(), MeanSdText(a.strict, 3).c_str(), a.episode_max[0], a.episode_max[1],
                a.episode_max[2], a.episode_max[3], Mean(a.performance), failures.c_str());
  }
}

void PrintTerminationTable(const IndependentTables& t, const ReflectStudySettings& s) {
  std::cout << "\nTable 2.3: reflections from the " << s.designed_payload_kg << " kg policy\n"
            << "  c1,c2   TC_th  weight  alpha   emax    episodes        failures   TC              status (fin/stab/unst/not-new)"
               "  monitoring (fail)   deployed crashed\n";
  for (const TerminationRow& row : t.termination) {
    std::printf("  %2.0f,%2.0f   %.2f   %5.2f   %.3f  %6.0f  %-14s  %-9s  %-14s  %d/%d/%d/%d              %-9s (%s)  %d/%zu\n",
                row.variant.c1, row.variant.c2, row.variant.tc_threshold, row.weight_kg, Mean(row.alpha),
                Mean(row.episode_max), MeanSdText(row.episodes, 1).c_str(), MeanSdText(row.failures, 1).c_str(),
                MeanSdText(row.tc, 3).c_str(), row.finished, row.stable, row.unstable, row.not_new,
                CostText(row.cost, CostField::kMonitoringFlights).c_str(),
                CostText(row.cost, CostField::kMonitoringFailures).c_str(), DeployedCrashes(row.cost), row.cost.size());
  }
}

void PrintLearningTable(const IndependentTables& t, const ReflectStudySettings& s) {
  std::cout << "\nDoes the learner learn the task? From the " << s.designed_payload_kg
            << " kg policy, (2.6) budget, no TC stop; share of greedy checks in the second half with TC <= "
            << s.reflection.termination.tc_threshold << "\n"
            << "  weight  settled (mean ± sd over runs)  pooled     last TC (mean)   fixed at payload: TC   fixed at "
            << s.designed_payload_kg << " kg: TC\n";
  for (const LearningRow& row : t.learning) {
    std::printf("  %5.2f   %-28s  %4d/%-4d  %-15s  %-20s  %s\n", row.weight_kg,
                MeanSdText(row.settled_fraction, 3).c_str(), row.settled_checks, row.checks,
                MeanSdText(row.final_tc, 4).c_str(), Fixed(row.fixed_true_tc, 4).c_str(),
                Fixed(row.fixed_designed_tc, 4).c_str());
  }
}

void ReportIndependent(const ReflectStudyResult& r, const std::filesystem::path& out) {
  const IndependentTables t = TabulateIndependent(r);
  PrintLearningTable(t, r.settings);
  const PlotOutcome curves = WriteLearningCurves(r, out);
  std::cout << "wrote " << (out / "learning.csv").string() << "\n";
  PrintPlot(curves);
  const PlotOutcome bands = WriteLearningBands(r, out);  // every run (learn_reflect_plots.h)
  std::cout << "wrote " << (out / "learning_bands.csv").string() << "\n";
  PrintPlot(bands);
  PrintAlphaTable(t, r.settings);
  const PlotOutcome alpha = WriteAlpha(t, r.settings, out);
  std::cout << "wrote " << (out / "alpha.csv").string() << "\n";
  PrintPlot(alpha);
  const PlotOutcome alpha_runs = WriteAlphaRuns(r, out);
  std::cout << "wrote " << (out / "alpha_runs.csv").string() << "\n";
  PrintPlot(alpha_runs);
  PrintTerminationTable(t, r.settings);
  WriteTermination(t, out);
  std::cout << "wrote " << (out / "termination.csv").string() << "\n";
}

void PrintCostLine(const char* change, const char* strategy, const std::string& alpha,
                   const std::vector<learning::MissionCost>& runs) {
  std::printf("  %-11s %-15s %-6s %-13s %-11s %-11s %-10s  %-8s  %-13s %s\n", change, strategy, alpha.c_str(),
              CostText(runs, CostField::kEpisodes).c_str(), CostText(runs, CostField::kLearningFailures).c_str(),
              CostText(runs, CostField::kMonitoringFlights).c_str(),
              CostText(runs, CostField::kMonitoringFailures).c_str(), DeployedText(runs).c_str(),
              CostText(runs, CostField::kFlights).c_str(), CostText(runs, CostField::kFailures).c_str());
}

// Table 2.4 with every flight of the mission (issue 23, item 3).
void PrintMissionTable(const MissionTables& t) {
  std::cout << "\nTable 2.4: the mission, self-reflective against always re-learning; every flight counted "
               "(mean ± sd over runs; deployed: crashed/flown flights of the deployed policy after each change, over the runs)\n"
            << "  change      strategy        alpha  episodes      learn fail  monitoring  mon fail   deployed "
               "  flights       failures\n";
  for (const MissionChangeRow& c : t.changes) {
    char change[32];
    std::snprintf(change, sizeof change, "%.2f->%.2f", c.from_kg, c.to_kg);
    PrintCostLine(change, "always RL", "", c.always_cost);
    PrintCostLine("", "self-reflective", FormatFixed(Mean(c.alpha), 3), c.reflective_cost);
    std::printf("  %-11s %-15s TC(refl) %s, perf before -> after %.4f -> %.4f\n", "", "",
                MeanSdText(c.reflective_tc, 3).c_str(), Mean(c.performance_before), Mean(c.performance_after));
  }
  PrintCostLine("total", "always RL", "", t.total_always_cost);
  PrintCostLine("", "self-reflective", "", t.total_reflective_cost);
}

void PrintRetest(const MissionTables& t, const ReflectStudySettings& s) {
  if (t.retest.empty()) return;
  std::cout << "\n§2.6.6: alpha after adapting to " << s.retest_after_kg << " kg\n";
  for (const RetestRow& row : t.retest) {
    std::printf("  %.2f kg  alpha %s  new in %d of %d runs\n", row.weight_kg, MeanSdText(row.alpha, 3).c_str(),
                row.new_runs, static_cast<int>(row.alpha.size()));
  }
}

void ReportMission(const ReflectStudyResult& r, const std::filesystem::path& out) {
  const MissionTables t = TabulateMission(r);
  PrintMissionTable(t);
  const PlotOutcome costs = WriteCosts(t, out);
  std::cout << "wrote " << (out / "costs.csv").string() << "\n";
  PrintPlot(costs);
  const PlotOutcome link1 = WriteLink1(r, out);
  std::cout << "wrote " << (out / "link1.csv").string() << "\n";
  PrintPlot(link1);
  const PlotOutcome timeline = WriteMissionTimeline(r, out);
  std::cout << "wrote " << (out / "mission_timeline.csv").string() << "\n";
  PrintPlot(timeline);
  PrintRetest(t, r.settings);
  WriteRetest(t, out);
}

void PrintMaxPayload(const ReflectStudyResult& r) {
  const std::vector<double>& m = r.max_payload_kg;
  // -1 marks a run in which no payload was handled: named, not averaged.
  std::vector<double> found;
  for (double x : m) {
    if (x >= 0.0) found.push_back(x);
  }
  std::cout << "\nmax payload (L288, seed 0.34 kg): "
            << (found.empty() ? std::string("none") : MeanSdText(found, 2) + " kg");
  if (found.size() < m.size()) std::cout << " (no payload handled in " << m.size() - found.size() << " of " << m.size() << " runs)";
  if (!r.max_payload_search.empty() && !r.max_payload_search[0].empty()) {
    const ReflectCase& last = r.max_payload_search[0].back();
    std::cout << " (run 0 stopped at " << Fixed(last.weight_kg, 2) << " kg: "
              << learning::ReflectionStatusName(last.report.status) << ", TC " << Fixed(last.report.tc, 3) << ")";
  }
  std::cout << "\n";
  const std::vector<learning::MissionCost> cost = MaxPayloadCosts(r);
  std::cout << "  search costs per run: episodes " << CostText(cost, CostField::kEpisodes) << ", learning failures "
            << CostText(cost, CostField::kLearningFailures) << ", monitoring flights "
            << CostText(cost, CostField::kMonitoringFlights) << " (" << CostText(cost, CostField::kMonitoringFailures)
            << " failed), deployed policies crashed " << CostText(cost, CostField::kDeployedFailures) << "; flights "
            << CostText(cost, CostField::kFlights) << ", failures " << CostText(cost, CostField::kFailures) << "\n";
}

RetuneStudySettings RetuneSettingsFrom(const ReflectStudySettings& s, const ReflectArgs& a) {
  RetuneStudySettings r;
  r.retune.task = s.task;
  r.retune.population = a.retune_population;
  r.retune.generations = a.retune_generations;
  r.reflection = s.reflection;
  if (!(a.retune_dcq_e > 0.0 && std::isfinite(a.retune_dcq_e))) {
    throw std::invalid_argument("--retune-dcq-e: expected > 0 m, got " + std::to_string(a.retune_dcq_e));
  }
  r.reflection.necessity.cog_change_e_m = a.retune_dcq_e;
  if (a.retune_alpha_th) {
    if (!(*a.retune_alpha_th >= 0.0 && *a.retune_alpha_th <= 1.0)) {
      throw std::invalid_argument("--retune-alpha-th: expected [0, 1], got " + std::to_string(*a.retune_alpha_th));
    }
    r.critical_cog_threshold = false;
    r.reflection.necessity.alpha_threshold = *a.retune_alpha_th;
  }
  r.timeline = a.retune_timeline;
  r.design_tunings = a.retune_design;
  r.tunings_per_change = a.retune_tunings;
  r.seed = a.seed;
  r.threads = a.threads;
  r.Validate();
  if (!(a.retune_margin >= 0.0 && a.retune_margin <= 1.0)) {
    throw std::invalid_argument("--retune-margin: expected [0, 1], got " + std::to_string(a.retune_margin));
  }
  return r;
}

// What a deployed execution scored: its performance, or that it failed.
std::string PerformanceText(const learning::TaskExecution& e) {
  return e.outcome.crashed ? "failed" : Fixed(e.outcome.performance, 4);
}

// One strategy's cells at a change: tunings, simulations, failures of every
// kind (failed tunings, monitoring flights, the deployed flight), whether the
// deployed gains crashed, TC and performance.
std::string RetuneCells(const RetuneChange& x, bool kept_tc) {
  const learning::MissionCost c = learning::CostOf(x.report);
  char cells[160];
  std::snprintf(cells, sizeof cells, "%7lld %5lld %4lld %-5s %-7s %-7s", x.report.episodes, x.simulations, c.failures(),
                c.deployed_failures ? "yes" : "no",
                Fixed(kept_tc ? DeployedTc(x.report) : x.report.tc, 3).c_str(),
                PerformanceText(x.report.deployed).c_str());
  return cells;
}

learning::MissionCost RetuneTotal(const RetuneTimeline& line) {
  learning::MissionCost total;
  for (const RetuneChange& c : line.changes) total += learning::CostOf(c.report);
  return total;
}

void PrintRetune(const std::vector<RetuneTimeline>& lines, const RetuneVerdict& verdict, int tunings_per_change) {
  const RetuneTimeline& refl = lines[0];
  const RetuneTimeline& always = lines[1];
  const RetuneTimeline& never = lines[2];
  std::cout << "\nRe-tuning as the learner (NSGA-II, warm-started from the current front), designed at "
            << Fixed(refl.changes.empty() ? 0.0 : refl.changes[0].from_kg, 2) << " kg in "
            << refl.design_simulations << " simulations; alpha_th " << Fixed(refl.alpha_threshold, 3)
            << "; both re-tuners: at most " << tunings_per_change
            << " tunings per change, a TC flight after each, stop at TC <= TC_th\n"
            << "  change       alpha       self-reflective: tunings sims fail crash TC      perf    "
               "| always: tunings sims fail crash TC      perf    | never: crash TC      perf\n";
  for (std::size_t c = 0; c < refl.changes.size(); ++c) {
    const RetuneChange& x = refl.changes[c];
    const RetuneChange& y = always.changes[c];
    const RetuneChange& z = never.changes[c];
    std::printf("  %.2f->%.2f   %.3f %-3s  %s | %s | %-5s %-7s %s\n", x.from_kg, x.to_kg, x.report.alpha,
                x.report.new_situation ? "new" : "", RetuneCells(x, true).c_str(), RetuneCells(y, false).c_str(),
                z.report.deployed.outcome.crashed ? "yes" : "no", Fixed(z.report.tc, 3).c_str(),
                PerformanceText(z.report.deployed).c_str());
  }
  const learning::MissionCost tr = RetuneTotal(refl), ta = RetuneTotal(always), tn = RetuneTotal(never);
  std::printf("  total: self-reflective %lld tunings, %lld simulations, %lld failures, %lld deployed crashed | always "
              "%lld tunings, %lld simulations, %lld failures, %lld deployed crashed | never %lld simulations, %lld "
              "deployed crashed (design %lld simulations not included)\n",
              tr.episodes, refl.simulations(), tr.failures(), tr.deployed_failures, ta.episodes, always.simulations(),
              ta.failures(), ta.deployed_failures, never.simulations(), tn.deployed_failures, refl.design_simulations);
  std::printf("  self-reflective performance >= (1 - %.2f) x always's after every change where always's gains "
              "fly the task: %s (%d changes where always's gains fail too)\n",
              verdict.margin, verdict.within ? "yes" : "no", verdict.both_failed);
}

RetuneVerdict ReportRetune(const std::vector<RetuneTimeline>& lines, double margin, int tunings_per_change,
                           const std::filesystem::path& out) {
  const RetuneVerdict verdict = JudgeRetune(lines, margin);
  PrintRetune(lines, verdict, tunings_per_change);
  WriteRetuneCsv(lines, out);
  std::cout << "wrote " << (out / "retune.csv").string() << "\n";
  return verdict;
}

nlohmann::json SettingsJson(const ReflectStudySettings& s, const ReflectArgs& a) {
  return {{"study", a.study}, {"gains", s.task.gains}, {"weights", s.weights}, {"levels", s.task.levels},
          {"designed_payload_kg", s.designed_payload_kg}, {"duration_s", s.task.duration_s},
          {"decision_period_samples", s.task.decision_period_samples}, {"de_reading", a.de_reading},
          {"normalisation", a.normalisation}, {"a", a.a}, {"phi_e_deg", a.phi_e_deg},
          {"theta_e_deg", a.theta_e_deg}, {"thresholds", a.thresholds},
          {"dcq_e", s.reflection.necessity.cog_change_e_m}, {"dcq_e_strict", a.dcq_e_strict}, {"de_e", a.de_e},
          {"alpha_th", s.reflection.necessity.alpha_threshold}, {"alpha_th_aggressive", a.alpha_th_aggressive}, {"b", a.b}, {"c1", a.c1},
          {"c2", a.c2}, {"tc_th", a.tc_th}, {"tc_th_max", a.tc_th_max}, {"ts_ref", a.ts_ref},
          {"tc_time", a.tc_time}, {"beta", a.beta}, {"floor_tolerance_m", a.floor_tolerance},
          {"settle_band_m", a.settle_band}, {"settle_ramp", a.settle_ramp}, {"gamma", a.gamma}, {"epsilon", a.epsilon}, {"ridge", a.ridge},
          {"replay", a.replay}, {"fits", a.fits}, {"converge_tol", a.converge_tol},
          {"converge_window", a.converge_window}, {"episode_max_init", a.episode_max_init},
          {"episode_scale", a.episode_scale}, {"episode_max_init_scaled", s.ScaledEpisodeMaxInit()},
          {"always_cap_scaled", s.ScaledAlwaysRelearnCap()}, {"tc_check_every", a.tc_check_every},
          {"relearn", a.relearn}, {"runs", a.runs}, {"seed", a.seed}};
}

void PrintSeparation(const std::string& name, const TcSeparation& x) {
  std::printf("  %-16s  %6d  %6d  %6d  %6d  %7d  %6.3f  %8d\n", name.c_str(), x.good_below, x.good_above, x.bad_below,
              x.bad_above, x.crashed, x.accuracy(), x.distinct_finite);
}

// The TC survey (issue 23, item 2): TC on seeded flights against the task's
// own requirement, for the task's band and every candidate.
void RunTcSurveyStudy(const ReflectStudySettings& s, const ReflectArgs& a, const std::filesystem::path& out) {
  TcSurveySettings t;
  t.task = s.task;
  t.termination = s.reflection.termination;
  t.flights = a.flights;
  t.spec_band_m = a.spec_band;
  t.seed = a.seed;
  t.threads = a.threads;
  const TcSurveyResult r = RunTcSurvey(t);
  const double th = t.termination.tc_threshold;
  std::cout << "\nTC survey: " << t.flights << " flights, payloads " << t.payload_min_kg << ".." << t.payload_max_kg
            << " kg, random level schedules; good = no failure and max(|p - p_r|, |p_e - p_er|) <= " << t.spec_band_m
            << " m from t_sr on\n  TC <= TC_th (" << th << ") against good:\n"
            << "  band, ramp        good<=  good>   bad<=   bad>    crashed  agree   distinct\n";
  PrintSeparation("task (" + FormatDouble(t.task.position_band_m) + ", " + FormatDouble(t.task.settle_ramp) + ")",
                  SeparateByThreshold(r.flights, th));
  int c = 0;
  for (double b : t.bands_m) {
    for (double ramp : t.ramps) PrintSeparation(FormatDouble(b) + ", " + FormatDouble(ramp), SeparateByThreshold(r.flights, th, c++));
  }
  WriteTcSurveyCsv(r, out);
  std::cout << "wrote " << (out / "tc_survey.csv").string() << "\n";
  PrintPlot(WriteTcDistribution(r, out));
}

void PrintConfusion(const std::string& what, const Confusion& c) {
  std::printf("  %-34s dCQ_e %-5s alpha_th %-5s  fails: predicted %3d, missed %3d | succeeds: false alarm %3d, kept %3d"
              "  (TPR %.3f, FPR %.3f)\n",
              what.c_str(), FormatDouble(c.cog_change_e_m).c_str(), FormatDouble(c.alpha_threshold).c_str(),
              c.true_positive, c.false_negative, c.false_positive, c.true_negative, c.tpr(), c.fpr());
}

// alpha against failure (issue 23, item 3).
void RunAlphaRocStudy(const ReflectStudySettings& s, const ReflectArgs& a, const std::filesystem::path& out) {
  AlphaRocSettings t;
  t.task = s.task;
  t.reflection = s.reflection;
  t.pretrain_episodes = s.ScaledEpisodeMaxInit();
  t.runs = a.runs;
  t.calibration_runs = a.roc_calibration_runs > 0 ? a.roc_calibration_runs : a.runs / 2;
  t.seed = a.seed;
  t.threads = a.threads;
  const AlphaRocResult r = RunAlphaRoc(t);
  int fails = 0;
  for (const AlphaSample& x : r.samples) fails += x.fails;
  std::cout << "\nalpha against failure: policies learned at each of " << t.payloads.size()
            << " payloads (0..0.35 kg) flown at " << t.flown_payloads.size() << " (0..0.35 kg by 0.01), " << t.runs << " runs (" << t.calibration_runs
            << " choose, " << t.runs - t.calibration_runs << " held out); " << fails << " of " << r.samples.size()
            << " flights fail (a failure limit, or TC > TC_th)\n";
  PrintConfusion("chosen on the calibration runs", r.chosen);
  PrintConfusion("chosen, on the held-out runs", r.chosen_held_out);
  PrintConfusion("seed defaults, on the held-out runs", r.seed_held_out);
  WriteAlphaRocCsv(r, out);
  std::cout << "wrote " << (out / "alpha_roc.csv").string() << ", " << (out / "alpha_samples.csv").string() << "\n";
  PrintPlot(WriteAlphaRocPlot(r, out));
}

void RunReflect(const ReflectArgs& a) {
  const ReflectStudySettings s = SettingsFrom(a);
  if (a.study == "alpha-roc") {
    const RunFolder folder = ClaimRunFolder(a.out_dir, "reflect", "--out", ExistingOutputFor(a.overwrite));
    RunAlphaRocStudy(s, a, folder.path());
    return;
  }
  if (a.study == "tc-survey") {
    const RunFolder folder = ClaimRunFolder(a.out_dir, "reflect", "--out", ExistingOutputFor(a.overwrite));
    RunTcSurveyStudy(s, a, folder.path());
    return;
  }
  ReflectStudies studies;
  studies.independent = a.study == "independent" || a.study == "all";
  studies.mission = a.study == "mission" || a.study == "all";
  studies.max_payload = a.study == "max-payload" || a.study == "all";
  const bool retune = a.study == "retune" || a.study == "all";
  const RetuneStudySettings retune_settings = RetuneSettingsFrom(s, a);
  // Claimed before any work: a bad --out fails at once, not after the study.
  const RunFolder folder = ClaimRunFolder(a.out_dir, "reflect", "--out", ExistingOutputFor(a.overwrite));
  const std::filesystem::path& out = folder.path();
  const bool terminal = StderrIsTerminal();
  ReflectProgress progress = [terminal](const std::string& what, int done, int total) {
    std::cerr << (terminal ? "\r" : "") << "reflect: " << what << " " << done << "/" << total
              << (terminal && done < total ? "   " : "\n") << std::flush;
  };
  const ReflectStudyResult r = studies.independent || studies.mission || studies.max_payload
                                   ? RunReflectStudy(s, studies, progress)
                                   : ReflectStudyResult{};
  std::vector<RetuneTimeline> retuned;
  if (retune) {
    progress("retune", 0, 1);
    retuned = RunRetuneStudy(retune_settings, out / "retune");
    progress("retune", 1, 1);
  }
  if (!r.pretrain_episodes.empty()) {
    std::cout << "greedy executions (monitors, TC checks): " << r.greedy_flights << " flown, " << r.greedy_reuses
              << " reused (the same levels as the last greedy flight); learning episodes replayed: "
              << r.episode_reuses << "\n";
    std::cout << "pre-training at " << s.designed_payload_kg << " kg: "
              << MeanSdText(std::vector<double>(r.pretrain_episodes.begin(), r.pretrain_episodes.end()), 1)
              << " episodes\n";
  }
  if (studies.independent || studies.mission || studies.max_payload) {
    std::cout << "the strategy's thresholds: dCQ_e " << FormatDouble(s.reflection.necessity.cog_change_e_m)
              << " m, alpha_th " << FormatDouble(s.reflection.necessity.alpha_threshold) << " ("
              << (a.dcq_e || a.alpha_th ? "given" : a.thresholds == "seed" ? "Table 2.2" : "measured: --study alpha-roc on seed 101")
              << ")\n";
  }
  if (studies.independent) ReportIndependent(r, out);
  if (studies.mission) ReportMission(r, out);
  if (studies.max_payload) PrintMaxPayload(r);
  std::optional<RetuneVerdict> verdict;
  if (retune) verdict = ReportRetune(retuned, a.retune_margin, a.retune_tunings, out);
  WriteReflectResults(SettingsJson(s, a), r, studies, retuned, verdict, out);
  std::cout << "wrote " << (out / "results.json").string() << "\n";
  const std::vector<Claim> claims = ReflectClaims(r, studies, retune ? &retuned : nullptr);
  std::map<std::string, int> counts;
  std::cout << "\nclaims (notes §5, re-tuning R1-R3):";
  for (const Claim& c : claims) {
    const std::string v(ClaimVerdictName(c.verdict));
    ++counts[v];
    std::cout << " " << c.id << " " << (v == "holds" ? "+" : v == "does not hold" ? "-" : v == "by construction" ? "c" : "?");
  }
  std::cout << "\n ";
  for (const auto& [v, n] : counts) std::cout << " " << v << " " << n << ";";
  std::cout << " (+ holds, - does not hold, c by construction, ? not checked)\n";
  WriteClaimsCsv(claims, out);
  std::cout << "wrote " << (out / "claims.csv").string() << "\n";
}

// The study, its folder and the payload task (ch. 2 §2.6.1).
void AddTaskOptions(CLI::App* cmd, ReflectArgs& a) {
  cmd->add_option("--study", a.study, "independent|mission|max-payload|retune|tc-survey|alpha-roc|all (default all; all includes neither tc-survey "
                  "nor alpha-roc)")
      ->check(CLI::IsMember({"independent", "mission", "max-payload", "retune", "tc-survey", "alpha-roc", "all"}));
  AddOutputOptions(cmd, &a.out_dir, &a.overwrite, "output folder (default runs/reflect-<timestamp>)");
  cmd->add_option("--gains", a.gains, "PID gain set of the execution layer (default set4)");
  cmd->add_option("--weights", a.weights, "payloads (kg), strictly increasing (default 0.1 0.15 0.2 0.25 0.3)")
      ->check(NonEmpty());
  cmd->add_option("--levels", a.levels,
                  "payload feed-forward levels (kg), the MDP's actions, strictly increasing (default 0 0.05 .. 0.4)");
  cmd->add_option("--designed-payload", a.designed, "payload the first policy is learned for (default 0.1 kg)");
  cmd->add_option("--duration", a.duration, "task duration (s, default 15)");
  cmd->add_option("--decision-period", a.decision_period, "control samples per decision epoch; 0 (default): one decision per task, the level held throughout; 5 = 0.1 s epochs");
  cmd->add_option("--de-reading", a.de_reading,
                  "Delta E of (2.1): progress toward p_er (default) or body (the arm's travel in the body frame)")
      ->check(CLI::IsMember({"progress", "body"}));
}

// The necessity degree (2.1) and the episode budget (2.6).
void AddNecessityOptions(CLI::App* cmd, ReflectArgs& a) {
  cmd->add_option("--normalisation", a.normalisation, "(2.1): relative (x - x_e)/x_e (default) or raw");
  cmd->add_option("--a", a.a, "importance weights a1..a4 of (2.1) (default 1 1 1 1)");
  cmd->add_option("--phi-e-deg", a.phi_e_deg, "critical roll (deg, default 60)");
  cmd->add_option("--theta-e-deg", a.theta_e_deg, "critical pitch (deg, default 60)");
  cmd->add_option("--thresholds", a.thresholds,
                  "the strategy's dCQ_e and alpha_th: measured (default; chosen by --study alpha-roc on seed 101, "
                  "docs/learning.md) or seed (Table 2.2: 0.15 m, 0.5); --dcq-e and --alpha-th win over it")
      ->check(CLI::IsMember({"measured", "seed"}));
  cmd->add_option("--dcq-e", a.dcq_e, "critical CoG change (m; default from --thresholds)");
  cmd->add_option("--dcq-e-strict", a.dcq_e_strict, "the strict critical CoG change of Fig. 2.3 (m, default 0.05)");
  cmd->add_option("--de-e", a.de_e, "least effective end-effector change (m, default 0.01)");
  cmd->add_option("--alpha-th", a.alpha_th, "new-situation threshold (default from --thresholds)");
  cmd->add_option("--alpha-th-aggressive", a.alpha_th_aggressive, "second threshold of Fig. 2.4 (default 0.3)");
  cmd->add_option("--b", a.b, "b of (2.6) (default 2)");
}

// The termination condition TC (2.7) and the reward.
void AddTerminationOptions(CLI::App* cmd, ReflectArgs& a) {
  cmd->add_option("--c1", a.c1, "accuracy weight of (2.7) (default 80)");
  cmd->add_option("--c2", a.c2, "time weight of (2.7) (default 20)");
  cmd->add_option("--tc-th", a.tc_th, "TC_th (default 0.7)");
  cmd->add_option("--tc-th-max", a.tc_th_max, "TC_th_max (default 0.95)");
  cmd->add_option("--ts-ref", a.ts_ref, "t_sr (s, default 10)");
  cmd->add_option("--tc-time", a.tc_time, "time term of (2.7): one-sided (default), symmetric, relative");
  cmd->add_option("--beta", a.beta, "beta1 beta2 beta3 of the reward (default 10000 800 50)");
  cmd->add_option("--floor-tolerance", a.floor_tolerance, "altitude floor tolerance below 0.3 m (m, default 0.01)");
  cmd->add_option("--settle-band", a.settle_band, "|p - p_r|, |p_e - p_er| band of t_s (m, default 0.015, calibrated by --study tc-survey)");
  cmd->add_option("--settle-ramp", a.settle_ramp,
                  "the band's edge is graded over [band, band (1 + ramp)]; 0: the hard band (default 0.5)");
  cmd->add_option("--roc-calibration-runs", a.roc_calibration_runs,
                  "alpha-roc: runs that choose dCQ_e and alpha_th; the rest are held out (default: half of --runs)");
  cmd->add_option("--flights", a.flights, "flights of the TC survey (study tc-survey, default 300)");
  cmd->add_option("--spec-band", a.spec_band,
                  "tolerance of the task requirement the TC survey labels flights by (m, default 0.02)");
}

// The AVI learner, its budgets, the max-payload search and the runs.
void AddLearnerOptions(CLI::App* cmd, ReflectArgs& a) {
  cmd->add_option("--gamma", a.gamma, "discount per decision epoch (default 0.99)");
  cmd->add_option("--epsilon", a.epsilon, "epsilon-greedy exploration (default 0.1)");
  cmd->add_option("--ridge", a.ridge, "ridge of the least-squares fit (default 1e-6)");
  cmd->add_option("--replay", a.replay, "replay capacity in transitions (default 50000)");
  cmd->add_option("--fits", a.fits, "fitting sweeps per episode (default 1)");
  cmd->add_option("--converge-tol", a.converge_tol, "relative weight change of AVI convergence (default 1e-3)");
  cmd->add_option("--converge-window", a.converge_window, "consecutive episodes below it (default 10)");
  cmd->add_option("--episode-max-init", a.episode_max_init, "episode_max^init of (2.6) (default 10000)");
  cmd->add_option("--always-cap", a.always_cap, "always-RL's episode cap (default 30000)");
  cmd->add_option("--episode-scale", a.episode_scale, "scales every episode budget, (0, 1] (default 1)");
  cmd->add_option("--tc-check-every", a.tc_check_every, "learning episodes between TC checks (default 1)");
  cmd->add_option("--relearn", a.relearn, "warm (default): re-learn from the current policy; fresh: from scratch")
      ->check(CLI::IsMember({"warm", "fresh"}));
  cmd->add_option("--max-payload-step", a.max_payload_step, "step of the max-payload search (kg, default 0.01)");
  cmd->add_option("--max-payload-limit", a.max_payload_limit, "heaviest payload searched (kg, default 0.5)");
  cmd->add_option("--runs", a.runs, "seeded runs (default 1)");
  cmd->add_option("--seed", a.seed, "seed; run r, case c use stream (r, c) (default 1)")->check(SeedValue());
  cmd->add_option("--threads", a.threads, "OpenMP threads across cases (default: all cores)")->check(ThreadCount());
}

// Re-tuning as the learner (study retune).
void AddRetuneOptions(CLI::App* cmd, ReflectArgs& a) {
  cmd->add_option("--retune-population", a.retune_population, "NSGA-II population of one re-tuning (default 40)");
  cmd->add_option("--retune-generations", a.retune_generations,
                  "NSGA-II generations of one re-tuning, the re-tuner's episode (default 15)");
  cmd->add_option("--retune-tunings", a.retune_tunings,
                  "both re-tuning strategies: at most this many re-tunings per change, each followed by a TC "
                  "flight, stopping at TC <= TC_th (default 3)");
  cmd->add_option("--retune-design", a.retune_design, "re-tunings at the first payload before the timeline (default 3)");
  cmd->add_option("--retune-timeline", a.retune_timeline, "payload timeline (kg, default 0.1 0.15 0.2 0.25 0.3 0.1)");
  cmd->add_option("--retune-dcq-e", a.retune_dcq_e,
                  "critical CoG change of the re-tuning study (m, default 0.01 = the floor tolerance)");
  cmd->add_option("--retune-alpha-th", a.retune_alpha_th,
                  "alpha_th of the re-tuning study, [0, 1] (default: alpha of level flight at the critical CoG change)");
  cmd->add_option("--retune-margin", a.retune_margin,
                  "claimed margin: self-reflective performance >= (1 - margin) x always re-tuning's (default 0.2)");
}
}  // namespace

void AddReflectCommand(CLI::App* learn) {
  auto a = std::make_shared<ReflectArgs>();
  CLI::App* cmd = learn->add_subcommand(
      "reflect", "Self-reflective learning on the payload task (seed ch. 2: Figures 2.3-2.6, Tables 2.3-2.4)");
  AddTaskOptions(cmd, *a);
  AddNecessityOptions(cmd, *a);
  AddTerminationOptions(cmd, *a);
  AddLearnerOptions(cmd, *a);
  AddRetuneOptions(cmd, *a);
  cmd->callback([a]() { RunReflect(*a); });
}

}  // namespace sera::toolbox
