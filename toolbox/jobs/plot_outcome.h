#pragma once
// A picture a job draws through gnuplot, and whether it was drawn: a missing
// gnuplot is never an error for a run, so the job reports why a picture is
// missing and the command says so.
//
//   const PlotOutcome plot = DrawPlot(script, out / "sweep.png");
//   if (!plot.drawn) std::cout << "note: sweep.png not drawn: " << plot.why_not << "\n";

#include <filesystem>
#include <string>

namespace sera::toolbox {

struct PlotOutcome {
  std::filesystem::path png;
  bool drawn = false;
  std::string why_not;  ///< why the picture is missing; empty when drawn
};

/// Runs gnuplot on `script` for `png` (RunGnuplot); gnuplot's warnings on
/// success are dropped.
PlotOutcome DrawPlot(const std::string& script, const std::filesystem::path& png);

/// A picture not drawn for `why` (nothing to draw).
PlotOutcome PlotNotDrawn(const std::filesystem::path& png, const std::string& why);

}  // namespace sera::toolbox
