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
#include <iomanip>
#include <iostream>
#include <memory>
#include <numbers>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sera/learning/statistics.h"
#include "sera/toolbox/cli/cli_checks.h"
#include "sera/toolbox/io/csv_table.h"
#include "sera/toolbox/io/gnuplot.h"
#include "sera/toolbox/io/progress.h"
#include "sera/toolbox/jobs/reflect_retune.h"
#include "sera/toolbox/jobs/reflect_study.h"
#include "sera/toolbox/io/run_folder.h"
#include "sera/toolbox/io/solver_json.h"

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
  int decision_period = 5;
  std::string de_reading = "progress";
  std::string normalisation = "relative";
  std::vector<double> a = {1, 1, 1, 1};
  double phi_e_deg = 60, theta_e_deg = 60, dcq_e = 0.15, dcq_e_strict = 0.05, de_e = 0.01;
  double alpha_th = 0.5, alpha_th_aggressive = 0.3, b = 2.0;
  double c1 = 80, c2 = 20, tc_th = 0.7, tc_th_max = 0.95, ts_ref = 10.0;
  std::string tc_time = "one-sided";
  std::vector<double> beta = {10000, 800, 50};
  double floor_tolerance = 0.01;
  double settle_band = 0.02;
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
  int retune_population = 16, retune_generations = 2, retune_design = 3, retune_always = 2;
  long long retune_episode_max_init = 2;
  std::vector<double> retune_timeline = {0.1, 0.15, 0.2, 0.25, 0.3, 0.1};
  double retune_margin = 0.2;
  double retune_dcq_e = 0.01;
  std::optional<double> retune_alpha_th;  // unset: the critical-CoG threshold
};

ReflectStudySettings SettingsFrom(const ReflectArgs& a) {
  ReflectStudySettings s;
  s.task.gains = a.gains;
  s.task.duration_s = a.duration;
  s.task.decision_period_samples = a.decision_period;
  s.task.levels = a.levels;
  s.task.position_band_m = a.settle_band;
  s.task.end_effector_change =
      a.de_reading == "body" ? EndEffectorChange::kBodyTravel : EndEffectorChange::kProgress;
  if (a.beta.size() != 3) throw std::invalid_argument("--beta: expected 3 values (beta1 beta2 beta3)");
  s.task.reward.beta1 = a.beta[0];
  s.task.reward.beta2 = a.beta[1];
  s.task.reward.beta3 = a.beta[2];
  s.task.reward.floor_tolerance_m = a.floor_tolerance;
  s.task.avi.gamma = a.gamma;
  s.task.avi.epsilon = a.epsilon;
  s.task.avi.ridge = a.ridge;
  s.task.avi.replay_capacity = a.replay;
  s.task.avi.fits_per_episode = a.fits;
  s.task.avi.convergence_tolerance = a.converge_tol;
  s.task.avi.convergence_window = a.converge_window;
  learning::NecessityDegreeParameters& n = s.reflection.necessity;
  if (a.a.size() != 4) throw std::invalid_argument("--a: expected 4 weights (a1 a2 a3 a4)");
  for (int i = 0; i < 4; ++i) n.a[i] = a.a[i];
  n.phi_e_rad = a.phi_e_deg * kDeg;
  n.theta_e_rad = a.theta_e_deg * kDeg;
  n.cog_change_e_m = a.dcq_e;
  n.end_effector_change_e_m = a.de_e;
  n.alpha_threshold = a.alpha_th;
  n.normalisation = learning::ParseNecessityNormalisation(a.normalisation, "--normalisation");
  learning::TerminationParameters& t = s.reflection.termination;
  t.c1 = a.c1;
  t.c2 = a.c2;
  t.tc_threshold = a.tc_th;
  t.tc_threshold_max = a.tc_th_max;
  t.settling_time_ref_s = a.ts_ref;
  t.time_form = learning::ParseTimePenaltyForm(a.tc_time, "--tc-time");
  s.reflection.b = a.b;
  s.reflection.episode_max_init = a.episode_max_init;
  s.reflection.tc_check_every = a.tc_check_every;
  s.reflection.relearn_fresh = a.relearn == "fresh";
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
  return s;
}

learning::MeanSd Stat(const std::vector<double>& v) { return learning::Summarize(v); }

// JSON has no infinity: a crashed execution's TC is written as null.
nlohmann::json Number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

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

std::string Fixed(double v, int digits) {
  if (!std::isfinite(v)) return "failed";
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << v;
  return s.str();
}

std::string MeanSdText(const std::vector<double>& v, int digits) {
  const learning::MeanSd s = Stat(v);
  if (!std::isfinite(s.mean)) {
    // TC is infinite for a greedy flight with a failure: say how many runs failed.
    int failed = 0;
    for (double x : v) failed += !std::isfinite(x);
    return "failed in " + std::to_string(failed) + "/" + std::to_string(v.size());
  }
  return v.size() > 1 ? Fixed(s.mean, digits) + " ± " + Fixed(s.sd, digits) : Fixed(s.mean, digits);
}

