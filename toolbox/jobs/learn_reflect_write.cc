#include "sera/toolbox/jobs/learn_reflect_write.h"

#include <cmath>
#include <numbers>
#include <sstream>

#include "sera/toolbox/io/csv_table.h"
#include "sera/toolbox/io/gnuplot.h"
#include "sera/toolbox/io/learn_report.h"
#include "sera/toolbox/io/solver_json.h"

namespace sera::toolbox {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

learning::MeanSd Stat(const std::vector<double>& v) { return learning::Summarize(v); }

double SumRuns(const std::vector<double>& v) {
  double sum = 0.0;
  for (double x : v) sum += x;
  return sum;
}

// JSON has no infinity: a crashed execution's TC is written as null.
nlohmann::json Number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

// The performance a deployed flight scores: 0 when it failed.
double Flown(const learning::TaskExecution& e) { return e.outcome.crashed ? 0.0 : e.outcome.performance; }

nlohmann::json ExecutionJson(const learning::TaskExecution& e) {
  return {{"max_abs_roll_deg", e.reading.max_abs_roll_rad / kDeg},
          {"max_abs_pitch_deg", e.reading.max_abs_pitch_rad / kDeg},
          {"cog_change_m", e.reading.cog_change_m},
          {"end_effector_change_m", e.reading.end_effector_change_m},
          {"settling_time_s", e.outcome.settling_time_s},
          {"settled", e.outcome.settled},
          {"failed", e.outcome.crashed},
          {"performance", e.outcome.performance}};
}

nlohmann::json CaseJson(const ReflectCase& c) {
  const learning::ReflectionReport& r = c.report;
  nlohmann::json history = nlohmann::json::array();
  for (const learning::TcCheck& h : r.tc_history) history.push_back({h.episode, Number(h.tc)});
  return {{"run", c.run},
          {"from_kg", c.from_kg},
          {"weight_kg", c.weight_kg},
          {"alpha", r.alpha},
          {"new_situation", r.new_situation},
          {"episode_max", r.episode_max},
          {"episodes", r.episodes},
          {"failures", r.failures},
          {"tc", Number(r.tc)},
          {"tc_before", Number(r.tc_before)},
          {"status", std::string(learning::ReflectionStatusName(r.status))},
          {"converged", r.converged},
          {"monitored", ExecutionJson(r.monitored)},
          {"deployed", ExecutionJson(r.deployed)},
          {"tc_history", history}};
}

AlphaRow TabulateAlpha(const ReflectStudyResult& r, int w) {
  const ReflectStudySettings& s = r.settings;
  const double th = s.figure_alpha_threshold, th2 = s.aggressive_alpha_threshold;
  const long long init = s.ScaledEpisodeMaxInit();
  AlphaRow row;
  row.weight_kg = s.weights[w];
  for (int run = 0; run < s.runs; ++run) {
    const learning::TaskExecution& e = r.monitor[run][w];
    row.loose.push_back(AlphaWith(s, e.reading, s.figure_cog_change_e_m));
    row.strict.push_back(AlphaWith(s, e.reading, s.strict_cog_change_e_m));
    row.performance.push_back(e.outcome.performance);
    row.failed_runs += e.outcome.crashed;
  }
  // (2.6) at the mean α of the runs.
  const double lm = Stat(row.loose).mean, sm = Stat(row.strict).mean;
  row.episode_max[0] = learning::MaxEpisodes(lm, init, s.reflection.b, th);
  row.episode_max[1] = learning::MaxEpisodes(lm, init, s.reflection.b, th2);
  row.episode_max[2] = learning::MaxEpisodes(sm, init, s.reflection.b, th);
  row.episode_max[3] = learning::MaxEpisodes(sm, init, s.reflection.b, th2);
  return row;
}

TerminationRow TabulateTermination(const ReflectStudyResult& r, const TerminationVariant& variant,
                                   const std::vector<std::vector<ReflectCase>>& cases, int w) {
  TerminationRow row;
  row.variant = variant;
  row.weight_kg = r.settings.weights[w];
  using learning::ReflectionStatus;
  for (int run = 0; run < r.settings.runs; ++run) {
    const learning::ReflectionReport& c = cases[run][w].report;
    row.alpha.push_back(c.alpha);
    row.episode_max.push_back(static_cast<double>(c.episode_max));
    row.episodes.push_back(static_cast<double>(c.episodes));
    row.failures.push_back(static_cast<double>(c.failures));
    row.tc.push_back(c.tc);
    row.new_runs += c.new_situation;
    row.finished += c.status == ReflectionStatus::kFinished;
    row.stable += c.status == ReflectionStatus::kStable;
    row.unstable += c.status == ReflectionStatus::kUnstable;
    row.not_new += c.status == ReflectionStatus::kNotNew;
    row.cost.push_back(learning::CostOf(c));
  }
  return row;
}

std::string AlphaPlotScript(const IndependentTables& t, const ReflectStudySettings& s,
                            const std::filesystem::path& png) {
  const double th = s.figure_alpha_threshold, th2 = s.aggressive_alpha_threshold;
  std::string blocks;
  for (const AlphaRow& a : t.alpha) {
    blocks += FormatDouble(a.weight_kg) + " " + FormatDouble(Stat(a.loose).mean) + " " +
              FormatDouble(Stat(a.strict).mean);
    for (long long e : a.episode_max) blocks += " " + std::to_string(e);
    blocks += "\n";
  }
  std::ostringstream gp;
  gp << "set terminal pngcairo size 1100,450 noenhanced\nset output " << GnuplotPath(png) << "\n"
     << "$d << EOD\n" << blocks << "EOD\nset multiplot layout 1,2\n"
     << "set title 'necessity degree (Fig. 2.3)'\nset xlabel 'payload (kg)'\nset ylabel 'alpha'\n"
     << "set yrange [0:1.05]\nset key bottom right\nset grid\n"
     << "plot $d u 1:2 w lp pt 7 t 'dCQ_e loose', $d u 1:3 w lp pt 5 t 'dCQ_e strict', "
     << th << " w l dt 2 t 'alpha_th', " << th2 << " w l dt 3 t 'alpha_th aggressive'\n"
     << "set title 'maximum episodes (Fig. 2.4)'\nset ylabel 'episode_max'\nset autoscale y\n"
     << "plot $d u 1:4 w lp t 'loose, th', $d u 1:5 w lp t 'loose, th2', $d u 1:6 w lp t 'strict, th', "
        "$d u 1:7 w lp t 'strict, th2'\nunset multiplot\n";
  return gp.str();
}

MissionChangeRow TabulateMissionChange(const ReflectStudyResult& r, int c) {
  const ReflectStudySettings& s = r.settings;
  MissionChangeRow row;
  row.from_kg = s.weights[c];
  row.to_kg = s.weights[c + 1];
  for (int run = 0; run < s.runs; ++run) {
    const learning::ReflectionReport& x = r.mission_reflective[run][c].report;
    const learning::ReflectionReport& y = r.mission_always[run][c].report;
    row.alpha.push_back(x.alpha);
    row.new_runs += x.new_situation;
    // A kept policy counts as finished only when its own flight meets TC_th
    // (the seed reports TC := 0 there, L187, but the kept flight can crash).
    const double th = s.reflection.termination.tc_threshold;
    row.finished += x.status == learning::ReflectionStatus::kFinished ||
                    (x.status == learning::ReflectionStatus::kNotNew && x.tc_before <= th);
    row.reflective_deployed_failures += x.deployed.outcome.crashed;
    row.always_deployed_failures += y.deployed.outcome.crashed;
    row.always_failures.push_back(static_cast<double>(y.failures));
    row.always_episodes.push_back(static_cast<double>(y.episodes));
    row.reflective_failures.push_back(static_cast<double>(x.failures));
    row.reflective_episodes.push_back(static_cast<double>(x.episodes));
    row.reflective_tc.push_back(x.tc);
    row.always_tc.push_back(y.tc);
    row.performance_before.push_back(x.monitored.outcome.performance);
    row.performance_after.push_back(x.deployed.outcome.performance);
    row.always_performance.push_back(y.deployed.outcome.performance);
    row.reflective_cost.push_back(learning::CostOf(x));
    row.always_cost.push_back(learning::CostOf(y));
  }
  return row;
}

std::vector<RetestRow> TabulateRetest(const ReflectStudyResult& r) {
  const ReflectStudySettings& s = r.settings;
  std::vector<RetestRow> rows;
  if (r.retest.empty() || r.retest[0].empty()) return rows;
  for (std::size_t w = 0; w < s.weights.size(); ++w) {
    RetestRow row;
    row.weight_kg = s.weights[w];
    for (int run = 0; run < s.runs; ++run) {
      if (r.retest[run].size() <= w) continue;
      const double a = learning::NecessityDegree(r.retest[run][w].reading, s.reflection.necessity);
      row.alpha.push_back(a);
      row.new_runs += learning::IsNewSituation(a, s.reflection.necessity.alpha_threshold);
    }
    rows.push_back(std::move(row));
  }
  return rows;
}

// Figure 2.5's series and Figure 2.6's performance per payload, run 0.
std::string Link1PlotScript(const ReflectStudyResult& r, const std::string& lines, const std::string& points,
                            const std::filesystem::path& png) {
  std::string names;
  for (std::size_t w = 0; w < r.settings.weights.size(); ++w) {
    names += (w ? " " : "") + FormatFixed(r.settings.weights[w], 2);
  }
  std::ostringstream gl;
  gl << "set terminal pngcairo size 1100,450 noenhanced\nset output " << GnuplotPath(png) << "\n"
     << "$l << EOD\n" << lines << "EOD\n$p << EOD\n" << points << "EOD\nset multiplot layout 1,2\n"
     << "set title 'link 1 in the mission, run 0 (Fig. 2.5)'\nset xlabel 't (s)'\nset ylabel 'eta_1 (deg)'\nset grid\n"
     << "names = " << GnuplotString(names) << "\n"
     << "plot for [i=0:" << r.mission_series.size() - 1 << "] $l index i u 1:2 w l t word(names, i + 1).' kg'\n"
     << "set title 'task performance 100/sum ITSE, run 0 (Fig. 2.6)'\nset xlabel 'payload (kg)'\n"
     << "set ylabel 'performance'\nset logscale y\nplot $p u 1:2 w lp pt 7 notitle\nunset multiplot\n";
  return gl.str();
}

std::vector<LearningRow> TabulateLearning(const ReflectStudyResult& r) {
  const ReflectStudySettings& s = r.settings;
  const double th = s.reflection.termination.tc_threshold;
  std::vector<LearningRow> rows;
  for (std::size_t w = 0; w < s.weights.size(); ++w) {
    LearningRow row;
    row.weight_kg = s.weights[w];
    for (int run = 0; run < s.runs; ++run) {
      const LearningCheck& c = r.learning_checks[run][w];
      row.settled_fraction.push_back(c.settled_fraction);
      row.final_tc.push_back(c.curve.checks.empty() ? 0.0 : c.curve.checks.back().tc);
      for (const learning::TcCheck& h : c.curve.checks) {
        if (2 * h.episode <= c.curve.episodes) continue;  // the second half, as SettledFraction
        ++row.checks;
        row.settled_checks += h.tc <= th;
      }
    }
    row.fixed_true_tc = r.fixed_true_tc[w];
    row.fixed_designed_tc = r.fixed_designed_tc[w];
    rows.push_back(row);
  }
  return rows;
}

nlohmann::json IndependentJson(const ReflectStudyResult& r) {
  const ReflectStudySettings& s = r.settings;
  const int runs = s.runs, nw = static_cast<int>(s.weights.size());
  const std::vector<TerminationVariant> variants = Table23Variants();
  nlohmann::json table = nlohmann::json::array();
  for (std::size_t v = 0; v < variants.size(); ++v) {
    for (int w = 0; w < nw; ++w) {
      for (int run = 0; run < runs; ++run) {
        table.push_back(CaseJson(r.table23[v][run][w]));
        table.back()["c1"] = variants[v].c1;
        table.back()["c2"] = variants[v].c2;
        table.back()["tc_th"] = variants[v].tc_threshold;
      }
    }
  }
  nlohmann::json monitor = nlohmann::json::array();
  for (int run = 0; run < runs; ++run) {
    for (int w = 0; w < nw; ++w) {
      nlohmann::json m = ExecutionJson(r.monitor[run][w]);
      m["run"] = run;
      m["weight_kg"] = s.weights[w];
      m["alpha_loose"] = AlphaWith(s, r.monitor[run][w].reading, s.figure_cog_change_e_m);
      m["alpha"] = learning::NecessityDegree(r.monitor[run][w].reading, s.reflection.necessity);
      m["alpha_strict"] = AlphaWith(s, r.monitor[run][w].reading, s.strict_cog_change_e_m);
      monitor.push_back(m);
    }
  }
  nlohmann::json checks = nlohmann::json::array();
  for (int run = 0; run < runs; ++run) {
    for (int w = 0; w < nw; ++w) {
      const LearningCheck& c = r.learning_checks[run][w];
      nlohmann::json episodes = nlohmann::json::array(), tc = nlohmann::json::array();
      for (const learning::TcCheck& h : c.curve.checks) {
        episodes.push_back(h.episode);
        tc.push_back(Number(h.tc));
      }
      long long failures = 0;
      for (char f : c.curve.episode_failed) failures += f;
      checks.push_back({{"run", run}, {"weight_kg", c.weight_kg}, {"alpha", c.alpha}, {"budget", c.budget},
                        {"failures", failures}, {"settled_fraction", c.settled_fraction}, {"episode", episodes},
                        {"tc", tc}});
    }
  }
  nlohmann::json settled = nlohmann::json::array();
  for (const LearningRow& row : TabulateLearning(r)) {
    settled.push_back({{"weight_kg", row.weight_kg}, {"per_run", row.settled_fraction},
                       {"mean", Stat(row.settled_fraction).mean}, {"sd", Stat(row.settled_fraction).sd},
                       {"pooled", row.checks ? static_cast<double>(row.settled_checks) / row.checks : 0.0},
                       {"checks", row.checks}, {"fixed_true_payload_tc", Number(row.fixed_true_tc)},
                       {"fixed_designed_payload_tc", Number(row.fixed_designed_tc)}});
  }
  return {{"monitor", monitor}, {"table_2_3", table}, {"settled_fraction", settled}, {"learning_checks", checks}};
}

nlohmann::json MissionJson(const ReflectStudyResult& r) {
  const ReflectStudySettings& s = r.settings;
  const int changes = static_cast<int>(s.weights.size()) - 1;
  nlohmann::json rows = nlohmann::json::array();
  for (int c = 0; c < changes; ++c) {
    for (int run = 0; run < s.runs; ++run) {
      rows.push_back({{"reflective", CaseJson(r.mission_reflective[run][c])}, {"always", CaseJson(r.mission_always[run][c])}});
    }
  }
  nlohmann::json retest = nlohmann::json::array();
  if (!r.retest.empty() && !r.retest[0].empty()) {
    for (std::size_t w = 0; w < s.weights.size(); ++w) {
      for (int run = 0; run < s.runs; ++run) {
        if (r.retest[run].size() <= w) continue;
        nlohmann::json e = ExecutionJson(r.retest[run][w]);
        e["run"] = run;
        e["weight_kg"] = s.weights[w];
        e["alpha"] = learning::NecessityDegree(r.retest[run][w].reading, s.reflection.necessity);
        retest.push_back(e);
      }
    }
  }
  // Deployed (or kept) policies whose flight failed, per change, summed over the runs.
  nlohmann::json deployed_reflective = nlohmann::json::array(), deployed_always = nlohmann::json::array();
  for (int c = 0; c < changes; ++c) {
    int a = 0, b = 0;
    for (int run = 0; run < s.runs; ++run) {
      a += r.mission_reflective[run][c].report.deployed.outcome.crashed;
      b += r.mission_always[run][c].report.deployed.outcome.crashed;
    }
    deployed_reflective.push_back(a);
    deployed_always.push_back(b);
  }
  // Every flight's cost per change and in total, mean ± sd over runs (issue 23, item 3).
  const MissionTables tables = TabulateMission(r);
  nlohmann::json per_change = nlohmann::json::array();
  for (const MissionChangeRow& c : tables.changes) {
    per_change.push_back({{"from_kg", c.from_kg}, {"to_kg", c.to_kg}, {"reflective", CostJson(c.reflective_cost)},
                          {"always", CostJson(c.always_cost)}});
  }
  return {{"changes", rows},
          {"retest", retest},
          {"deployed_failures", {{"reflective", deployed_reflective}, {"always", deployed_always}}},
          {"costs", {{"per_change", per_change},
                     {"total", {{"reflective", CostJson(tables.total_reflective_cost)},
                                {"always", CostJson(tables.total_always_cost)}}}}}};
}

nlohmann::json MaxPayloadJson(const ReflectStudyResult& r) {
  nlohmann::json search = nlohmann::json::array();
  for (const std::vector<ReflectCase>& run : r.max_payload_search) {
    for (const ReflectCase& c : run) search.push_back(CaseJson(c));
  }
  return {{"max_payload_kg", r.max_payload_kg}, {"search", search}, {"costs", CostJson(MaxPayloadCosts(r))}};
}

nlohmann::json RetuneJson(const std::vector<RetuneTimeline>& lines, const RetuneVerdict& verdict) {
  const RetuneTimeline& refl = lines[0];
  nlohmann::json rows = nlohmann::json::array();
  for (std::size_t c = 0; c < refl.changes.size(); ++c) {
    nlohmann::json row = {{"from_kg", refl.changes[c].from_kg}, {"to_kg", refl.changes[c].to_kg}};
    for (const RetuneTimeline& l : lines) {
      const RetuneChange& ch = l.changes[c];
      row[l.strategy] = {{"alpha", ch.report.alpha},
                         {"new_situation", ch.report.new_situation},
                         {"tunings", ch.report.episodes},
                         {"simulations", ch.simulations},
                         {"tc", Number(ch.report.tc)},
                         {"status", std::string(learning::ReflectionStatusName(ch.report.status))},
                         {"deployed", ExecutionJson(ch.report.deployed)},
                         {"monitoring_flights", ch.report.monitoring_flights},
                         {"failures", learning::CostOf(ch.report).failures()},
                         {"deployed_failed", ch.report.deployed.outcome.crashed}};
    }
    rows.push_back(row);
  }
  return {{"changes", rows},
          {"design_simulations", refl.design_simulations},
          {"simulations", {{"self-reflective", refl.simulations()},
                           {"always", lines[1].simulations()},
                           {"never", lines[2].simulations()}}},
          {"margin", verdict.margin},
          {"alpha_threshold", refl.alpha_threshold},
          {"within_margin", verdict.within}};
}

}  // namespace

