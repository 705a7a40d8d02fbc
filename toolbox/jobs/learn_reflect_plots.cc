#include "sera/toolbox/jobs/learn_reflect_plots.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <sstream>
#include <utility>

#include "sera/learning/statistics.h"
#include "sera/toolbox/io/csv_table.h"
#include "sera/toolbox/io/gnuplot.h"
#include "sera/toolbox/io/learn_report.h"
#include "sera/toolbox/jobs/learn_reflect_write.h"

namespace sera::toolbox {
namespace {

constexpr double kPlotsInf = std::numeric_limits<double>::infinity();

// The p-quantile of sorted `v` by linear interpolation between order
// statistics (Hyndman & Fan 1996, type 7). An infinite neighbour (a crash)
// makes the quantile infinite unless it falls exactly on a finite value.
double PlotsQuantile(const std::vector<double>& v, double p) {
  const double h = p * static_cast<double>(v.size() - 1);
  const std::size_t lo = static_cast<std::size_t>(std::floor(h));
  const double f = h - static_cast<double>(lo);
  if (f == 0.0 || lo + 1 >= v.size() || v[lo] == v[lo + 1]) return v[lo];
  if (std::isinf(v[lo + 1])) return kPlotsInf;
  return v[lo] + f * (v[lo + 1] - v[lo]);
}

// The decade above every finite value and above `at_least`: where a crash
// (TC = inf) is drawn on a log axis, or the top of one.
double DecadeAbove(const std::vector<double>& values, double at_least) {
  double top = std::max(at_least, 1e-12);  // TC_th may be 0
  for (double v : values) {
    if (std::isfinite(v)) top = std::max(top, v);
  }
  return std::pow(10.0, std::floor(std::log10(top)) + 1.0);
}

// The decade at or below every positive finite value and `cap`: the bottom
// of a log axis, where a value of 0 is drawn.
double DecadeBelow(const std::vector<double>& values, double cap) {
  double low = cap > 0.0 ? cap : 1.0;
  for (double v : values) {
    if (std::isfinite(v) && v > 0.0) low = std::min(low, v);
  }
  return std::pow(10.0, std::floor(std::log10(low)));
}

double OnLogAxis(double v, double floor_level, double crash_level) {
  return std::isfinite(v) ? std::max(v, floor_level) : crash_level;
}

// x offset of run `run` of `runs` in a cloud `width` wide, so that runs
// with the same value stay apart.
double RunOffset(int run, int runs, double width) {
  return runs <= 1 ? 0.0 : width * (static_cast<double>(run) / (runs - 1) - 0.5);
}

std::string PlotsHead(const std::filesystem::path& png, int width, int height) {
  return "set terminal pngcairo size " + std::to_string(width) + "," + std::to_string(height) +
         " noenhanced font ',10'\nset output " + GnuplotPath(png) + "\n";
}

}  // namespace

std::vector<LearningBandRow> TabulateLearningBands(const ReflectStudyResult& r) {
  const ReflectStudySettings& s = r.settings;
  const double th = s.reflection.termination.tc_threshold;
  std::vector<LearningBandRow> rows;
  if (r.learning_checks.empty()) return rows;
  for (std::size_t w = 0; w < s.weights.size(); ++w) {
    // episode -> (TC, failures so far, that episode's return) of every run with a check there.
    struct AtCheck {
      double tc, failures, episode_return;
    };
    std::map<long long, std::vector<AtCheck>> at;
    for (int run = 0; run < s.runs; ++run) {
      const learning::LearningCurve& c = r.learning_checks[run][w].curve;
      long long failures = 0, counted = 0;
      for (const learning::TcCheck& h : c.checks) {
        while (counted < h.episode && counted < static_cast<long long>(c.episode_failed.size())) {
          failures += c.episode_failed[counted++];
        }
        const bool has_return = h.episode >= 1 && h.episode <= static_cast<long long>(c.episode_return.size());
        at[h.episode].push_back({h.tc, static_cast<double>(failures),
                                 has_return ? c.episode_return[h.episode - 1] : std::nan("")});
      }
    }
    for (const auto& [episode, runs] : at) {
      LearningBandRow row;
      row.weight_kg = s.weights[w];
      row.episode = episode;
      row.runs = static_cast<int>(runs.size());
      std::vector<double> tc, failures, returns;
      for (const AtCheck& a : runs) {
        tc.push_back(a.tc);
        failures.push_back(a.failures);
        if (std::isfinite(a.episode_return)) returns.push_back(a.episode_return);
        row.settled += a.tc <= th;
        row.crashed += std::isinf(a.tc);
      }
      std::sort(tc.begin(), tc.end());
      row.tc_median = PlotsQuantile(tc, 0.5);
      row.tc_q25 = PlotsQuantile(tc, 0.25);
      row.tc_q75 = PlotsQuantile(tc, 0.75);
      std::sort(returns.begin(), returns.end());
      row.return_median = returns.empty() ? std::nan("") : PlotsQuantile(returns, 0.5);
      row.return_q25 = returns.empty() ? std::nan("") : PlotsQuantile(returns, 0.25);
      row.return_q75 = returns.empty() ? std::nan("") : PlotsQuantile(returns, 0.75);
      const learning::MeanSd f = learning::Summarize(failures);
      row.failures_mean = f.mean;
      row.failures_sd = f.sd;
      rows.push_back(row);
    }
  }
  return rows;
}

PlotOutcome WriteLearningBands(const ReflectStudyResult& r, const std::filesystem::path& out) {
  const std::filesystem::path png = out / "learning_bands.png";
  const std::vector<LearningBandRow> rows = TabulateLearningBands(r);
  CsvTable csv({"weight_kg", "episode", "runs", "tc_median", "tc_q25", "tc_q75", "settled_runs", "crashed_runs",
                "failures_mean", "failures_sd", "return_median", "return_q25", "return_q75"});
  std::vector<double> all;
  for (const LearningBandRow& b : rows) {
    csv.AddRow({FormatDouble(b.weight_kg), std::to_string(b.episode), std::to_string(b.runs), FormatDouble(b.tc_median),
                FormatDouble(b.tc_q25), FormatDouble(b.tc_q75), std::to_string(b.settled), std::to_string(b.crashed),
                FormatDouble(b.failures_mean), FormatDouble(b.failures_sd), FormatDouble(b.return_median),
                FormatDouble(b.return_q25), FormatDouble(b.return_q75)});
    all.insert(all.end(), {b.tc_median, b.tc_q25, b.tc_q75});
  }
  csv.Write(out / "learning_bands.csv");
  if (rows.empty()) return PlotNotDrawn(png, "no learning checks (the independent study did not run)");

  const ReflectStudySettings& s = r.settings;
  const double th = s.reflection.termination.tc_threshold;
  const double low = DecadeBelow(all, th > 0.0 ? 0.1 * th : 1.0);
  const double crash = DecadeAbove(all, std::max(10.0 * th, 10.0 * low));
  std::ostringstream gp;
  gp << PlotsHead(png, 1500, 1000);
  std::string tc_plots, share_plots, failure_plots, return_plots;
  for (std::size_t w = 0; w < s.weights.size(); ++w) {
    gp << "$b" << w << " << EOD\n";
    for (const LearningBandRow& b : rows) {
      if (b.weight_kg != s.weights[w]) continue;
      gp << b.episode << " " << FormatDouble(OnLogAxis(b.tc_median, low, crash)) << " "
         << FormatDouble(OnLogAxis(b.tc_q25, low, crash)) << " " << FormatDouble(OnLogAxis(b.tc_q75, low, crash))
         << " " << FormatDouble(static_cast<double>(b.settled) / b.runs) << " "
         << FormatDouble(static_cast<double>(b.crashed) / b.runs) << " " << FormatDouble(b.failures_mean) << " "
         << FormatDouble(b.failures_sd) << " " << FormatDouble(b.return_median) << " " << FormatDouble(b.return_q25)
         << " " << FormatDouble(b.return_q75) << "\n";
    }
    gp << "EOD\n";
    const std::string d = "$b" + std::to_string(w), lt = " lt " + std::to_string(w + 1);
    const std::string name = GnuplotString(FormatFixed(s.weights[w], 2) + " kg");
    const std::string sep = w ? ", " : "";
    tc_plots += sep + d + " u 1:3:4 w filledcurves fs transparent solid 0.15 noborder" + lt + " notitle, " + d +
                " u 1:2 w l lw 2" + lt + " t " + name;
    share_plots += sep + d + " u 1:5 w l lw 2" + lt + " t " + name + ", " + d + " u 1:6 w l dt 2 lw 2" + lt + " notitle";
    failure_plots += sep + d + " u 1:($7-$8):($7+$8) w filledcurves fs transparent solid 0.15 noborder" + lt +
                     " notitle, " + d + " u 1:7 w l lw 2" + lt + " t " + name;
    // The rewards are penalties (r(s) <= 0), a failure's about 10^5 times a
    // good flight's: -return on a log axis shows both.
    return_plots += sep + d + " u 1:(-$11):(-$10) w filledcurves fs transparent solid 0.15 noborder" + lt +
                    " notitle, " + d + " u 1:(-$9) w l lw 2" + lt + " t " + name;
  }
  const std::string runs = std::to_string(s.runs);
  gp << "set multiplot layout 2,2 title " << GnuplotString(
            "learning from the " + FormatFixed(s.designed_payload_kg, 2) + " kg policy with the (2.6) budget, no TC stop: " +
            runs + " runs")
     << "\nset grid\nset logscale x\nset autoscale xfix\nset xlabel 'learning episode'\n"
     << "set key outside below horizontal maxrows 3\nset bmargin 8\n"
     << "set title " << GnuplotString("greedy TC: median, band 25-75 % of runs (crash drawn at " + FormatDouble(crash) + ")")
     << "\nset logscale y\nset ylabel 'TC (2.7)'\nset yrange [" << FormatDouble(low) << ":" << FormatDouble(crash * 3.0)
     << "]\nplot " << tc_plots << ", " << FormatDouble(th) << " w l dt 2 lw 2 lc rgb 'black' t 'TC_th', "
     << FormatDouble(crash) << " w l lw 1 lc rgb 'red' t 'crash (TC = inf)'\n"
     << "unset logscale y\nset yrange [-0.02:1.02]\nset ylabel 'share of runs'\n"
     << "set title 'greedy check settles (TC <= TC_th) or crashes'\n"
     << "plot " << share_plots << ", 1/0 w l lw 2 lc rgb 'black' t 'settles', 1/0 w l dt 2 lw 2 lc rgb 'black' "
     << "t 'crashes'\nset autoscale y\nset yrange [0:*]\n"
     << "set title 'failed learning episodes so far: mean, band ± sd'\nset ylabel 'failures'\nplot " << failure_plots
     << "\nset autoscale y\nset logscale y\n"
     << "set title 'minus the return of the learning episode (sum of r(s) <= 0): median, band 25-75 % of runs'\n"
     << "set ylabel '-(episode return)'\nplot " << return_plots << "\nunset multiplot\n";
  return DrawPlot(gp.str(), png);
}

std::vector<AlphaRunRow> TabulateAlphaRuns(const ReflectStudyResult& r) {
  const ReflectStudySettings& s = r.settings;
  std::vector<AlphaRunRow> rows;
  if (r.monitor.empty()) return rows;
  for (int run = 0; run < s.runs; ++run) {
    for (std::size_t w = 0; w < s.weights.size(); ++w) {
      const learning::TaskExecution& e = r.monitor[run][w];
      rows.push_back({run, s.weights[w], AlphaWith(s, e.reading, s.reflection.necessity.cog_change_e_m),
                      AlphaWith(s, e.reading, s.strict_cog_change_e_m), e.outcome.crashed});
    }
  }
  return rows;
}

PlotOutcome WriteAlphaRuns(const ReflectStudyResult& r, const std::filesystem::path& out) {
  const std::filesystem::path png = out / "alpha_runs.png";
  const ReflectStudySettings& s = r.settings;
  const std::vector<AlphaRunRow> rows = TabulateAlphaRuns(r);
  CsvTable csv({"run", "weight_kg", "alpha_loose", "alpha_strict", "monitored_failed"});
  for (const AlphaRunRow& a : rows) {
    csv.AddRow({std::to_string(a.run), FormatDouble(a.weight_kg), FormatDouble(a.alpha_loose),
                FormatDouble(a.alpha_strict), a.failed ? "1" : "0"});
  }
  csv.Write(out / "alpha_runs.csv");
  if (rows.empty()) return PlotNotDrawn(png, "no monitoring flights (the independent study did not run)");

  // The runs of one payload spread over a fifth of the narrowest gap, loose
  // left of the payload and strict right of it.
  double gap = 0.05;
  for (std::size_t w = 1; w < s.weights.size(); ++w) gap = std::min(gap, s.weights[w] - s.weights[w - 1]);
  std::ostringstream points, means;
  double largest_sd = 0.0;
  for (std::size_t w = 0; w < s.weights.size(); ++w) {
    std::vector<double> loose, strict;
    for (const AlphaRunRow& a : rows) {
      if (a.weight_kg != s.weights[w]) continue;
      loose.push_back(a.alpha_loose);
      strict.push_back(a.alpha_strict);
      const double dx = RunOffset(a.run, s.runs, 0.2 * gap);
      points << FormatDouble(a.weight_kg - 0.15 * gap + dx) << " " << FormatDouble(a.alpha_loose) << " "
             << FormatDouble(a.weight_kg + 0.15 * gap + dx) << " " << FormatDouble(a.alpha_strict) << " "
             << (a.failed ? 1 : 0) << "\n";
    }
    const learning::MeanSd l = learning::Summarize(loose), t = learning::Summarize(strict);
    largest_sd = std::max({largest_sd, l.sd, t.sd});
    means << FormatDouble(s.weights[w]) << " " << FormatDouble(l.mean) << " " << FormatDouble(t.mean) << "\n";
  }
  const double th = s.reflection.necessity.alpha_threshold, th2 = s.aggressive_alpha_threshold;
  char sd_text[32];
  std::snprintf(sd_text, sizeof(sd_text), "%.2g", largest_sd);
  // Below 1e-9 the spread is rounding: the runs flew the same flight.
  const std::string spread = s.runs == 1           ? "one run, no spread"
                             : largest_sd < 1e-9 ? "sd < 1e-9 at every payload: the runs' points coincide"
                                                 : "sd over the runs at most " + std::string(sd_text);
  std::ostringstream gp;
  gp << PlotsHead(png, 1000, 600) << "$p << EOD\n" << points.str() << "EOD\n$m << EOD\n" << means.str() << "EOD\n"
     << "set title " << GnuplotString("necessity degree of the " + FormatFixed(s.designed_payload_kg, 2) +
                                      " kg policy at each payload, every run (Fig. 2.3)\n" +
                                      std::to_string(s.runs) + (s.runs == 1 ? " run; " : " runs; ") + spread)
     << "\nset xlabel 'payload (kg)'\nset ylabel 'alpha (2.1)'\nset yrange [-0.02:1.1]\nset grid\n"
     << "set key outside right top vertical\nset offsets " << FormatDouble(0.5 * gap) << "," << FormatDouble(0.5 * gap)
     << ",0,0\n"
     // The crash marks first, so that the runs' points stay visible on top of them.
     << "plot $p u 1:($5 > 0 ? $2 : 1/0) w p pt 2 ps 1.8 lw 1.5 lc rgb 'red' t 'monitored flight crashed', "
     << "$p u 3:($5 > 0 ? $4 : 1/0) w p pt 2 ps 1.8 lw 1.5 lc rgb 'red' notitle, "
     << "$p u 1:2 w p pt 6 ps 1.2 lc rgb '#c0392b' t "
     << GnuplotString("runs, the strategy's dCQ_e " + FormatDouble(s.reflection.necessity.cog_change_e_m) + " m")
     << ", $p u 3:4 w p pt 4 ps 1.2 lc rgb '#2471a3' t "
     << GnuplotString("runs, Fig. 2.3's strict dCQ_e " + FormatDouble(s.strict_cog_change_e_m) + " m")
     << ", $m u 1:2 w l lw 2 lc rgb '#c0392b' t " << GnuplotString("mean, the strategy's") << ", $m u 1:3 w l lw 2 lc rgb '#2471a3' t "
     << GnuplotString("mean, Fig. 2.3's strict") << ", "
     << FormatDouble(th) << " w l dt 2 lw 2 lc rgb 'black' t " << GnuplotString("alpha_th " + FormatDouble(th)) << ", "
     << FormatDouble(th2) << " w l dt 3 lw 2 lc rgb 'gray40' t "
     << GnuplotString("Fig. 2.3's aggressive alpha_th " + FormatDouble(th2)) << "\n";
  return DrawPlot(gp.str(), png);
}

std::vector<MissionTimelineRow> TabulateMissionTimeline(const ReflectStudyResult& r) {
  const ReflectStudySettings& s = r.settings;
  std::vector<MissionTimelineRow> rows;
  if (r.mission_reflective.empty()) return rows;
  const int changes = static_cast<int>(s.weights.size()) - 1;
  for (int c = 0; c < changes; ++c) {
    for (int run = 0; run < s.runs; ++run) {
      for (const bool reflective : {true, false}) {
        const learning::ReflectionReport& x =
            reflective ? r.mission_reflective[run][c].report : r.mission_always[run][c].report;
        MissionTimelineRow row;
        row.run = run;
        row.change = c + 1;
        row.from_kg = s.weights[c];
        row.to_kg = s.weights[c + 1];
        row.strategy = reflective ? "self-reflective" : "always";
        row.alpha = x.alpha;
        row.decision = !reflective || x.new_situation ? "learn" : "keep";
        row.status = std::string(learning::ReflectionStatusName(x.status));
        row.episodes = x.episodes;
        row.failures = x.failures;
        row.tc = DeployedTc(x);
        row.deployed_failed = x.deployed.outcome.crashed;
        row.deployed_performance = x.deployed.outcome.performance;
        rows.push_back(row);
      }
    }
  }
  return rows;
}

PlotOutcome WriteMissionTimeline(const ReflectStudyResult& r, const std::filesystem::path& out) {
  const std::filesystem::path png = out / "mission_timeline.png";
  const ReflectStudySettings& s = r.settings;
  const std::vector<MissionTimelineRow> rows = TabulateMissionTimeline(r);
  CsvTable csv({"run", "change", "from_kg", "to_kg", "strategy", "alpha", "decision", "status", "episodes",
                "failures", "tc", "deployed_failed", "deployed_performance"});
  for (const MissionTimelineRow& m : rows) {
    csv.AddRow({std::to_string(m.run), std::to_string(m.change), FormatDouble(m.from_kg), FormatDouble(m.to_kg),
                m.strategy, FormatDouble(m.alpha), m.decision, m.status, std::to_string(m.episodes),
                std::to_string(m.failures), FormatDouble(m.tc), m.deployed_failed ? "1" : "0",
                FormatDouble(m.deployed_performance)});
  }
  csv.Write(out / "mission_timeline.csv");
  if (rows.empty()) return PlotNotDrawn(png, "no mission changes (the mission did not run)");

  const int changes = static_cast<int>(s.weights.size()) - 1;
  std::vector<double> performance;
  for (const MissionTimelineRow& m : rows) performance.push_back(m.deployed_performance);
  const double perf_low = DecadeBelow(performance, 1.0), perf_top = DecadeAbove(performance, 10.0 * perf_low);
  // Per row: x, alpha, status code (0 keep, 1 finished, 2 stable, 3 unstable),
  // episodes, failures, performance on the log axis, crashed.
  std::ostringstream data[2];
  for (const MissionTimelineRow& m : rows) {
    const int k = m.strategy == "always" ? 1 : 0;
    const double x = m.change + (k ? 0.2 : -0.2) + RunOffset(m.run, s.runs, 0.24);
    const int code = m.decision == "keep" ? 0 : m.status == "finished" ? 1 : m.status == "unstable" ? 3 : 2;
    data[k] << FormatDouble(x) << " " << FormatDouble(m.alpha) << " " << code << " " << m.episodes << " "
            << m.failures << " " << FormatDouble(std::max(m.deployed_performance, perf_low)) << " "
            << (m.deployed_failed ? 1 : 0) << "\n";
  }
  std::ostringstream payload, tics;
  for (int w = 0; w <= changes; ++w) payload << w + (w ? 0.0 : 0.5) << " " << FormatDouble(s.weights[w]) << "\n";
  payload << changes + 0.5 << " " << FormatDouble(s.weights[changes]) << "\n";
  for (int c = 1; c <= changes; ++c) {
    tics << (c > 1 ? ", " : "")
         << GnuplotString(FormatFixed(s.weights[c - 1], 2) + " -> " + FormatFixed(s.weights[c], 2)) << " " << c;
  }
  const char* kStatus[] = {"keep (not new)", "learn: finished", "learn: stable, not finished", "learn: unstable"};
  const char* kColour[] = {"'#7f8c8d'", "'#1e8449'", "'#d68910'", "'#7d3c98'"};
  // Self-reflective left of each change (circles), always re-learning right (triangles).
  auto by_status = [&](const std::string& d, const std::string& y, int pt, bool titled) {
    std::string p;
    for (int code = 0; code < 4; ++code) {
      p += (code ? ", " : "") + d + " u 1:($3 == " + std::to_string(code) + " ? " + y + " : 1/0) w p pt " +
           std::to_string(code == 0 ? pt - 1 : pt) + " ps 1.3 lc rgb " + kColour[code] +
           (titled ? std::string(" t ") + GnuplotString(kStatus[code]) : std::string(" notitle"));
    }
    return p;
  };
  // Drawn before the runs' marks, so that a crashed run's decision stays visible on top.
  auto crash_marks = [](const std::string& y, bool titled) {
    const std::string mark = " u 1:($7 > 0 ? " + y + " : 1/0) w p pt 2 ps 2.4 lw 2 lc rgb 'red' ";
    return "$s" + mark + (titled ? "t 'deployed (or kept) policy crashed'" : "notitle") + ", $a" + mark + "notitle";
  };
  std::ostringstream gp;
  gp << PlotsHead(png, 1200, 1400) << "$s << EOD\n" << data[0].str() << "EOD\n$a << EOD\n" << data[1].str()
     << "EOD\n$w << EOD\n" << payload.str() << "EOD\n"
     << "set multiplot layout 5,1 margins 0.08,0.74,0.04,0.95 spacing 0,0.035 title "
     << GnuplotString("the mission, " + std::to_string(s.runs) +
                      " runs (Figs. 2.5-2.6, Table 2.4): self-reflective left of each change (circles), always "
                      "re-learning right (triangles), one mark per run")
     << "\nset grid\nset xrange [0.5:" << changes + 0.5 << "]\n"
     << "set key outside right top vertical samplen 3\nset xtics 1\nset format x ''\n"
     << "set title 'payload carried'\nset ylabel 'payload (kg)'\nset yrange [" << FormatDouble(s.weights[0] * 0.8)
     << ":" << FormatDouble(s.weights[changes] * 1.1) << "]\nplot $w u 1:2 w steps lw 3 lc rgb 'black' notitle\n"
     << "set title 'necessity degree of the incoming policy, and the decision'\nset ylabel 'alpha (2.1)'\n"
     << "set yrange [-0.05:1.1]\nplot " << crash_marks("$2", true) << ", " << by_status("$s", "$2", 7, true)
     << ", " << by_status("$a", "$2", 9, false) << ", " << FormatDouble(s.reflection.necessity.alpha_threshold)
     << " w l dt 2 lw 2 lc rgb 'black' t 'alpha_th', 1/0 w p pt 7 ps 1.3 lc rgb 'black' t 'self-reflective', "
     << "1/0 w p pt 9 ps 1.3 lc rgb 'black' t 'always re-learning'\n"
     << "set title 'learning episodes per change'\nset ylabel 'episodes'\nset yrange [0:*]\nplot "
     << by_status("$s", "$4", 7, false) << ", " << by_status("$a", "$4", 9, false) << "\n"
     << "set title 'failed learning episodes per change'\nset ylabel 'failures'\nplot "
     << by_status("$s", "$5", 7, false) << ", " << by_status("$a", "$5", 9, false) << "\n"
     << "set title " << GnuplotString("the deployed (or kept) policy's flight: task performance 100 / sum ITSE "
                                      "(Fig. 2.6); a crash in red")
     << "\nset ylabel 'performance'\nset logscale y\nset yrange [" << FormatDouble(perf_low) << ":"
     << FormatDouble(perf_top) << "]\nset xtics (" << tics.str() << ")\nset xlabel 'change of payload (kg)'\nplot "
     << crash_marks("$6", false) << ", " << by_status("$s", "$6", 7, false) << ", "
     << by_status("$a", "$6", 9, false) << "\nunset multiplot\n";
  return DrawPlot(gp.str(), png);
}

}  // namespace sera::toolbox