void Draw(const std::string& script, const std::filesystem::path& png) {
  std::string why;
  if (RunGnuplot(script, png, &why)) {
    std::cout << "wrote " << png.string() << "\n";
  } else {
    std::cout << "note: " << png.filename().string() << " not drawn: " << why << "\n";
  }
}

// Count of a status among cases.
int CountStatus(const std::vector<const ReflectCase*>& cases, learning::ReflectionStatus s) {
  int n = 0;
  for (const ReflectCase* c : cases) n += c->report.status == s;
  return n;
}

void WriteIndependent(const ReflectStudyResult& r, const std::filesystem::path& out, nlohmann::json& json) {
  const ReflectStudySettings& s = r.settings;
  const int runs = s.runs, nw = static_cast<int>(s.weights.size());
  const double th = s.reflection.necessity.alpha_threshold, th2 = s.aggressive_alpha_threshold;
  const long long init = s.ScaledEpisodeMaxInit();
  CsvTable alpha({"weight_kg", "alpha_loose_mean", "alpha_loose_sd", "alpha_strict_mean", "alpha_strict_sd",
                  "episode_max_loose_th", "episode_max_loose_th2", "episode_max_strict_th",
                  "episode_max_strict_th2", "performance_mean", "failed_runs"});
  std::cout << "\nFigure 2.3/2.4: alpha against the " << s.designed_payload_kg << " kg policy (dCQ_e "
            << s.reflection.necessity.cog_change_e_m << " | " << s.strict_cog_change_e_m
            << "), episode_max (alpha_th " << th << " | " << th2 << ")\n";
  std::cout << "  weight  alpha(loose)     alpha(strict)    emax l/" << th << "  l/" << th2 << "  s/" << th
            << "  s/" << th2 << "  perf\n";
  std::string blocks;
  for (int w = 0; w < nw; ++w) {
    std::vector<double> loose, strict, perf;
    double failed = 0;
    for (int run = 0; run < runs; ++run) {
      const learning::TaskExecution& e = r.monitor[run][w];
      loose.push_back(AlphaWith(s, e.reading, s.reflection.necessity.cog_change_e_m));
      strict.push_back(AlphaWith(s, e.reading, s.strict_cog_change_e_m));
      perf.push_back(e.outcome.performance);
      failed += e.outcome.crashed;
    }
    const double lm = Stat(loose).mean, sm = Stat(strict).mean;
    // (2.6) at the mean α of the runs.
    const long long e1 = learning::MaxEpisodes(lm, init, s.reflection.b, th);
    const long long e2 = learning::MaxEpisodes(lm, init, s.reflection.b, th2);
    const long long e3 = learning::MaxEpisodes(sm, init, s.reflection.b, th);
    const long long e4 = learning::MaxEpisodes(sm, init, s.reflection.b, th2);
    alpha.AddRow({FormatDouble(s.weights[w]), FormatDouble(lm), FormatDouble(Stat(loose).sd), FormatDouble(sm),
                  FormatDouble(Stat(strict).sd), std::to_string(e1), std::to_string(e2), std::to_string(e3),
                  std::to_string(e4), FormatDouble(Stat(perf).mean), FormatDouble(failed)});
    // A monitored flight with a failure (tilt, floor, divergence) is named, not scored.
    const std::string failures =
        failed > 0 ? "  (flight failed in " + std::to_string(static_cast<int>(failed)) + "/" + std::to_string(runs) + ")" : "";
    std::printf("  %5.2f   %-15s  %-15s  %6lld %6lld %6lld %6lld  %.4f%s\n", s.weights[w],
                MeanSdText(loose, 3).c_str(), MeanSdText(strict, 3).c_str(), e1, e2, e3, e4, Stat(perf).mean,
                failures.c_str());
    blocks += FormatDouble(s.weights[w]) + " " + FormatDouble(lm) + " " + FormatDouble(sm) + " " +
              std::to_string(e1) + " " + std::to_string(e2) + " " + std::to_string(e3) + " " +
              std::to_string(e4) + "\n";
  }
  alpha.Write(out / "alpha.csv");
  std::cout << "wrote " << (out / "alpha.csv").string() << "\n";
  std::ostringstream gp;
  gp << "set terminal pngcairo size 1100,450 noenhanced\nset output " << GnuplotPath(out / "alpha.png") << "\n"
     << "$d << EOD\n" << blocks << "EOD\nset multiplot layout 1,2\n"
     << "set title 'necessity degree (Fig. 2.3)'\nset xlabel 'payload (kg)'\nset ylabel 'alpha'\n"
     << "set yrange [0:1.05]\nset key bottom right\nset grid\n"
     << "plot $d u 1:2 w lp pt 7 t 'dCQ_e loose', $d u 1:3 w lp pt 5 t 'dCQ_e strict', "
     << th << " w l dt 2 t 'alpha_th', " << th2 << " w l dt 3 t 'alpha_th aggressive'\n"
     << "set title 'maximum episodes (Fig. 2.4)'\nset ylabel 'episode_max'\nset autoscale y\n"
     << "plot $d u 1:4 w lp t 'loose, th', $d u 1:5 w lp t 'loose, th2', $d u 1:6 w lp t 'strict, th', "
        "$d u 1:7 w lp t 'strict, th2'\nunset multiplot\n";
  Draw(gp.str(), out / "alpha.png");

  // Table 2.3.
  CsvTable term({"c1", "c2", "tc_th", "weight_kg", "alpha_mean", "new_runs", "episode_max_mean", "episodes_mean",
                 "episodes_sd", "failures_mean", "tc_mean", "tc_sd", "finished", "stable", "unstable", "not_new"});
  std::cout << "\nTable 2.3: reflections from the " << s.designed_payload_kg << " kg policy\n"
            << "  c1,c2   TC_th  weight  alpha   emax    episodes        failures   TC              status (fin/stab/unst/not-new)\n";
  const std::vector<TerminationVariant> variants = Table23Variants();
  nlohmann::json table = nlohmann::json::array();
  for (std::size_t v = 0; v < variants.size(); ++v) {
    for (int w = 0; w < nw; ++w) {
      std::vector<const ReflectCase*> cases;
      std::vector<double> al, emax, ep, fl, tc;
      int newer = 0;
      for (int run = 0; run < runs; ++run) {
        const ReflectCase& c = r.table23[v][run][w];
        cases.push_back(&c);
        al.push_back(c.report.alpha);
        emax.push_back(static_cast<double>(c.report.episode_max));
        ep.push_back(static_cast<double>(c.report.episodes));
        fl.push_back(static_cast<double>(c.report.failures));
        tc.push_back(c.report.tc);
        newer += c.report.new_situation;
        table.push_back(CaseJson(c));
        table.back()["c1"] = variants[v].c1;
        table.back()["c2"] = variants[v].c2;
        table.back()["tc_th"] = variants[v].tc_threshold;
      }
      using learning::ReflectionStatus;
      const int fin = CountStatus(cases, ReflectionStatus::kFinished),
                stab = CountStatus(cases, ReflectionStatus::kStable),
                unst = CountStatus(cases, ReflectionStatus::kUnstable),
                notnew = CountStatus(cases, ReflectionStatus::kNotNew);
      term.AddRow({FormatDouble(variants[v].c1), FormatDouble(variants[v].c2), FormatDouble(variants[v].tc_threshold),
                   FormatDouble(s.weights[w]), FormatDouble(Stat(al).mean), std::to_string(newer),
                   FormatDouble(Stat(emax).mean), FormatDouble(Stat(ep).mean), FormatDouble(Stat(ep).sd),
                   FormatDouble(Stat(fl).mean), FormatDouble(Stat(tc).mean), FormatDouble(Stat(tc).sd),
                   std::to_string(fin), std::to_string(stab), std::to_string(unst), std::to_string(notnew)});
      std::printf("  %2.0f,%2.0f   %.2f   %5.2f   %.3f  %6.0f  %-14s  %-9s  %-14s  %d/%d/%d/%d\n", variants[v].c1,
                  variants[v].c2, variants[v].tc_threshold, s.weights[w], Stat(al).mean, Stat(emax).mean,
                  MeanSdText(ep, 1).c_str(), MeanSdText(fl, 1).c_str(), MeanSdText(tc, 3).c_str(), fin, stab, unst,
                  notnew);
    }
  }
  term.Write(out / "termination.csv");
  std::cout << "wrote " << (out / "termination.csv").string() << "\n";
  nlohmann::json monitor = nlohmann::json::array();
  for (int run = 0; run < runs; ++run) {
    for (int w = 0; w < nw; ++w) {
      nlohmann::json m = ExecutionJson(r.monitor[run][w]);
      m["run"] = run;
      m["weight_kg"] = s.weights[w];
      m["alpha_loose"] = AlphaWith(s, r.monitor[run][w].reading, s.reflection.necessity.cog_change_e_m);
      m["alpha_strict"] = AlphaWith(s, r.monitor[run][w].reading, s.strict_cog_change_e_m);
      monitor.push_back(m);
    }
  }
  json["independent"] = {{"monitor", monitor}, {"table_2_3", table}};
}

