#include "sera/toolbox/jobs/analyze_loop.h"

#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

#include "sera/toolbox/io/analysis_plot.h"
#include "sera/toolbox/io/atomic_file.h"
#include "sera/toolbox/io/state_space_text.h"

namespace sera::toolbox {
namespace {

using tuning::LoopAnalysis;
using tuning::LoopMargins;
using tuning::Mode;

// Per loop, the smallest margin of each kind over the points.
std::vector<LoopAnalysis> WorstLoops(const std::vector<tuning::PointAnalysis>& points) {
  std::vector<LoopAnalysis> worst = points.front().loops;
  for (const tuning::PointAnalysis& p : points)
    for (size_t i = 0; i < p.loops.size(); ++i) {
      const LoopMargins& m = p.loops[i].margins;
      LoopMargins& w = worst[i].margins;
      if (std::abs(m.gain_margin_db) < std::abs(w.gain_margin_db))
        w.gain_margin_db = m.gain_margin_db, w.phase_crossover_rad_s = m.phase_crossover_rad_s;
      w.upper_gain_margin_db = std::min(w.upper_gain_margin_db, m.upper_gain_margin_db);
      w.lower_gain_margin_db = std::max(w.lower_gain_margin_db, m.lower_gain_margin_db);
      if (std::abs(m.phase_margin_deg) < std::abs(w.phase_margin_deg))
        w.phase_margin_deg = m.phase_margin_deg, w.crossover_rad_s = m.crossover_rad_s;
      w.delay_margin_s = std::min(w.delay_margin_s, m.delay_margin_s);
      if (m.disk_margin < w.disk_margin)
        w.disk_margin = m.disk_margin, w.disk_gain_margin_db = m.disk_gain_margin_db,
        w.disk_phase_margin_deg = m.disk_phase_margin_deg, w.disk_frequency_rad_s = m.disk_frequency_rad_s;
    }
  return worst;
}

nlohmann::json JsonMargin(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

nlohmann::json ModeJson(const Mode& m) {
  return {{"z_real", m.z.real()},
          {"z_imag", m.z.imag()},
          {"magnitude", m.magnitude},
          {"damping", m.damping},
          {"natural_frequency_rad_s", JsonMargin(m.natural_frequency_rad_s)},
          {"time_constant_s", JsonMargin(m.time_constant_s)},
          {"doubling_time_s", JsonMargin(m.doubling_time_s)},
          {"dominant_state", m.dominant_state}};
}

nlohmann::json LoopsJson(const std::vector<LoopAnalysis>& loops) {
  nlohmann::json out = nlohmann::json::array();
  for (const LoopAnalysis& l : loops) {
    const LoopMargins& m = l.margins;
    out.push_back({{"name", l.name},
                   {"gain_margin_db", JsonMargin(m.gain_margin_db)},
                   {"upper_gain_margin_db", JsonMargin(m.upper_gain_margin_db)},
                   {"lower_gain_margin_db", JsonMargin(m.lower_gain_margin_db)},
                   {"phase_crossover_rad_s", JsonMargin(m.phase_crossover_rad_s)},
                   {"phase_margin_deg", JsonMargin(m.phase_margin_deg)},
                   {"crossover_rad_s", JsonMargin(m.crossover_rad_s)},
                   {"delay_margin_s", JsonMargin(m.delay_margin_s)},
                   {"disk_margin", JsonMargin(m.disk_margin)},
                   {"disk_gain_margin_db", JsonMargin(m.disk_gain_margin_db)},
                   {"disk_phase_margin_deg", JsonMargin(m.disk_phase_margin_deg)}});
  }
  return out;
}

std::string AnalysisCell(const char* format, double v) {
  if (!std::isfinite(v)) return v > 0 ? "inf" : "-";
  char text[48];
  std::snprintf(text, sizeof text, format, v);
  return text;
}

std::string PadCell(std::string s, size_t width) {
  if (s.size() < width) s.append(width - s.size(), ' ');
  return s;
}

// One line a pilot can act on: stability, the weakest loop, and how many
// loops fall short of the common 6 dB / 40 deg (disk) requirement.
std::string Verdict(const LoopAnalysisResult& r) {
  if (!r.closed_loop_stable)
    return "verdict: UNSTABLE (spectral radius " + AnalysisCell("%.6f", r.spectral_radius) +
           "): do not fly; the margins above do not apply";
  const LoopAnalysis* weakest = &r.worst_loops.front();
  int short_of = 0;
  constexpr double kCommonDiskMargin = 0.728;  // 2 tan(20 deg): 40 deg and 6.6 dB at once
  for (const LoopAnalysis& l : r.worst_loops) {
    if (l.margins.disk_margin < weakest->margins.disk_margin) weakest = &l;
    if (l.margins.disk_margin < kCommonDiskMargin) ++short_of;
  }
  return "verdict: stable at every point; weakest loop " + weakest->name + " (disk margin " +
         AnalysisCell("%.3f", weakest->margins.disk_margin) + ": " +
         AnalysisCell("%.2f dB", weakest->margins.disk_gain_margin_db) + ", " +
         AnalysisCell("%.1f deg", weakest->margins.disk_phase_margin_deg) + "); " + std::to_string(short_of) + " of " +
         std::to_string(r.worst_loops.size()) + " loops below 6 dB / 40 deg (tuning goal margins: docs/analysis.md)";
}

}  // namespace

LoopAnalysisResult AnalyzeLoop(const Flight& flight) {
  const SimulationConfig& c = flight.config;
  if (c.controller != ControllerType::kCascadedPid)
    throw std::invalid_argument("controller.type: sera analyze linearises the cascaded PID (controller.type: cascaded_pid)");
  LoopAnalysisResult r;
  r.gains_label = flight.from_run ? "row " + std::to_string(flight.row) : c.gains_name;
  r.config_source = c.source;
  r.gains = c.gains;
  r.sample_time_s = c.scenario.sample_time_s;
  const tuning::ClosedLoopAnalyser analyser(c.plant, c.plant_options, c.nominal_model, c.controller_options, c.scenario);
  r.points = analyser.Analyse(c.gains);
  r.hover = analyser.linearizers().front().Linearize(c.gains);
  r.closed_loop_stable = true;
  for (const tuning::PointAnalysis& p : r.points) {
    r.closed_loop_stable = r.closed_loop_stable && p.modes.stable;
    r.spectral_radius = std::max(r.spectral_radius, p.modes.spectral_radius);
  }
  r.worst_loops = WorstLoops(r.points);
  return r;
}

nlohmann::json AnalysisJson(const LoopAnalysisResult& r) {
  nlohmann::json points = nlohmann::json::array();
  for (const tuning::PointAnalysis& p : r.points)
    points.push_back({{"name", p.point},
                      {"t_s", p.t_s},
                      {"closed_loop_stable", p.modes.stable},
                      {"spectral_radius", p.modes.spectral_radius},
                      {"trim_saturated", p.trim_saturated},
                      {"slowest_mode", ModeJson(p.modes.slowest)},
                      {"least_damped_mode", ModeJson(p.modes.least_damped)},
                      {"loops", LoopsJson(p.loops)}});
  const tuning::PointAnalysis& hover = r.points.front();
  nlohmann::json gains;  // the values analysed, so the file stands on its own
  const Eigen::VectorXd values = r.gains.ToVector();
  const std::vector<std::string> names = tuning::PidGains::GainNames(r.gains.num_links());
  for (size_t i = 0; i < names.size(); ++i) gains[names[i]] = values[static_cast<Eigen::Index>(i)];
  return {{"gains", r.gains_label},
          {"gain_values", gains},
          {"config", r.config_source},
          {"sample_time_s", r.sample_time_s},
          {"closed_loop_stable", r.closed_loop_stable},
          {"spectral_radius", r.spectral_radius},
          {"slowest_mode", ModeJson(hover.modes.slowest)},
          {"least_damped_mode", ModeJson(hover.modes.least_damped)},
          {"loops", LoopsJson(r.worst_loops)},
          {"points", points},
          {"notes",
           {{"loops", "each loop broken in turn with the others closed; the smallest margin of each kind over the points"},
            {"gain_margin_db", "at the phase crossover closest to 0 dB; negative: the loop fails when its gain falls"},
            {"null", "no crossover of that kind: the margin is infinite"},
            {"modes", "slowest_mode and least_damped_mode at hover; per point under points"}}}};
}

std::string FormatAnalysisTable(const LoopAnalysisResult& r) {
  std::ostringstream s;
  s << "closed loop of " << r.gains_label << " (" << r.config_source << "), sampled at " << r.sample_time_s << " s\n";
  s << "point    t (s)   stable  spectral radius  slowest: tau (s)  zeta    least damped: zeta  wn (rad/s)\n";
  for (const tuning::PointAnalysis& p : r.points) {
    s << PadCell(p.point, 9) << PadCell(AnalysisCell("%.2f", p.t_s), 8) << PadCell(p.modes.stable ? "yes" : "NO", 8)
      << PadCell(AnalysisCell("%.6f", p.modes.spectral_radius), 17)
      << PadCell(p.modes.stable ? AnalysisCell("%.3g", p.modes.slowest.time_constant_s)
                                : "x2 in " + AnalysisCell("%.3g", p.modes.slowest.doubling_time_s) + " s",
                 18)
      << PadCell(AnalysisCell("%.3f", p.modes.slowest.damping), 8) << PadCell(AnalysisCell("%.3f", p.modes.least_damped.damping), 20)
      << AnalysisCell("%.3g", p.modes.least_damped.natural_frequency_rad_s) << (p.trim_saturated ? "  (trim saturates)" : "")
      << "\n";
  }
  const tuning::ModeSummary& hover = r.points.front().modes;
  if (!hover.slowest.dominant_state.empty())
    s << "(at hover the slowest mode lives mostly in " << hover.slowest.dominant_state << ", the least damped in "
      << hover.least_damped.dominant_state << ": the largest entries of their eigenvectors)\n";
  s << "loop (broken)  gain margin            lower / upper   phase margin            delay margin  disk margin (gain, phase)\n";
  for (const LoopAnalysis& l : r.worst_loops) {
    const LoopMargins& m = l.margins;
    s << PadCell(l.name, 15) << PadCell(AnalysisCell("%.2f dB", m.gain_margin_db) + " at " + AnalysisCell("%.3g", m.phase_crossover_rad_s), 23)
      << PadCell(AnalysisCell("%.1f", m.lower_gain_margin_db) + " / " + AnalysisCell("%+.1f", m.upper_gain_margin_db), 16)
      << PadCell(AnalysisCell("%.1f deg", m.phase_margin_deg) + " at " + AnalysisCell("%.3g", m.crossover_rad_s), 24)
      << PadCell(AnalysisCell("%.3g s", m.delay_margin_s), 14) << AnalysisCell("%.3f", m.disk_margin) << " ("
      << AnalysisCell("%.2f dB", m.disk_gain_margin_db) << ", " << AnalysisCell("%.1f deg", m.disk_phase_margin_deg) << ")\n";
  }
  s << "(frequencies in rad/s; the smallest margin of each kind over the points; the delay margin is the smallest "
       "over every gain crossover; docs/analysis.md explains each loop)\n";
  s << Verdict(r) << "\n";
  return s.str();
}

bool WriteAnalysis(const LoopAnalysisResult& r, const std::filesystem::path& out_dir, std::string* why) {
  ReplaceFileAtomically(out_dir / "analysis.json", AnalysisJson(r).dump(2) + "\n");
  std::filesystem::create_directories(out_dir / "loops");
  for (const tuning::LoopModel& l : r.hover.loops) WriteStateSpaceText(l.loop, out_dir / "loops" / ("hover_" + l.name + ".txt"));
  return PlotAnalysis(r.hover, r.points.front(), out_dir / "analysis.png", why);
}

}  // namespace sera::toolbox