IndependentTables TabulateIndependent(const ReflectStudyResult& r) {
  IndependentTables t;
  const int nw = static_cast<int>(r.settings.weights.size());
  for (int w = 0; w < nw; ++w) t.alpha.push_back(TabulateAlpha(r, w));
  const std::vector<TerminationVariant> variants = Table23Variants();
  for (std::size_t v = 0; v < variants.size(); ++v) {
    for (int w = 0; w < nw; ++w) t.termination.push_back(TabulateTermination(r, variants[v], r.table23[v], w));
  }
  t.learning = TabulateLearning(r);
  return t;
}

PlotOutcome WriteLearningCurves(const ReflectStudyResult& r, const std::filesystem::path& out) {
  CsvTable csv({"run", "weight_kg", "episode", "tc", "episode_failed", "failures_so_far"});
  std::ostringstream blocks;
  std::string tc_plots, failure_plots;
  for (int run = 0; run < r.settings.runs; ++run) {
    for (std::size_t w = 0; w < r.settings.weights.size(); ++w) {
      const LearningCheck& c = r.learning_checks[run][w];
      long long failures = 0, counted = 0;
      if (run == 0) blocks << "$w" << w << " << EOD\n";
      for (const learning::TcCheck& h : c.curve.checks) {
        while (counted < h.episode) failures += c.curve.episode_failed[counted++];
        const bool failed = c.curve.episode_failed[h.episode - 1] != 0;
        csv.AddRow({std::to_string(run), FormatDouble(c.weight_kg), std::to_string(h.episode),
                    std::isfinite(h.tc) ? FormatDouble(h.tc) : "inf", failed ? "1" : "0", std::to_string(failures)});
        // A crash (TC = inf) is drawn at 1e4, above every finite TC of the task (<= about 510).
        if (run == 0) blocks << h.episode << " " << FormatDouble(std::isfinite(h.tc) ? std::max(h.tc, 1e-4) : 1e4) << " " << failures << "\n";
      }
      if (run == 0) {
        blocks << "EOD\n";
        const std::string name = GnuplotString(FormatFixed(c.weight_kg, 2) + " kg");
        tc_plots += (tc_plots.empty() ? "" : ", ") + std::string("$w") + std::to_string(w) + " u 1:2 w steps t " + name;
        failure_plots += (failure_plots.empty() ? "" : ", ") + std::string("$w") + std::to_string(w) + " u 1:3 w steps t " + name;
      }
    }
  }
  csv.Write(out / "learning.csv");
  const double th = r.settings.reflection.termination.tc_threshold;
  std::ostringstream gp;
  gp << "set terminal pngcairo size 1100,450 noenhanced\nset output " << GnuplotPath(out / "learning_curves.png") << "\n"
     << blocks.str() << "set multiplot layout 1,2\nset grid\nset key top right\nset logscale x\n"
     << "set title 'greedy TC while learning from the designed policy (run 0; a crash at 1e4)'\n"
     << "set xlabel 'learning episode'\nset ylabel 'TC'\nset logscale y\nplot " << tc_plots << ", " << th
     << " w l dt 2 lw 2 t 'TC_th'\nunset logscale y\nset title 'failed learning episodes so far (run 0)'\n"
     << "set ylabel 'failures'\nset key bottom right\nplot " << failure_plots << "\nunset multiplot\n";
  return DrawPlot(gp.str(), out / "learning_curves.png");
}