void WriteMission(const ReflectStudyResult& r, const std::filesystem::path& out, nlohmann::json& json) {
  const ReflectStudySettings& s = r.settings;
  const int runs = s.runs, changes = static_cast<int>(s.weights.size()) - 1;
  CsvTable costs({"from_kg", "to_kg", "alpha_mean", "new_runs", "always_failures_mean", "always_failures_sd",
                  "always_episodes_mean", "always_episodes_sd", "reflective_failures_mean",
                  "reflective_failures_sd", "reflective_episodes_mean", "reflective_episodes_sd",
                  "reflective_tc_mean", "always_tc_mean", "reflective_finished", "performance_before_mean",
                  "performance_after_mean", "always_performance_mean"});
  std::cout << "\nTable 2.4: the mission, self-reflective against always re-learning\n"
            << "  change       alpha   always: failures  episodes      reflective: failures  episodes     TC(refl)  perf before->after\n";
  nlohmann::json rows = nlohmann::json::array();
  std::vector<double> tot_af(runs, 0), tot_ae(runs, 0), tot_rf(runs, 0), tot_re(runs, 0);
  std::string bars;
  for (int c = 0; c < changes; ++c) {
    std::vector<double> al, af, ae, rf, re, rtc, atc, pb, pa, ap;
    int newer = 0, fin = 0;
    for (int run = 0; run < runs; ++run) {
      const ReflectCase& x = r.mission_reflective[run][c];
      const ReflectCase& y = r.mission_always[run][c];
      al.push_back(x.report.alpha);
      newer += x.report.new_situation;
      fin += x.report.status == learning::ReflectionStatus::kFinished ||
             x.report.status == learning::ReflectionStatus::kNotNew;
      af.push_back(static_cast<double>(y.report.failures));
      ae.push_back(static_cast<double>(y.report.episodes));
      rf.push_back(static_cast<double>(x.report.failures));
      re.push_back(static_cast<double>(x.report.episodes));
      rtc.push_back(x.report.tc);
      atc.push_back(y.report.tc);
      pb.push_back(x.report.monitored.outcome.performance);
      pa.push_back(x.report.deployed.outcome.performance);
      ap.push_back(y.report.deployed.outcome.performance);
      tot_af[run] += af.back();
      tot_ae[run] += ae.back();
      tot_rf[run] += rf.back();
      tot_re[run] += re.back();
      nlohmann::json row = {{"reflective", CaseJson(x)}, {"always", CaseJson(y)}};
      rows.push_back(row);
    }
    costs.AddRow({FormatDouble(s.weights[c]), FormatDouble(s.weights[c + 1]), FormatDouble(Stat(al).mean),
                  std::to_string(newer), FormatDouble(Stat(af).mean), FormatDouble(Stat(af).sd),
                  FormatDouble(Stat(ae).mean), FormatDouble(Stat(ae).sd), FormatDouble(Stat(rf).mean),
                  FormatDouble(Stat(rf).sd), FormatDouble(Stat(re).mean), FormatDouble(Stat(re).sd),
                  FormatDouble(Stat(rtc).mean), FormatDouble(Stat(atc).mean), std::to_string(fin),
                  FormatDouble(Stat(pb).mean), FormatDouble(Stat(pa).mean), FormatDouble(Stat(ap).mean)});
    std::printf("  %.2f->%.2f   %.3f           %-14s %-14s              %-12s %-12s  %-8s  %.4f -> %.4f\n",
                s.weights[c], s.weights[c + 1], Stat(al).mean, MeanSdText(af, 1).c_str(), MeanSdText(ae, 1).c_str(),
                MeanSdText(rf, 1).c_str(), MeanSdText(re, 1).c_str(), MeanSdText(rtc, 3).c_str(), Stat(pb).mean,
                Stat(pa).mean);
    bars += "\"" + Fixed(s.weights[c], 2) + "-" + Fixed(s.weights[c + 1], 2) + "\" " + FormatDouble(Stat(ae).mean) +
            " " + FormatDouble(Stat(re).mean) + " " + FormatDouble(Stat(af).mean) + " " +
            FormatDouble(Stat(rf).mean) + "\n";
  }
  std::printf("  total                       %-14s %-14s              %-12s %-12s\n", MeanSdText(tot_af, 1).c_str(),
              MeanSdText(tot_ae, 1).c_str(), MeanSdText(tot_rf, 1).c_str(), MeanSdText(tot_re, 1).c_str());
  costs.Write(out / "costs.csv");
  std::cout << "wrote " << (out / "costs.csv").string() << "\n";
  std::ostringstream gp;
  gp << "set terminal pngcairo size 1100,450 noenhanced\nset output " << GnuplotPath(out / "costs.png") << "\n"
     << "$d << EOD\n" << bars << "EOD\nset multiplot layout 1,2\nset style data histograms\n"
     << "set style fill solid 0.8\nset grid y\nset key below horizontal\n"
     << "set title 'learning episodes per change (Table 2.4)'\n"
     << "plot $d u 2:xtic(1) t 'always RL', '' u 3 t 'self-reflective'\n"
     << "set title 'failures per change (Table 2.4)'\n"
     << "plot $d u 4:xtic(1) t 'always RL', '' u 5 t 'self-reflective'\nunset multiplot\n";
  Draw(gp.str(), out / "costs.png");

  // Figures 2.5-2.6 from run 0.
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
  std::cout << "wrote " << (out / "link1.csv").string() << "\n";
  CsvTable perf({"weight_kg", "performance_run0", "reflected_run0"});
  std::ostringstream pts;
  for (std::size_t w = 0; w < s.weights.size(); ++w) {
    double p = 0;
    bool reflected = false;
    if (w == 0) {
      p = r.mission_start[0].outcome.performance;
    } else {
      p = r.mission_reflective[0][w - 1].report.deployed.outcome.performance;
      reflected = r.mission_reflective[0][w - 1].report.new_situation;
    }
    perf.AddRow({FormatDouble(s.weights[w]), FormatDouble(p), reflected ? "1" : "0"});
    pts << FormatDouble(s.weights[w]) << " " << FormatDouble(p) << "\n";
  }
  perf.Write(out / "performance.csv");
  std::string names;
  for (std::size_t w = 0; w < s.weights.size(); ++w) names += (w ? " " : "") + Fixed(s.weights[w], 2);
  std::ostringstream gl;
  gl << "set terminal pngcairo size 1100,450 noenhanced\nset output " << GnuplotPath(out / "link1.png") << "\n"
     << "$l << EOD\n" << lines.str() << "EOD\n$p << EOD\n" << pts.str() << "EOD\nset multiplot layout 1,2\n"
     << "set title 'link 1 in the mission, run 0 (Fig. 2.5)'\nset xlabel 't (s)'\nset ylabel 'eta_1 (deg)'\nset grid\n"
     << "names = " << GnuplotString(names) << "\n"
     << "plot for [i=0:" << r.mission_series.size() - 1 << "] $l index i u 1:2 w l t word(names, i + 1).' kg'\n"
     << "set title 'task performance 100/sum ITSE, run 0 (Fig. 2.6)'\nset xlabel 'payload (kg)'\n"
     << "set ylabel 'performance'\nset logscale y\nplot $p u 1:2 w lp pt 7 notitle\nunset multiplot\n";
  Draw(gl.str(), out / "link1.png");

  // §2.6.6.
  nlohmann::json retest = nlohmann::json::array();
  if (!r.retest.empty() && !r.retest[0].empty()) {
    CsvTable rt({"weight_kg", "alpha_mean", "alpha_sd", "new_runs"});
    std::cout << "\n§2.6.6: alpha after adapting to " << s.retest_after_kg << " kg\n";
    for (std::size_t w = 0; w < s.weights.size(); ++w) {
      std::vector<double> al;
      int newer = 0;
      for (int run = 0; run < runs; ++run) {
        if (r.retest[run].size() <= w) continue;
        const double a = learning::NecessityDegree(r.retest[run][w].reading, s.reflection.necessity);
        al.push_back(a);
        newer += learning::IsNewSituation(a, s.reflection.necessity.alpha_threshold);
        nlohmann::json e = ExecutionJson(r.retest[run][w]);
        e["run"] = run;
        e["weight_kg"] = s.weights[w];
        e["alpha"] = a;
        retest.push_back(e);
      }
      rt.AddRow({FormatDouble(s.weights[w]), FormatDouble(Stat(al).mean), FormatDouble(Stat(al).sd),
                 std::to_string(newer)});
      std::printf("  %.2f kg  alpha %s  new in %d of %d runs\n", s.weights[w], MeanSdText(al, 3).c_str(), newer,
                  static_cast<int>(al.size()));
    }
    rt.Write(out / "retest.csv");
  }
  json["mission"] = {{"changes", rows}, {"retest", retest}};
}

