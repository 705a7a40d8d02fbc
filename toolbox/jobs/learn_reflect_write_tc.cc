#include "sera/toolbox/jobs/learn_reflect_write_tc.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <vector>

#include "sera/toolbox/io/csv_table.h"
#include "sera/toolbox/io/gnuplot.h"

namespace sera::toolbox {
namespace {

std::string TcCell(double tc) { return std::isfinite(tc) ? FormatDouble(tc) : "inf"; }

int Segments(const std::vector<int>& schedule) {
  int n = schedule.empty() ? 0 : 1;
  for (std::size_t j = 1; j < schedule.size(); ++j) n += schedule[j] != schedule[j - 1];
  return n;
}

double Distance(const std::array<double, 3>& x, const std::array<double, 3>& y) {
  double s = 0.0;
  for (int i = 0; i < 3; ++i) s += (x[i] - y[i]) * (x[i] - y[i]);
  return std::sqrt(s);
}

// Histogram rows "log10(TC) good bad" over finite TC, bins of 0.25 decade;
// TC = 0 goes into the lowest bin.
std::string HistogramBlock(const std::vector<TcSurveyFlight>& flights) {
  constexpr double kLow = -6.0, kHigh = 3.0, kWidth = 0.25;
  const int bins = static_cast<int>((kHigh - kLow) / kWidth);
  std::vector<int> good(bins, 0), bad(bins, 0);
  for (const TcSurveyFlight& f : flights) {
    if (!std::isfinite(f.tc)) continue;
    const double x = f.tc > 0.0 ? std::log10(f.tc) : kLow;
    const int b = std::clamp(static_cast<int>(std::floor((x - kLow) / kWidth)), 0, bins - 1);
    (f.good ? good : bad)[b] += 1;
  }
  std::string rows;
  for (int b = 0; b < bins; ++b) {
    rows += FormatDouble(kLow + (b + 0.5) * kWidth) + " " + std::to_string(good[b]) + " " + std::to_string(bad[b]) + "\n";
  }
  return rows;
}

// Rows "max error after t_sr (m), TC, good" of the flights without a failure.
std::string ScatterBlock(const std::vector<TcSurveyFlight>& flights) {
  std::string rows;
  for (const TcSurveyFlight& f : flights) {
    if (!std::isfinite(f.tc)) continue;
    rows += FormatDouble(std::max(f.max_error_after_ref_m, 1e-5)) + " " + FormatDouble(std::max(f.tc, 1e-6)) + " " +
            (f.good ? "1" : "0") + "\n";
  }
  return rows;
}

}  // namespace

std::string TcCandidateName(double band_m, double ramp) {
  return "tc_b" + FormatDouble(band_m) + "_r" + FormatDouble(ramp);
}

void WriteTcSurveyCsv(const TcSurveyResult& r, const std::filesystem::path& out) {
  std::vector<std::string> header = {"flight", "payload_kg", "segments", "crashed", "good", "tc", "settling_time_s",
                                     "max_error_after_ref_m", "final_position_error_m", "final_end_effector_error_m",
                                     "performance", "final_level_kg"};
  for (double b : r.settings.bands_m) {
    for (double ramp : r.settings.ramps) header.push_back(TcCandidateName(b, ramp));
  }
  CsvTable csv(header);
  const learning::TerminationParameters refs = PayloadReflectionTask(r.settings.task, 0.0).Termination();
  for (const TcSurveyFlight& f : r.flights) {
    const learning::TaskOutcome& o = f.execution.outcome;
    std::vector<std::string> row = {std::to_string(f.index), FormatDouble(f.payload_kg),
                                    std::to_string(Segments(f.schedule)), o.crashed ? "1" : "0", f.good ? "1" : "0",
                                    TcCell(f.tc), FormatDouble(o.settling_time_s),
                                    FormatDouble(f.max_error_after_ref_m),
                                    FormatDouble(Distance(o.position_m, refs.position_ref_m)),
                                    FormatDouble(Distance(o.end_effector_m, refs.end_effector_ref_m)),
                                    FormatDouble(o.performance),
                                    FormatDouble(r.settings.task.levels[f.schedule.back()])};
    for (double tc : f.candidate_tc) row.push_back(TcCell(tc));
    csv.AddRow(row);
  }
  csv.Write(out / "tc_survey.csv");
}

PlotOutcome WriteTcDistribution(const TcSurveyResult& r, const std::filesystem::path& out) {
  const double th = r.settings.termination.tc_threshold, th_max = r.settings.termination.tc_threshold_max;
  std::ostringstream gp;
  gp << "set terminal pngcairo size 1200,480 noenhanced\nset output " << GnuplotPath(out / "tc_distribution.png")
     << "\n$h << EOD\n" << HistogramBlock(r.flights) << "EOD\n$s << EOD\n" << ScatterBlock(r.flights)
     << "EOD\nset multiplot layout 1,2\nset grid\n"
     << "set title 'TC over the survey flights without a failure (0 in the lowest bin)'\n"
     << "set xlabel 'log10 TC'\nset ylabel 'flights'\nset style fill solid 0.6\nset boxwidth 0.11\n"
     << "set arrow 1 from " << std::log10(th) << ", graph 0 to " << std::log10(th)
     << ", graph 1 nohead dt 2 lw 2\n"
     << "plot $h u ($1-0.06):2 w boxes t 'good (task requirement met)', $h u ($1+0.06):3 w boxes t 'bad'\n"
     << "unset arrow 1\nset title 'TC against the largest error after t_sr'\nset logscale xy\n"
     << "set xlabel 'max error after t_sr (m)'\nset ylabel 'TC'\nset key top left\n"
     << "plot $s u 1:($3==1?$2:1/0) w p pt 7 ps 0.6 t 'good', $s u 1:($3==0?$2:1/0) w p pt 5 ps 0.6 t 'bad', "
     << th << " w l dt 2 lw 2 t 'TC_th', " << th_max << " w l dt 3 t 'TC_th_max'\nunset multiplot\n";
  return DrawPlot(gp.str(), out / "tc_distribution.png");
}

}  // namespace sera::toolbox
