#include "sera/toolbox/jobs/plot_outcome.h"

#include "sera/toolbox/io/gnuplot.h"

namespace sera::toolbox {

PlotOutcome DrawPlot(const std::string& script, const std::filesystem::path& png) {
  PlotOutcome outcome{png, false, {}};
  std::string why;
  outcome.drawn = RunGnuplot(script, png, &why);
  if (!outcome.drawn) outcome.why_not = why;
  return outcome;
}

PlotOutcome PlotNotDrawn(const std::filesystem::path& png, const std::string& why) { return {png, false, why}; }

}  // namespace sera::toolbox