void WriteMaxPayload(const ReflectStudyResult& r, nlohmann::json& json) {
  std::vector<double> m;
  nlohmann::json search = nlohmann::json::array();
  for (std::size_t run = 0; run < r.max_payload_kg.size(); ++run) {
    m.push_back(r.max_payload_kg[run]);
    for (const ReflectCase& c : r.max_payload_search[run]) search.push_back(CaseJson(c));
  }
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
  json["max_payload"] = {{"max_payload_kg", m}, {"search", search}};
}

RetuneStudySettings RetuneSettingsFrom(const ReflectStudySettings& s, const ReflectArgs& a) {
  RetuneStudySettings r;
  r.retune.task = s.task;
  r.retune.population = a.retune_population;
  r.retune.generations = a.retune_generations;
  r.reflection = s.reflection;
  r.reflection.episode_max_init = a.retune_episode_max_init;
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
  r.always_tunings = a.retune_always;
  r.seed = a.seed;
  r.threads = a.threads;
  r.Validate();
  if (!(a.retune_margin >= 0.0 && a.retune_margin <= 1.0)) {
    throw std::invalid_argument("--retune-margin: expected [0, 1], got " + std::to_string(a.retune_margin));
  }
  return r;
}

// TC of the deployed gains: the kept gains' own TC when the change was not
// new (the seed reports 0 there, L187; a kept gain set can still fail).
double DeployedTc(const learning::ReflectionReport& r) { return r.new_situation ? r.tc : r.tc_before; }