PlotOutcome WriteAlpha(const IndependentTables& t, const ReflectStudySettings& s, const std::filesystem::path& out) {
  CsvTable alpha({"weight_kg", "alpha_loose_mean", "alpha_loose_sd", "alpha_strict_mean", "alpha_strict_sd",
                  "episode_max_loose_th", "episode_max_loose_th2", "episode_max_strict_th",
                  "episode_max_strict_th2", "performance_mean", "failed_runs"});
  for (const AlphaRow& a : t.alpha) {
    alpha.AddRow({FormatDouble(a.weight_kg), FormatDouble(Stat(a.loose).mean), FormatDouble(Stat(a.loose).sd),
                  FormatDouble(Stat(a.strict).mean), FormatDouble(Stat(a.strict).sd),
                  std::to_string(a.episode_max[0]), std::to_string(a.episode_max[1]),
                  std::to_string(a.episode_max[2]), std::to_string(a.episode_max[3]),
                  FormatDouble(Stat(a.performance).mean), FormatDouble(a.failed_runs)});
  }
  alpha.Write(out / "alpha.csv");
  return DrawPlot(AlphaPlotScript(t, s, out / "alpha.png"), out / "alpha.png");
}

void WriteTermination(const IndependentTables& t, const std::filesystem::path& out) {
  CsvTable term({"c1", "c2", "tc_th", "weight_kg", "alpha_mean", "new_runs", "episode_max_mean", "episodes_mean",
                 "episodes_sd", "failures_mean", "tc_mean", "tc_sd", "finished", "stable", "unstable", "not_new",
                 "monitoring_flights_mean", "monitoring_failures_mean", "deployed_failures", "flights_mean",
                 "failures_mean_all"});
  for (const TerminationRow& row : t.termination) {
    term.AddRow({FormatDouble(row.variant.c1), FormatDouble(row.variant.c2), FormatDouble(row.variant.tc_threshold),
                 FormatDouble(row.weight_kg), FormatDouble(Stat(row.alpha).mean), std::to_string(row.new_runs),
                 FormatDouble(Stat(row.episode_max).mean), FormatDouble(Stat(row.episodes).mean),
                 FormatDouble(Stat(row.episodes).sd), FormatDouble(Stat(row.failures).mean),
                 FormatDouble(Stat(row.tc).mean), FormatDouble(Stat(row.tc).sd), std::to_string(row.finished),
                 std::to_string(row.stable), std::to_string(row.unstable), std::to_string(row.not_new),
                 FormatDouble(Stat(CostPerRun(row.cost, CostField::kMonitoringFlights)).mean),
                 FormatDouble(Stat(CostPerRun(row.cost, CostField::kMonitoringFailures)).mean),
                 FormatDouble(SumRuns(CostPerRun(row.cost, CostField::kDeployedFailures))),
                 FormatDouble(Stat(CostPerRun(row.cost, CostField::kFlights)).mean),
                 FormatDouble(Stat(CostPerRun(row.cost, CostField::kFailures)).mean)});
  }
  term.Write(out / "termination.csv");
}

