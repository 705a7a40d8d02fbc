#pragma once
// `sera analyze` as a library job: a gain set's sampled closed loop
// linearised at hover on the task's target and at three frozen points of the
// path (tuning/closed_loop_linearization.h), its eigenvalues and every
// loop's margins (tuning/closed_loop_analysis.h); then analysis.json,
// analysis.png and the hover loops as plain state-space files (loops/).
//
//   const Flight flight = ResolveFlight(request, std::cerr);   // --gains or --run/--row
//   const LoopAnalysisResult a = AnalyzeLoop(flight);
//   std::cout << FormatAnalysisTable(a);
//   WriteAnalysis(a, "runs/analysis", &why);

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sera/toolbox/jobs/simulate_flight.h"
#include "sera/tuning/closed_loop_analysis.h"

namespace sera::toolbox {

struct LoopAnalysisResult {
  std::string gains_label;  ///< "set4", or "row 27 (knee) of runs/tune-1"
  std::string config_source;
  tuning::PidGains gains;
  double sample_time_s = 0.0;
  std::vector<tuning::PointAnalysis> points;  ///< hover first
  tuning::ClosedLoopModel hover;              ///< the hover model, for the plots and exports
  bool closed_loop_stable = false;            ///< at every point
  double spectral_radius = 0.0;               ///< the largest over the points
  /// Per loop, the smallest margin of each kind over the points.
  std::vector<tuning::LoopAnalysis> worst_loops;
};

/// Throws std::invalid_argument when the flight's controller is not the
/// cascaded PID or its plant has actuator lag.
LoopAnalysisResult AnalyzeLoop(const Flight& flight);

/// analysis.json's content (infinite margins are null: no crossover).
nlohmann::json AnalysisJson(const LoopAnalysisResult& result);

/// The printed table: stability and modes per point, then every loop's
/// margins (the worst over the points).
std::string FormatAnalysisTable(const LoopAnalysisResult& result);

/// analysis.json, analysis.png (Bode, Nyquist and poles at hover) and
/// loops/hover_<loop>.txt (toolbox/io/state_space_text.h) in `out_dir`;
/// returns whether the plot was drawn, why not in `why`.
bool WriteAnalysis(const LoopAnalysisResult& result, const std::filesystem::path& out_dir, std::string* why);

}  // namespace sera::toolbox