// What a deployed execution scored: its performance, or that it failed.
std::string PerformanceText(const learning::TaskExecution& e) {
  return e.outcome.crashed ? "failed" : Fixed(e.outcome.performance, 4);
}

void WriteRetune(const std::vector<RetuneTimeline>& lines, double margin, const std::filesystem::path& out,
                 nlohmann::json& json) {
  const RetuneTimeline& refl = lines[0];
  const RetuneTimeline& always = lines[1];
  const RetuneTimeline& never = lines[2];
  std::cout << "\nRe-tuning as the learner (NSGA-II, warm-started from the current front), designed at "
            << Fixed(refl.changes.empty() ? 0.0 : refl.changes[0].from_kg, 2) << " kg in "
            << refl.design_simulations << " simulations; alpha_th " << Fixed(refl.alpha_threshold, 3) << "\n"
            << "  change       alpha   self-reflective: tunings sims  TC      perf    | always: tunings sims  TC      perf    "
               "| never: TC      perf\n";
  CsvTable csv({"from_kg", "to_kg", "alpha", "new", "reflective_tunings", "reflective_simulations", "reflective_tc",
                "reflective_performance", "reflective_status", "always_tunings", "always_simulations", "always_tc",
                "always_performance", "never_tc", "never_performance"});
  nlohmann::json rows = nlohmann::json::array();
  bool within = true;
  int both_failed = 0;
  for (std::size_t c = 0; c < refl.changes.size(); ++c) {
    const RetuneChange& x = refl.changes[c];
    const RetuneChange& y = always.changes[c];
    const RetuneChange& z = never.changes[c];
    std::printf("  %.2f->%.2f   %.3f   %-3s %7lld %5lld  %-7s %-7s | %7lld %5lld  %-7s %-7s | %-7s %s\n", x.from_kg,
                x.to_kg, x.report.alpha, x.report.new_situation ? "new" : "", x.report.episodes, x.simulations,
                Fixed(DeployedTc(x.report), 3).c_str(), PerformanceText(x.report.deployed).c_str(), y.report.episodes,
                y.simulations, Fixed(y.report.tc, 3).c_str(), PerformanceText(y.report.deployed).c_str(),
                Fixed(z.report.tc, 3).c_str(), PerformanceText(z.report.deployed).c_str());
    const double px = x.report.deployed.outcome.crashed ? 0.0 : x.report.deployed.outcome.performance;
    const double py = y.report.deployed.outcome.crashed ? 0.0 : y.report.deployed.outcome.performance;
    // The margin is judged where always re-tuning's gains fly the task; a
    // failed self-reflective flight there is outside it.
    if (!y.report.deployed.outcome.crashed) {
      within = within && !x.report.deployed.outcome.crashed && px >= (1.0 - margin) * py;
    } else {
      ++both_failed;
    }
    csv.AddRow({FormatDouble(x.from_kg), FormatDouble(x.to_kg), FormatDouble(x.report.alpha),
                x.report.new_situation ? "1" : "0", std::to_string(x.report.episodes), std::to_string(x.simulations),
                FormatDouble(DeployedTc(x.report)), FormatDouble(px), std::string(learning::ReflectionStatusName(x.report.status)),
                std::to_string(y.report.episodes), std::to_string(y.simulations), FormatDouble(y.report.tc),
                FormatDouble(py), FormatDouble(z.report.tc),
                FormatDouble(z.report.deployed.outcome.crashed ? 0.0 : z.report.deployed.outcome.performance)});
    nlohmann::json row = {{"from_kg", x.from_kg}, {"to_kg", x.to_kg}};
    for (const RetuneTimeline* l : {&refl, &always, &never}) {
      const RetuneChange& ch = l->changes[c];
      row[l->strategy] = {{"alpha", ch.report.alpha},
                          {"new_situation", ch.report.new_situation},
                          {"tunings", ch.report.episodes},
                          {"simulations", ch.simulations},
                          {"tc", Number(ch.report.tc)},
                          {"status", std::string(learning::ReflectionStatusName(ch.report.status))},
                          {"deployed", ExecutionJson(ch.report.deployed)}};
    }
    rows.push_back(row);
  }
  std::printf("  total simulations: self-reflective %lld, always %lld, never %lld (design %lld not included)\n",
              refl.simulations(), always.simulations(), never.simulations(), refl.design_simulations);
  std::printf("  self-reflective performance >= (1 - %.2f) x always's after every change where always's gains "
              "fly the task: %s (%d changes where always's gains fail too)\n",
              margin, within ? "yes" : "no", both_failed);
  csv.Write(out / "retune.csv");
  std::cout << "wrote " << (out / "retune.csv").string() << "\n";
  json["retune"] = {{"changes", rows},
                    {"design_simulations", refl.design_simulations},
                    {"simulations", {{"self-reflective", refl.simulations()},
                                     {"always", always.simulations()},
                                     {"never", never.simulations()}}},
                    {"margin", margin},
                    {"alpha_threshold", refl.alpha_threshold},
                    {"within_margin", within}};
}