MissionTables TabulateMission(const ReflectStudyResult& r) {
  MissionTables t;
  const int runs = r.settings.runs, changes = static_cast<int>(r.settings.weights.size()) - 1;
  t.total_always_failures.assign(runs, 0);
  t.total_always_episodes.assign(runs, 0);
  t.total_reflective_failures.assign(runs, 0);
  t.total_reflective_episodes.assign(runs, 0);
  for (int c = 0; c < changes; ++c) {
    t.changes.push_back(TabulateMissionChange(r, c));
    const MissionChangeRow& row = t.changes.back();
    for (int run = 0; run < runs; ++run) {
      t.total_always_failures[run] += row.always_failures[run];
      t.total_always_episodes[run] += row.always_episodes[run];
      t.total_reflective_failures[run] += row.reflective_failures[run];
      t.total_reflective_episodes[run] += row.reflective_episodes[run];
    }
    AddCosts(t.total_reflective_cost, row.reflective_cost);
    AddCosts(t.total_always_cost, row.always_cost);
  }
  t.retest = TabulateRetest(r);
  return t;
}

namespace {

// One bar group of costs.png: a strategy's mean costs at one change.
std::string CostBars(double x, const std::vector<learning::MissionCost>& runs) {
  auto mean = [&](CostField f) { return Stat(CostPerRun(runs, f)).mean; };
  const double episodes = mean(CostField::kEpisodes), monitoring = mean(CostField::kMonitoringFlights);
  const double learn_fail = mean(CostField::kLearningFailures), monitor_fail = mean(CostField::kMonitoringFailures);
  const double deployed = SumRuns(CostPerRun(runs, CostField::kDeployedFailures));
  // x, stacked flights (episodes, + monitoring, + deployed), stacked failures
  // (learning, + monitoring, + deployed), runs whose deployed policy crashed.
  std::ostringstream row;
  row << FormatDouble(x) << " " << FormatDouble(episodes) << " " << FormatDouble(episodes + monitoring) << " "
      << FormatDouble(mean(CostField::kFlights)) << " " << FormatDouble(learn_fail) << " "
      << FormatDouble(learn_fail + monitor_fail) << " " << FormatDouble(mean(CostField::kFailures)) << " "
      << FormatDouble(deployed) << "\n";
  return row.str();
}

std::string CostsPlotScript(const MissionTables& t, const std::filesystem::path& png) {
  std::string always, reflective, tics;
  int runs = 0;
  for (std::size_t c = 0; c < t.changes.size(); ++c) {
    const MissionChangeRow& row = t.changes[c];
    const std::string name = FormatFixed(row.from_kg, 2) + "-" + FormatFixed(row.to_kg, 2);
    always += CostBars(3.0 * c, row.always_cost);
    reflective += CostBars(3.0 * c + 1.0, row.reflective_cost);
    tics += (tics.empty() ? "" : ", ") + GnuplotString(name) + " " + FormatDouble(3.0 * c + 0.5);
    runs = static_cast<int>(row.reflective_cost.size());
  }
  std::ostringstream gp;
  gp << "set terminal pngcairo size 1500,480 noenhanced\nset output " << GnuplotPath(png) << "\n"
     << "$a << EOD\n" << always << "EOD\n$r << EOD\n" << reflective << "EOD\n"
     << "set multiplot layout 1,3\nset style fill solid 0.85 border -1\nset boxwidth 0.9\nset grid y\n"
     << "set key top left\nset xtics (" << tics << ")\nset xrange [-1:" << 3 * static_cast<int>(t.changes.size()) - 1 << "]\n"
     << "set yrange [0:*]\nset xlabel 'change (kg); left bar always RL, right bar self-reflective'\n"
     << "set title 'flights per change (mean over runs)'\n"
     << "plot $a u 1:4 w boxes lc rgb '#2ca02c' t 'deployed flight', $a u 1:3 w boxes lc rgb '#ff7f0e' t 'monitoring', "
        "$a u 1:2 w boxes lc rgb '#1f77b4' t 'learning episodes', $r u 1:4 w boxes lc rgb '#2ca02c' notitle, "
        "$r u 1:3 w boxes lc rgb '#ff7f0e' notitle, $r u 1:2 w boxes lc rgb '#1f77b4' notitle\n"
     << "set title 'failures per change (mean over runs)'\n"
     << "plot $a u 1:7 w boxes lc rgb '#d62728' t 'deployed policy crashed', $a u 1:6 w boxes lc rgb '#ff7f0e' "
        "t 'monitoring', $a u 1:5 w boxes lc rgb '#1f77b4' t 'learning', $r u 1:7 w boxes lc rgb '#d62728' notitle, "
        "$r u 1:6 w boxes lc rgb '#ff7f0e' notitle, $r u 1:5 w boxes lc rgb '#1f77b4' notitle\n"
     << "set title 'deployed policy crashed after the change (runs of " << runs << ")'\nset key top right\n"
     << "set yrange [0:" << FormatDouble(1.3 * std::max(runs, 1)) << "]\n"
     << "plot $a u 1:8 w boxes lc rgb '#7f7f7f' t 'always RL', $r u 1:8 w boxes lc rgb '#d62728' t 'self-reflective', "
        "$a u 1:8:8 w labels offset 0,0.7 notitle, $r u 1:8:8 w labels offset 0,0.7 notitle\nunset multiplot\n";
  return gp.str();
}

std::vector<std::string> CostRow(const std::string& from, const std::string& to, std::vector<std::string> head,
                                 const std::vector<learning::MissionCost>& always,
                                 const std::vector<learning::MissionCost>& reflective) {
  std::vector<std::string> row = {from, to};
  row.insert(row.end(), head.begin(), head.end());
  for (const std::vector<learning::MissionCost>* runs : {&always, &reflective}) {
    const std::vector<std::string> cells = CostCsvCells(*runs);
    row.insert(row.end(), cells.begin(), cells.end());
  }
  return row;
}

}  // namespace

