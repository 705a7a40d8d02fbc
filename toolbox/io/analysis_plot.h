#pragma once
// analysis.png: the hover point's loop transfers L(e^{jwT}) of every broken
// loop as Bode magnitude and phase, their Nyquist curves near -1, and the
// closed loop's eigenvalues against the unit circle (through gnuplot, data
// inline, see gnuplot.h).
//
//   PlotAnalysis(hover_model, hover_analysis, out / "analysis.png", &why);

#include <filesystem>
#include <string>

#include "sera/tuning/closed_loop_analysis.h"

namespace sera::toolbox {

/// Returns whether the picture was drawn; why not in `why`.
bool PlotAnalysis(const tuning::ClosedLoopModel& model, const tuning::PointAnalysis& analysis,
                  const std::filesystem::path& png, std::string* why);

}  // namespace sera::toolbox