nlohmann::json SettingsJson(const ReflectStudySettings& s, const ReflectArgs& a) {
  return {{"study", a.study}, {"gains", s.task.gains}, {"weights", s.weights}, {"levels", s.task.levels},
          {"designed_payload_kg", s.designed_payload_kg}, {"duration_s", s.task.duration_s},
          {"decision_period_samples", s.task.decision_period_samples}, {"de_reading", a.de_reading},
          {"normalisation", a.normalisation}, {"a", a.a}, {"phi_e_deg", a.phi_e_deg},
          {"theta_e_deg", a.theta_e_deg}, {"dcq_e", a.dcq_e}, {"dcq_e_strict", a.dcq_e_strict}, {"de_e", a.de_e},
          {"alpha_th", a.alpha_th}, {"alpha_th_aggressive", a.alpha_th_aggressive}, {"b", a.b}, {"c1", a.c1},
          {"c2", a.c2}, {"tc_th", a.tc_th}, {"tc_th_max", a.tc_th_max}, {"ts_ref", a.ts_ref},
          {"tc_time", a.tc_time}, {"beta", a.beta}, {"floor_tolerance_m", a.floor_tolerance},
          {"settle_band_m", a.settle_band}, {"gamma", a.gamma}, {"epsilon", a.epsilon}, {"ridge", a.ridge},
          {"replay", a.replay}, {"fits", a.fits}, {"converge_tol", a.converge_tol},
          {"converge_window", a.converge_window}, {"episode_max_init", a.episode_max_init},
          {"episode_scale", a.episode_scale}, {"episode_max_init_scaled", s.ScaledEpisodeMaxInit()},
          {"always_cap_scaled", s.ScaledAlwaysRelearnCap()}, {"tc_check_every", a.tc_check_every},
          {"relearn", a.relearn}, {"runs", a.runs}, {"seed", a.seed}};
}