PlotOutcome WriteCosts(const MissionTables& t, const std::filesystem::path& out) {
  std::vector<std::string> header = {"from_kg", "to_kg", "alpha_mean", "new_runs", "always_failures_mean",
                                     "always_failures_sd", "always_episodes_mean", "always_episodes_sd",
                                     "reflective_failures_mean", "reflective_failures_sd", "reflective_episodes_mean",
                                     "reflective_episodes_sd", "reflective_tc_mean", "always_tc_mean",
                                     "reflective_finished", "reflective_deployed_failures", "always_deployed_failures",
                                     "performance_before_mean", "performance_after_mean", "always_performance_mean"};
  // Every flight (issue 23, item 3): the columns above keep their places.
  for (const char* prefix : {"always", "reflective"}) {
    const std::vector<std::string> h = CostCsvHeader(std::string(prefix) + "_all");
    header.insert(header.end(), h.begin(), h.end());
  }
  CsvTable costs(header);
  for (const MissionChangeRow& c : t.changes) {
    costs.AddRow(CostRow(FormatDouble(c.from_kg), FormatDouble(c.to_kg),
                         {FormatDouble(Stat(c.alpha).mean), std::to_string(c.new_runs),
                          FormatDouble(Stat(c.always_failures).mean), FormatDouble(Stat(c.always_failures).sd),
                          FormatDouble(Stat(c.always_episodes).mean), FormatDouble(Stat(c.always_episodes).sd),
                          FormatDouble(Stat(c.reflective_failures).mean), FormatDouble(Stat(c.reflective_failures).sd),
                          FormatDouble(Stat(c.reflective_episodes).mean), FormatDouble(Stat(c.reflective_episodes).sd),
                          FormatDouble(Stat(c.reflective_tc).mean), FormatDouble(Stat(c.always_tc).mean),
                          std::to_string(c.finished), std::to_string(c.reflective_deployed_failures),
                          std::to_string(c.always_deployed_failures), FormatDouble(Stat(c.performance_before).mean),
                          FormatDouble(Stat(c.performance_after).mean), FormatDouble(Stat(c.always_performance).mean)},
                         c.always_cost, c.reflective_cost));
  }
  if (!t.changes.empty()) {
    // The mission's totals: the seed's columns summed per run, then every flight.
    int refl_deployed = 0, always_deployed = 0, finished = 0;
    for (const MissionChangeRow& c : t.changes) {
      refl_deployed += c.reflective_deployed_failures;
      always_deployed += c.always_deployed_failures;
      finished += c.finished;
    }
    std::vector<std::string> head = {"", "",
                                     FormatDouble(Stat(t.total_always_failures).mean),
                                     FormatDouble(Stat(t.total_always_failures).sd),
                                     FormatDouble(Stat(t.total_always_episodes).mean),
                                     FormatDouble(Stat(t.total_always_episodes).sd),
                                     FormatDouble(Stat(t.total_reflective_failures).mean),
                                     FormatDouble(Stat(t.total_reflective_failures).sd),
                                     FormatDouble(Stat(t.total_reflective_episodes).mean),
                                     FormatDouble(Stat(t.total_reflective_episodes).sd), "", "",
                                     std::to_string(finished), std::to_string(refl_deployed),
                                     std::to_string(always_deployed), "", "", ""};
    costs.AddRow(CostRow("total", "total", head, t.total_always_cost, t.total_reflective_cost));
  }
  costs.Write(out / "costs.csv");
  return DrawPlot(CostsPlotScript(t, out / "costs.png"), out / "costs.png");
}

