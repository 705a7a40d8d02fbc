#include "sera/toolbox/io/tuning_plots.h"

#include "sera/models/angles.h"
#include <algorithm>
#include <charconv>
#include <initializer_list>
#include <cmath>
#include <future>
#include <limits>
#include <numbers>
#include <sstream>

#include "sera/toolbox/io/gnuplot.h"

namespace sera::toolbox {
namespace {
using models::kRadToDeg;

void Begin(std::ostringstream& script, const std::filesystem::path& png, int width, int height) {
  script << "set terminal pngcairo size " << width << "," << height << " font ',10'\nset output "
         << GnuplotPath(png) << "\n";
}

// The position error axis's lower end (log scale): the decade at or below the
// smallest error drawn (1e-4 m at most), so that a flight tracking to within
// 0.1 mm stays on the picture instead of sinking under its floor; never below 1e-7 m.
// Each value and a space, as `std::ostream << double` writes it (%g, six
// digits) at a fraction of its cost: the data blocks hold some 10^5 values.
void AppendFields(std::string& line, std::initializer_list<double> values) {
  for (const double v : values) {
    char field[32];
    const std::to_chars_result r = std::to_chars(field, field + sizeof field, v, std::chars_format::general, 6);
    line.append(field, r.ptr);
    line += ' ';
  }
}

double ErrorAxisFloor(double smallest_error) {
  return std::pow(10.0, std::floor(std::log10(std::clamp(smallest_error, 1e-7, 1e-4))));
}

// The smallest and largest of the values added, as a gnuplot range with a
// tenth of the span (at least `least`) either side.
struct AxisRange {
  double lo = std::numeric_limits<double>::infinity(), hi = -std::numeric_limits<double>::infinity();
  void Add(double v) {
    if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
  }
  std::string Padded(double least) const {
    if (!(lo <= hi)) return "[*:*]";
    const double pad = 0.1 * std::max(hi - lo, least);
    if (!std::isfinite(lo - pad) || !std::isfinite(hi + pad)) return "[*:*]";
    std::ostringstream range;
    range << "[" << lo - pad << ":" << hi + pad << "]";
    return range.str();
  }
};

// " (diverged at 10.9 s)" after a response's name when its flight ended early.
std::string EndOfFlight(const tuning::SimulationResult& r) {
  if (r.status == tuning::SimulationStatus::kCompleted) return "";
  std::ostringstream end;
  end.setf(std::ios::fixed);
  end.precision(1);
  end << " (" << (r.status == tuning::SimulationStatus::kDiverged ? "diverged" : "integrator failed");
  if (r.diverged_at_s) end << " at " << *r.diverged_at_s << " s";
  end << ")";
  return end.str();
}

}  // namespace

bool WriteTuningPlots(const TuningPlotInput& in, std::string* why, GnuplotSession* gnuplot) {
  if (!GnuplotAvailable()) {
    if (why) *why = "gnuplot is not installed (apt-get install gnuplot-nox)";
    return false;
  }
  const int m = in.objective_names.size();
  std::ostringstream s;
  Begin(s, in.out_dir / "pareto.png", 1000, 720);
  auto name = [&](int i) { return in.objective_names[i]; };
  const bool three = m >= 3;
  s << "set title " << GnuplotString("Pareto front: " + name(0) + " vs " + (m > 1 ? name(1) : name(0)) +
                                      (three ? " (colour: " + name(2) + ")" : "") + "; diverged rows not drawn")
    << "\nset xlabel " << GnuplotString(name(0)) << "\nset ylabel " << GnuplotString(m > 1 ? name(1) : name(0))
    << "\nset logscale xy\nset grid\nset key outside right top\nset termoption noenhanced\n"
    // A margin inside the axes, so that points at the range's edge (A, B) and
    // their labels stay clear of the border and the title.
    << "set offsets graph 0.05, graph 0.05, graph 0.08, graph 0.05\n";
  if (three) s << "set palette rgbformulae 33,13,10\nset cblabel " << GnuplotString(name(2)) << "\n";
  const int y = m > 1 ? 1 : 0;
  auto row = [&](std::ostringstream& d, const Eigen::VectorXd& f) {
    d << f[0] << " " << f[y] << " " << (three ? f[2] : 0.0) << "\n";
  };
  std::ostringstream feasible, other;
  for (size_t k = 0; k < in.front.size(); ++k) {
    if (!in.front_flies[k]) continue;
    row(in.front_feasible[k] ? feasible : other, in.front[k]);
  }
  s << "$feasible << EOD\n" << feasible.str() << "EOD\n$other << EOD\n" << other.str() << "EOD\n";
  struct Marker {
    std::string label;
    int point_type;
    const char* colour;
    const Eigen::VectorXd* f;
    // Where the label sits: up and right, or down and left for the knee, in
    // the empty region below the front, clear of the start gains and the
    // manual sets, which lie above it.
    const char* label_offset = "offset 1.2,0.8 left";
  };
  std::vector<Marker> markers;
  // Filled where the set meets every hard goal, hollow where it misses one,
  // as the front's points (gnuplot's point type n+1 is type n filled).
  auto shape = [](int hollow, bool meets) { return meets ? hollow + 1 : hollow; };
  auto row_meets = [&](int k) { return static_cast<bool>(in.front_feasible[k]); };
  if (in.point_a >= 0)
    markers.push_back({"A (least " + name(0) + ")", shape(8, row_meets(in.point_a)), "#c03020", &in.front[in.point_a]});
  if (in.point_b >= 0 && m > 1)
    markers.push_back({"B (least " + name(1) + ")", shape(10, row_meets(in.point_b)), "#208020", &in.front[in.point_b]});
  if (in.knee >= 0)
    markers.push_back({"knee", shape(4, row_meets(in.knee)), "#000000", &in.front[in.knee], "offset -1.2,-0.8 right"});
  // The manual sets' shapes: diamond and pentagon (hollow, filled by shape),
  // then an asterisk and a plus, which have no filled form.
  struct ManualShape {
    int point_type;
    bool fillable;
  };
  const ManualShape manual_shapes[] = {{12, true}, {14, true}, {3, false}, {1, false}};
  std::vector<std::string> not_drawn;
  for (size_t i = 0; i < in.marks.size(); ++i) {
    if (!in.marks[i].flies) {
      not_drawn.push_back(in.marks[i].label);
      continue;
    }
    const bool meets = in.marks[i].meets_hard_goals;
    if (in.marks[i].label == "config gains") {  // the gains the run started from
      markers.push_back({"config gains (start)", shape(12, meets), "#8000a0", &in.marks[i].objectives});
      continue;
    }
    const ManualShape& manual = manual_shapes[i % 4];
    markers.push_back({"manual " + in.marks[i].label, manual.fillable ? shape(manual.point_type, meets) : manual.point_type,
                       "#806000", &in.marks[i].objectives});
  }
  for (size_t i = 0; i < markers.size(); ++i) {
    s << "$mark" << i << " << EOD\n";
    row(s, *markers[i].f);
    s << "EOD\n";
  }
  if (!not_drawn.empty()) {
    std::string list;
    for (const auto& n : not_drawn) list += (list.empty() ? "" : ", ") + n;
    s << "set label 1 " << GnuplotString("diverged, not drawn: " + list) << " at graph 0.02, graph 0.04\n";
  }
  s << "plot ";
  const char* colour = three ? "palette" : "rgb '#3060a0'";
  const char* using_cols = three ? "1:2:3" : "1:2";
  // An empty block is left out of the plot (gnuplot would warn of it
  // whenever the script runs): a front that meets every hard goal has no
  // hollow points. The knee's marker keeps the list non-empty.
  const char* separator = "";
  if (!feasible.str().empty()) {
    s << "$feasible using " << using_cols << " with points pt 7 ps 1.1 lc " << colour << " title 'front: meets every hard goal'";
    separator = ", ";
  }
  if (!other.str().empty()) {
    s << separator << "$other using " << using_cols << " with points pt 6 ps 1.1 lc " << colour << " title 'front: misses a hard goal'";
    separator = ", ";
  }
  for (size_t i = 0; i < markers.size(); ++i, separator = ", ") {
    s << separator << "$mark" << i << " using 1:2 with points pt " << markers[i].point_type << " ps 2.2 lc rgb '"
      << markers[i].colour << "' title " << GnuplotString(markers[i].label);
    s << ", $mark" << i << " using 1:2:(" << GnuplotString(markers[i].label) << ") with labels " << markers[i].label_offset << " notitle";
  }
  s << "\n";
  // The responses' script is written while the front is drawn (the last
  // serial part of a tune); each picture reports its own failure.
  std::string responses_why;
  auto responses = std::async(std::launch::async, [&] {
    return WriteResponsesPlot(in.out_dir / "responses.png", in.responses, &responses_why, in.rotor_band, gnuplot);
  });
  const bool front_drawn =
      gnuplot != nullptr ? gnuplot->Draw(s.str(), in.out_dir / "pareto.png", why) : RunGnuplot(s.str(), in.out_dir / "pareto.png", why);
  const bool responses_drawn = responses.get();
  if (!front_drawn) return false;
  if (why) *why = responses_why.empty() ? *why : (why->empty() ? responses_why : *why + "; " + responses_why);
  return responses_drawn;
}

bool WriteResponsesPlot(const std::filesystem::path& png,
                        const std::vector<std::pair<std::string, const tuning::SimulationResult*>>& responses,
                        std::string* why, std::optional<std::pair<double, double>> band, GnuplotSession* gnuplot) {
  if (!GnuplotAvailable()) {
    if (why) *why = "gnuplot is not installed (apt-get install gnuplot-nox)";
    return false;
  }
  if (responses.empty()) {
    if (why) *why = "no response to draw";
    return false;
  }
  for (const auto& response : responses) {
    if (response.second->trajectory.size() == 0) {  // stopped before its first sample
      if (why) *why = "'" + response.first + "' has no sample to draw";
      return false;
    }
  }
  const tuning::Trajectory& first = responses.front().second->trajectory;
  const int links = static_cast<int>(first.q.cols()) - 6;
  // The flights that completed set the axes (a diverging one leaves the
  // window, its key saying when it diverged); all of them when none did.
  const bool any_completed = std::any_of(responses.begin(), responses.end(), [](const auto& r) {
    return r.second->status == tuning::SimulationStatus::kCompleted;
  });
  std::vector<std::string> label;
  // Each block: t |e_p| z z_ref x y eta_1..n eta_ref_1..n (deg).
  std::string data;
  std::vector<double> spread(links, 5.0);  // deg either side of the target
  AxisRange z_axis, x_axis, y_axis;
  double smallest_error = 1e-4;  // of every response: the error axis's floor
  for (size_t b = 0; b < responses.size(); ++b) {
    const tuning::SimulationResult& r = *responses[b].second;
    label.push_back(responses[b].first + EndOfFlight(r));
    const bool sets_axes = r.status == tuning::SimulationStatus::kCompleted || !any_completed;
    const tuning::Trajectory& tr = r.trajectory;
    data += "$r" + std::to_string(b) + " << EOD\n";
    for (int k = 0; k < tr.size(); ++k) {
      const double error = (tr.reference.row(k).head<3>() - tr.q.row(k).head<3>()).norm();
      if (error > 0.0) smallest_error = std::min(smallest_error, error);
      AppendFields(data, {tr.t[k], error, tr.q(k, 2), tr.reference(k, 2), tr.q(k, 0), tr.q(k, 1), tr.reference(k, 0),
                          tr.reference(k, 1)});
      for (int i = 0; i < links; ++i) AppendFields(data, {tr.q(k, 6 + i) * kRadToDeg});
      for (int i = 0; i < links; ++i) AppendFields(data, {tr.reference(k, 6 + i) * kRadToDeg});
      const bool demanded = tr.demanded_rotor_forces.rows() == tr.size();
      const Eigen::Vector4d f = demanded ? Eigen::Vector4d(tr.demanded_rotor_forces.row(k).transpose())
                                         : Eigen::Vector4d(tr.rotor_forces.row(k).transpose());
      AppendFields(data, {f.minCoeff(), f.maxCoeff()});
      data.back() = '\n';
      if (!sets_axes) continue;
      z_axis.Add(tr.q(k, 2)), z_axis.Add(tr.reference(k, 2));
      x_axis.Add(tr.q(k, 0)), x_axis.Add(tr.reference(k, 0));
      y_axis.Add(tr.q(k, 1)), y_axis.Add(tr.reference(k, 1));
      // Axes centred on the target, wide enough for what happens after the first 5 s.
      if (tr.t[k] >= 5.0)
        for (int i = 0; i < links; ++i)
          spread[i] = std::min(90.0, std::max(spread[i], 1.2 * std::abs(tr.q(k, 6 + i) - tr.reference(k, 6 + i)) * kRadToDeg));
    }
    data += "EOD\n";
  }
  const int panels = 2 + links;  // error, z, joints (left); path (right)
  const double error_floor = ErrorAxisFloor(smallest_error);
  std::ostringstream s;
  Begin(s, png, 1500, std::max(700, 230 * panels));
  // One key, above the first panel in a row (the colours are the same in
  // every panel): no label over a curve, no curve hidden under a key.
  s << data << "set multiplot\nset grid\nset key above horizontal maxcols 8\n";
  const double h = 1.0 / panels;
  auto curves = [&](int column) {
    for (size_t b = 0; b < responses.size(); ++b)
      s << (b ? ", " : "") << "$r" << b << " using 1:" << column << " with lines lw 2 title " << GnuplotString(label[b]);
  };
  s << "set origin 0," << 1 - h << "\nset size 0.62," << h << "\nset title 'position error |p_{ref} - p|'\n"
    << "set xlabel 't (s)'\nset ylabel 'm'\nset logscale y\nset format y '10^{%L}'\nset yrange [" << error_floor << ":*]\nplot ";
  curves(2);
  // The references' dashes, named here for the panels below (no point drawn).
  s << ", 0.1 with lines dt 3 lc rgb 'black' title '0.1 m', 1/0 with lines dt 2 lw 2 lc rgb 'black' title "
       "'reference'\nunset logscale y\nset format y '% h'\nunset key\n";
  s << "set origin 0," << 1 - 2 * h << "\nset size 0.62," << h << "\nset title 'altitude z'\nset ylabel 'z (m)'\nset yrange " << z_axis.Padded(0.2) << "\nplot ";
  curves(3);
  s << ", $r0 using 1:4 with lines dt 2 lw 2 lc rgb 'black' title 'reference'\n";
  for (int i = 0; i < links; ++i) {
    const double target = first.reference(first.size() - 1, 6 + i) * kRadToDeg;
    s << "set origin 0," << 1 - (3 + i) * h << "\nset size 0.62," << h << "\nset title 'joint " << i + 1
      << " (axis: target +- " << std::lround(spread[i]) << " deg)'\nset ylabel 'eta_" << i + 1 << " (deg)'\nset yrange ["
      << target - spread[i] << ":" << target + spread[i] << "]\nplot ";
    curves(9 + i);
    s << ", $r0 using 1:" << 9 + links + i << " with lines dt 2 lw 2 lc rgb 'black' title 'reference'\n";
  }
  // Right: the demanded rotor forces (lowest and highest of the four at each
  // sample) against the band, then the path.
  const int fmin = 9 + 2 * links, fmax = 10 + 2 * links;
  s << "set origin 0.62,0.62\nset size 0.38,0.36\nset key above horizontal maxcols 2\n"
    << "set title 'demanded rotor forces (lowest, highest of 4)'\n"
    << "set xlabel 't (s)'\nset ylabel 'N'\n";
  // The band with half its width either side: a diverging response leaves
  // the window instead of squeezing the others into a line.
  if (band) {
    // Wide enough for every response that completed its flight.
    const double span = band->second - band->first;
    double lo = band->first - 0.5 * span, hi = band->second + 0.5 * span;
    for (const auto& response : responses) {
      const tuning::SimulationResult& r = *response.second;
      if (r.status != tuning::SimulationStatus::kCompleted) continue;
      if (r.metrics.min_demanded_rotor_force_n) lo = std::min(lo, *r.metrics.min_demanded_rotor_force_n - 0.05 * span);
      if (r.metrics.max_demanded_rotor_force_n) hi = std::max(hi, *r.metrics.max_demanded_rotor_force_n + 0.05 * span);
    }
    s << "set yrange [" << lo << ":" << hi << "]\n";
  } else {
    s << "set autoscale y\n";
  }
  s << "plot ";
  // The first response (the knee) drawn last, on top of the others.
  for (size_t b = responses.size(); b-- > 0;)
    s << (b + 1 < responses.size() ? ", " : "") << "$r" << b << " using 1:" << fmin << ":" << fmax
      << " with filledcurves fs transparent solid 0.3 lc " << b + 1 << " title " << GnuplotString(label[b]);
  if (band)
    s << ", " << band->first << " with lines dt 3 lw 2 lc rgb 'red' title 'rotor band', " << band->second
      << " with lines dt 3 lw 2 lc rgb 'red' notitle";
  s << "\n";
  s << "unset key\nset origin 0.62,0.0\nset size 0.38,0.6\nset size ratio -1\nset xrange " << x_axis.Padded(0.2)
    << "\nset yrange " << y_axis.Padded(0.2) << "\n"
    << "set title 'x-y path'\nset xlabel 'x (m)'\nset ylabel 'y (m)'\nplot ";
  for (size_t b = 0; b < responses.size(); ++b)
    s << (b ? ", " : "") << "$r" << b << " using 5:6 with lines lw 2 title " << GnuplotString(label[b]);
  s << ", $r0 using 7:8 with lines dt 2 lw 2 lc rgb 'black' title 'reference'\nunset multiplot\n";
  return gnuplot != nullptr ? gnuplot->Draw(s.str(), png, why) : RunGnuplot(s.str(), png, why);
}

}  // namespace sera::toolbox
