#include "toolbox/tuning_plots.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

#include "toolbox/atomic_file.h"
#include "toolbox/gnuplot.h"

namespace sera::toolbox {

bool WriteTuningPlots(const TuningPlotInput& in, std::string* why) {
  if (!GnuplotAvailable()) {
    if (why) *why = "gnuplot is not installed (apt-get install gnuplot-nox)";
    return false;
  }
  std::ostringstream front;
  front << "# g1 g2\n";
  for (int k = 0; k < in.front.cols(); ++k) front << in.front(0, k) << " " << in.front(1, k) << "\n";
  ReplaceFileAtomically(in.out_dir / "pareto_plot.dat", front.str());

  std::ostringstream script;
  script << "set terminal pngcairo size 900,650\nset output " << GnuplotString((in.out_dir / "pareto.png").string()) << "\n"
         << "set title 'Pareto front: tracking error G1 vs control rate G2'\n"
         << "set xlabel 'G1 (sum of squared errors, m and deg)'\nset ylabel 'G2 (control rate, N^2, (N m)^2)'\n"
         << "set logscale xy\nset grid\nset key outside right\n$marks << EOD\n";
  auto mark = [&](const std::string& label, double g1, double g2) {
    script << g1 << " " << g2 << " " << GnuplotDataLabel(label) << "\n";
  };
  mark("A (min G1)", in.front(0, in.point_a), in.front(1, in.point_a));
  mark("B (min G2)", in.front(0, in.point_b), in.front(1, in.point_b));
  mark("knee", in.front(0, in.knee), in.front(1, in.knee));
  for (const auto& [label, f] : in.marks) mark(label, f[0], f[1]);
  script << "EOD\nplot " << GnuplotString((in.out_dir / "pareto_plot.dat").string())
         << " using 1:2 with points pt 7 ps 1 lc rgb '#3060a0' title 'front', "
         << "$marks using 1:2 with points pt 5 ps 1.6 lc rgb '#c03020' notitle, "
         << "$marks using 1:2:3 with labels offset 1,1 left notitle\n";
  if (!RunGnuplot(script.str(), in.out_dir / "pareto.png", why)) return false;

  // Responses: one data block per gain set: t, eta_i (deg), x, y.
  std::ostringstream data;
  for (const auto& [label, result] : in.responses) {
    const auto& tr = result->trajectory;
    data << "# " << label << "\n";
    for (int k = 0; k < tr.size(); ++k) {
      data << tr.t[k];
      for (int c = 6; c < tr.q.cols(); ++c) data << " " << tr.q(k, c) * 180.0 / std::numbers::pi;
      data << " " << tr.q(k, 0) << " " << tr.q(k, 1) << "\n";
    }
    data << "\n\n";
  }
  data << "# reference circle\n";
  for (int k = 0; k <= 200; ++k) {
    const double a = 2.0 * std::numbers::pi * k / 200;
    data << 0;
    for (int c = 6; c < (in.responses.empty() ? 6 : in.responses[0].second->trajectory.q.cols()); ++c) data << " 0";
    data << " " << std::sin(a) << " " << std::cos(a) << "\n";
  }
  ReplaceFileAtomically(in.out_dir / "responses_plot.dat", data.str());
  const int links = in.responses.empty() ? 0 : static_cast<int>(in.responses[0].second->trajectory.q.cols()) - 6;
  std::ostringstream r;
  const std::string file = (in.out_dir / "responses_plot.dat").string();
  // Joint angles stacked on the left, the path on the right (equal axes).
  r << "set terminal pngcairo size 1500," << std::max(600, 260 * links) << "\nset output "
    << GnuplotString((in.out_dir / "responses.png").string()) << "\nset multiplot\nset grid\nset key top right\n";
  for (int i = 0; i < links; ++i) {
    r << "set origin 0," << 1.0 - (i + 1.0) / links << "\nset size 0.62," << 1.0 / links
      << "\nset title 'link " << i + 1 << " joint angle'\nset xlabel 't (s)'\nset ylabel 'eta_" << i + 1
      << " (deg)'\nset yrange [-180:180]\nplot ";
    for (size_t b = 0; b < in.responses.size(); ++b)
      r << (b ? ", " : "") << GnuplotString(file) << " index " << b << " using 1:" << 2 + i << " with lines lw 2 title "
        << GnuplotString(in.responses[b].first);
    r << "\n";
  }
  r << "set origin 0.62,0.1\nset size 0.38,0.8\nset size ratio -1\nset autoscale y\n"
    << "set xrange [-2.5:2.5]\nset yrange [-2.5:2.5]\n"
    << "set title 'quadrotor path (dashed: reference)'\nset xlabel 'x (m)'\nset ylabel 'y (m)'\nplot ";
  for (size_t b = 0; b < in.responses.size(); ++b)
    r << (b ? ", " : "") << GnuplotString(file) << " index " << b << " using " << 2 + links << ":" << 3 + links
      << " with lines lw 2 title " << GnuplotString(in.responses[b].first);
  r << ", " << GnuplotString(file) << " index " << in.responses.size() << " using " << 2 + links << ":" << 3 + links
    << " with lines dt 2 lc rgb 'black' title 'reference'\nunset multiplot\n";
  return RunGnuplot(r.str(), in.out_dir / "responses.png", why);
}

}  // namespace sera::toolbox