PlotOutcome WriteLink1(const ReflectStudyResult& r, const std::filesystem::path& out) {
  const ReflectStudySettings& s = r.settings;
  CsvTable link({"weight_kg", "t_s", "eta1_deg", "z_m", "level_kg"});
  std::ostringstream lines;
  for (std::size_t w = 0; w < r.mission_series.size(); ++w) {
    const FlightSeries& f = r.mission_series[w];
    for (std::size_t k = 0; k < f.t.size(); ++k) {
      link.AddRow(std::vector<double>{s.weights[w], f.t[k], f.eta1[k] / kDeg, f.z[k], f.level[k]});
      lines << FormatDouble(f.t[k]) << " " << FormatDouble(f.eta1[k] / kDeg) << "\n";
    }
    lines << "\n\n";
  }
  link.Write(out / "link1.csv");
  CsvTable perf({"weight_kg", "performance_run0", "reflected_run0"});
  std::ostringstream points;
  for (std::size_t w = 0; w < s.weights.size(); ++w) {
    // The designed policy at the first payload, then each reflection's deployed one.
    const double p = w == 0 ? r.mission_start[0].outcome.performance
                            : r.mission_reflective[0][w - 1].report.deployed.outcome.performance;
    const bool reflected = w > 0 && r.mission_reflective[0][w - 1].report.new_situation;
    perf.AddRow({FormatDouble(s.weights[w]), FormatDouble(p), reflected ? "1" : "0"});
    points << FormatDouble(s.weights[w]) << " " << FormatDouble(p) << "\n";
  }
  perf.Write(out / "performance.csv");
  return DrawPlot(Link1PlotScript(r, lines.str(), points.str(), out / "link1.png"), out / "link1.png");
}