void RunReflect(const ReflectArgs& a) {
  const ReflectStudySettings s = SettingsFrom(a);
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
  nlohmann::json json;
  json["settings"] = SettingsJson(s, a);
  if (!r.pretrain_episodes.empty()) {
    json["greedy_executions"] = {{"flown", r.greedy_flights}, {"reused", r.greedy_reuses}};
    std::cout << "greedy executions (monitors, TC checks): " << r.greedy_flights << " flown, " << r.greedy_reuses
              << " reused (the same levels as the last greedy flight)\n";
    json["pretrain"] = {{"episodes", r.pretrain_episodes}, {"converged", r.pretrain_converged}};
    std::cout << "pre-training at " << s.designed_payload_kg << " kg: "
              << MeanSdText(std::vector<double>(r.pretrain_episodes.begin(), r.pretrain_episodes.end()), 1)
              << " episodes\n";
  }
  if (studies.independent) WriteIndependent(r, out, json);
  if (studies.mission) WriteMission(r, out, json);
  if (studies.max_payload) WriteMaxPayload(r, json);
  if (retune) WriteRetune(retuned, a.retune_margin, out, json);
  WriteJsonFile(out / "results.json", json);
  std::cout << "wrote " << (out / "results.json").string() << "\n";
}

}  // namespace

