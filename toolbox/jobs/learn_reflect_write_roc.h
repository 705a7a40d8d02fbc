#pragma once
// What `sera learn reflect --study alpha-roc` writes (toolbox/jobs/
// reflect_alpha_roc.h): alpha_samples.csv (every flight: the policy's and
// the flown payload, α per candidate ΔC_Qe, TC, fails), alpha_roc.csv (the
// calibration runs' confusion table per ΔC_Qe and α_th) and alpha_roc.png
// (the ROC curves with the chosen pair).
//
//   const AlphaRocResult r = RunAlphaRoc(s);
//   WriteAlphaRocCsv(r, out);
//   const PlotOutcome plot = WriteAlphaRocPlot(r, out);

#include <filesystem>

#include "sera/toolbox/jobs/plot_outcome.h"
#include "sera/toolbox/jobs/reflect_alpha_roc.h"

namespace sera::toolbox {

void WriteAlphaRocCsv(const AlphaRocResult& result, const std::filesystem::path& out_dir);
PlotOutcome WriteAlphaRocPlot(const AlphaRocResult& result, const std::filesystem::path& out_dir);

}  // namespace sera::toolbox