void WriteRetest(const MissionTables& t, const std::filesystem::path& out) {
  if (t.retest.empty()) return;
  CsvTable rt({"weight_kg", "alpha_mean", "alpha_sd", "new_runs"});
  for (const RetestRow& row : t.retest) {
    rt.AddRow({FormatDouble(row.weight_kg), FormatDouble(Stat(row.alpha).mean), FormatDouble(Stat(row.alpha).sd),
               std::to_string(row.new_runs)});
  }
  rt.Write(out / "retest.csv");
}

std::vector<learning::MissionCost> MaxPayloadCosts(const ReflectStudyResult& r) {
  std::vector<learning::MissionCost> out;
  for (const std::vector<ReflectCase>& run : r.max_payload_search) {
    learning::MissionCost sum;
    for (const ReflectCase& c : run) sum += learning::CostOf(c.report);
    out.push_back(sum);
  }
  return out;
}

double DeployedTc(const learning::ReflectionReport& r) { return r.new_situation ? r.tc : r.tc_before; }

RetuneVerdict JudgeRetune(const std::vector<RetuneTimeline>& lines, double margin) {
  RetuneVerdict verdict{margin, true, 0};
  for (std::size_t c = 0; c < lines[0].changes.size(); ++c) {
    const learning::TaskExecution& x = lines[0].changes[c].report.deployed;
    const learning::TaskExecution& y = lines[1].changes[c].report.deployed;
    // The margin is judged where always re-tuning's gains fly the task; a
    // failed self-reflective flight there is outside it.
    if (!y.outcome.crashed) {
      verdict.within = verdict.within && !x.outcome.crashed && Flown(x) >= (1.0 - margin) * Flown(y);
    } else {
      ++verdict.both_failed;
    }
  }
  return verdict;
}