void AddReflectCommand(CLI::App* learn) {
  auto a = std::make_shared<ReflectArgs>();
  CLI::App* cmd = learn->add_subcommand(
      "reflect", "Self-reflective learning on the payload task (seed ch. 2: Figures 2.3-2.6, Tables 2.3-2.4)");
  cmd->add_option("--study", a->study, "independent|mission|max-payload|retune|all (default all)")
      ->check(CLI::IsMember({"independent", "mission", "max-payload", "retune", "all"}));
  AddOutputOptions(cmd, &a->out_dir, &a->overwrite, "output folder (default runs/reflect-<timestamp>)");
  cmd->add_option("--gains", a->gains, "PID gain set of the execution layer (default set4)");
  cmd->add_option("--weights", a->weights, "payloads (kg), strictly increasing (default 0.1 0.15 0.2 0.25 0.3)")
      ->check(NonEmpty());
  cmd->add_option("--levels", a->levels,
                  "payload feed-forward levels (kg), the MDP's actions, strictly increasing (default 0 0.05 .. 0.4)");
  cmd->add_option("--designed-payload", a->designed, "payload the first policy is learned for (default 0.1 kg)");
  cmd->add_option("--duration", a->duration, "task duration (s, default 15)");
  cmd->add_option("--decision-period", a->decision_period, "control samples per decision epoch (default 5 = 0.1 s)");
  cmd->add_option("--de-reading", a->de_reading,
                  "Delta E of (2.1): progress toward p_er (default) or body (the arm's travel in the body frame)")
      ->check(CLI::IsMember({"progress", "body"}));
  cmd->add_option("--normalisation", a->normalisation, "(2.1): relative (x - x_e)/x_e (default) or raw");
  cmd->add_option("--a", a->a, "importance weights a1..a4 of (2.1) (default 1 1 1 1)");
  cmd->add_option("--phi-e-deg", a->phi_e_deg, "critical roll (deg, default 60)");
  cmd->add_option("--theta-e-deg", a->theta_e_deg, "critical pitch (deg, default 60)");
  cmd->add_option("--dcq-e", a->dcq_e, "critical CoG change (m, default 0.15)");
  cmd->add_option("--dcq-e-strict", a->dcq_e_strict, "the strict critical CoG change of Fig. 2.3 (m, default 0.05)");
  cmd->add_option("--de-e", a->de_e, "least effective end-effector change (m, default 0.01)");
  cmd->add_option("--alpha-th", a->alpha_th, "new-situation threshold (default 0.5)");
  cmd->add_option("--alpha-th-aggressive", a->alpha_th_aggressive, "second threshold of Fig. 2.4 (default 0.3)");
  cmd->add_option("--b", a->b, "b of (2.6) (default 2)");
  cmd->add_option("--c1", a->c1, "accuracy weight of (2.7) (default 80)");
  cmd->add_option("--c2", a->c2, "time weight of (2.7) (default 20)");
  cmd->add_option("--tc-th", a->tc_th, "TC_th (default 0.7)");
  cmd->add_option("--tc-th-max", a->tc_th_max, "TC_th_max (default 0.95)");
  cmd->add_option("--ts-ref", a->ts_ref, "t_sr (s, default 10)");
  cmd->add_option("--tc-time", a->tc_time, "time term of (2.7): one-sided (default), symmetric, relative");
  cmd->add_option("--beta", a->beta, "beta1 beta2 beta3 of the reward (default 10000 800 50)");
  cmd->add_option("--floor-tolerance", a->floor_tolerance, "altitude floor tolerance below 0.3 m (m, default 0.01)");
  cmd->add_option("--settle-band", a->settle_band, "|p - p_r|, |p_e - p_er| band of t_s (m, default 0.02)");
  cmd->add_option("--gamma", a->gamma, "discount per decision epoch (default 0.99)");
  cmd->add_option("--epsilon", a->epsilon, "epsilon-greedy exploration (default 0.1)");
  cmd->add_option("--ridge", a->ridge, "ridge of the least-squares fit (default 1e-6)");
  cmd->add_option("--replay", a->replay, "replay capacity in transitions (default 50000)");
  cmd->add_option("--fits", a->fits, "fitting sweeps per episode (default 1)");
  cmd->add_option("--converge-tol", a->converge_tol, "relative weight change of AVI convergence (default 1e-3)");
  cmd->add_option("--converge-window", a->converge_window, "consecutive episodes below it (default 10)");
  cmd->add_option("--episode-max-init", a->episode_max_init, "episode_max^init of (2.6) (default 10000)");
  cmd->add_option("--always-cap", a->always_cap, "always-RL's episode cap (default 30000)");
  cmd->add_option("--episode-scale", a->episode_scale, "scales every episode budget, (0, 1] (default 1)");
  cmd->add_option("--tc-check-every", a->tc_check_every, "learning episodes between TC checks (default 1)");
  cmd->add_option("--relearn", a->relearn, "warm (default): re-learn from the current policy; fresh: from scratch")
      ->check(CLI::IsMember({"warm", "fresh"}));
  cmd->add_option("--max-payload-step", a->max_payload_step, "step of the max-payload search (kg, default 0.01)");
  cmd->add_option("--max-payload-limit", a->max_payload_limit, "heaviest payload searched (kg, default 0.5)");
  cmd->add_option("--runs", a->runs, "seeded runs (default 1)");
  cmd->add_option("--seed", a->seed, "seed; run r, case c use stream (r, c) (default 1)")->check(SeedValue());
  cmd->add_option("--threads", a->threads, "OpenMP threads across cases (default: all cores)");
  cmd->add_option("--retune-population", a->retune_population, "NSGA-II population of one re-tuning (default 16)");
  cmd->add_option("--retune-generations", a->retune_generations,
                  "NSGA-II generations of one re-tuning, the re-tuner's episode (default 2)");
  cmd->add_option("--retune-episode-max-init", a->retune_episode_max_init,
                  "episode_max^init of (2.6) in re-tunings (default 2)");
  cmd->add_option("--retune-always", a->retune_always, "re-tunings of always re-tuning at every change (default 2)");
  cmd->add_option("--retune-design", a->retune_design, "re-tunings at the first payload before the timeline (default 3)");
  cmd->add_option("--retune-timeline", a->retune_timeline, "payload timeline (kg, default 0.1 0.15 0.2 0.25 0.3 0.1)");
  cmd->add_option("--retune-dcq-e", a->retune_dcq_e,
                  "critical CoG change of the re-tuning study (m, default 0.01 = the floor tolerance)");
  cmd->add_option("--retune-alpha-th", a->retune_alpha_th,
                  "alpha_th of the re-tuning study, [0, 1] (default: alpha of level flight at the critical CoG change)");
  cmd->add_option("--retune-margin", a->retune_margin,
                  "claimed margin: self-reflective performance >= (1 - margin) x always re-tuning's (default 0.2)");
  cmd->callback([a]() { RunReflect(*a); });
}

}  // namespace sera::toolbox
