#include "sera/toolbox/io/analysis_plot.h"

#include <cmath>
#include <numbers>
#include <sstream>

#include "sera/toolbox/io/gnuplot.h"

namespace sera::toolbox {
namespace {

// One data block per loop: w, |L| (dB), unwrapped phase (deg), Re L, Im L.
std::string LoopBlocks(const tuning::ClosedLoopModel& model) {
  std::ostringstream s;
  s.precision(8);
  tuning::MarginOptions grid;
  grid.grid_points = 1000;  // the Nyquist curves turn fast near -1: a smooth line there
  const std::vector<double> w = tuning::FrequencyGrid(model.sample_time_s, grid);
  for (size_t i = 0; i < model.loops.size(); ++i) {
    const tuning::FrequencyResponse response(model.loops[i].loop);
    s << "$loop" << i << " << EOD\n";
    double previous = 0.0, offset = 0.0;
    for (size_t k = 0; k < w.size(); ++k) {
      const std::complex<double> l = response.At(w[k]);
      double phase = std::arg(l) * 180.0 / std::numbers::pi;
      if (k > 0) {  // unwrap
        while (phase + offset - previous > 180.0) offset -= 360.0;
        while (phase + offset - previous < -180.0) offset += 360.0;
      }
      previous = phase + offset;
      s << w[k] << " " << 20.0 * std::log10(std::abs(l)) << " " << previous << " " << l.real() << " " << l.imag() << "\n";
    }
    s << "EOD\n";
  }
  return s.str();
}

std::string PlotAll(const tuning::ClosedLoopModel& model, int column_x, int column_y, const char* extra = "") {
  std::ostringstream s;
  s << "plot ";
  for (size_t i = 0; i < model.loops.size(); ++i)
    s << (i ? ", " : "") << "$loop" << i << " using " << column_x << ":" << column_y << " with lines lw 1.5 title "
      << GnuplotString(model.loops[i].name);
  s << extra << "\n";
  return s.str();
}

}  // namespace

bool PlotAnalysis(const tuning::ClosedLoopModel& model, const tuning::PointAnalysis& analysis,
                  const std::filesystem::path& png, std::string* why) {
  std::ostringstream s;
  s << LoopBlocks(model) << "$poles << EOD\n";
  for (const tuning::Mode& m : analysis.modes.modes) s << m.z.real() << " " << m.z.imag() << "\n";
  s << "EOD\n"
    << "set terminal pngcairo size 1600,1200 font ',10'\nset output " << GnuplotPath(png) << "\n"
    << "set multiplot layout 2,2 title " << GnuplotString("loop transfers L at hover, each loop broken in turn (" +
                                                            model.point + "); closed-loop poles")
    << "\nset linetype 9 lc rgb '#8c564b'\nset linetype 10 lc rgb '#17becf'\n"  // 9 loops: no colour twice
    << "set grid\nset key outside right top\nset logscale x\nset autoscale xfix\n"
    << "set xlabel 'frequency (rad/s)'\n"  // the grid's own ends: up to the Nyquist frequency pi / T_s
    << "set ylabel '|L| (dB)'\nset title 'Bode magnitude (0 dB: gain crossover)'\n"
    << PlotAll(model, 1, 2, ", 0 with lines dt 2 lc 'black' notitle")
    << "set ylabel 'phase of L (deg)'\nset title 'Bode phase (-180 deg + 360 k: phase crossover)'\n"
    << PlotAll(model, 1, 3, ", -180 with lines dt 2 lc 'black' notitle")
    << "unset logscale x\nset xrange [-3:2]\nset yrange [-2.5:2.5]\nset size ratio -1\n"
    << "set xlabel 'Re L'\nset ylabel 'Im L'\nset title 'Nyquist near the critical point -1'\n"
    << "set parametric\nset trange [0:2*pi]\n"
    << PlotAll(model, 4, 5, ", cos(t), sin(t) with lines dt 3 lc 'gray' title 'unit circle', "
                            "'+' using (-1):(0) with points pt 2 ps 2 lc 'red' title '-1'")
    << "set xrange [-1.1:1.1]\nset yrange [-1.1:1.1]\nset xlabel 'Re z'\nset ylabel 'Im z'\n"
    << "set title 'closed-loop eigenvalues (stable inside the unit circle)'\n"
    << "plot cos(t), sin(t) with lines lc 'black' title 'unit circle', $poles using 1:2 with points pt 7 ps 1 "
       "title 'poles'\n"
    << "unset multiplot\n";
  return RunGnuplot(s.str(), png, why);
}

}  // namespace sera::toolbox