void WriteRetuneCsv(const std::vector<RetuneTimeline>& lines, const std::filesystem::path& out) {
  CsvTable csv({"from_kg", "to_kg", "alpha", "new", "reflective_tunings", "reflective_simulations", "reflective_tc",
                "reflective_performance", "reflective_status", "always_tunings", "always_simulations", "always_tc",
                "always_performance", "never_tc", "never_performance", "reflective_failures",
                "reflective_deployed_failed", "always_failures", "always_deployed_failed", "never_deployed_failed"});
  for (std::size_t c = 0; c < lines[0].changes.size(); ++c) {
    const RetuneChange& x = lines[0].changes[c];
    const RetuneChange& y = lines[1].changes[c];
    const RetuneChange& z = lines[2].changes[c];
    csv.AddRow({FormatDouble(x.from_kg), FormatDouble(x.to_kg), FormatDouble(x.report.alpha),
                x.report.new_situation ? "1" : "0", std::to_string(x.report.episodes), std::to_string(x.simulations),
                FormatDouble(DeployedTc(x.report)), FormatDouble(Flown(x.report.deployed)),
                std::string(learning::ReflectionStatusName(x.report.status)), std::to_string(y.report.episodes),
                std::to_string(y.simulations), FormatDouble(y.report.tc), FormatDouble(Flown(y.report.deployed)),
                FormatDouble(z.report.tc), FormatDouble(Flown(z.report.deployed)),
                std::to_string(learning::CostOf(x.report).failures()), x.report.deployed.outcome.crashed ? "1" : "0",
                std::to_string(learning::CostOf(y.report).failures()), y.report.deployed.outcome.crashed ? "1" : "0",
                z.report.deployed.outcome.crashed ? "1" : "0"});
  }
  csv.Write(out / "retune.csv");
}

void WriteReflectResults(const nlohmann::json& settings, const ReflectStudyResult& r, const ReflectStudies& studies,
                         const std::vector<RetuneTimeline>& timelines, const std::optional<RetuneVerdict>& retune,
                         const std::filesystem::path& out) {
  nlohmann::json json;
  json["settings"] = settings;
  if (!r.pretrain_episodes.empty()) {
    json["greedy_executions"] = {{"flown", r.greedy_flights}, {"reused", r.greedy_reuses}};
    json["pretrain"] = {{"episodes", r.pretrain_episodes}, {"converged", r.pretrain_converged}};
  }
  if (studies.independent) json["independent"] = IndependentJson(r);
  if (studies.mission) json["mission"] = MissionJson(r);
  if (studies.max_payload) json["max_payload"] = MaxPayloadJson(r);
  if (retune) json["retune"] = RetuneJson(timelines, *retune);
  WriteJsonFile(out / "results.json", json);
}

}  // namespace sera::toolbox
