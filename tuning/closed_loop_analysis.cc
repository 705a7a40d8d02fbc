#include "sera/tuning/closed_loop_analysis.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <Eigen/Eigenvalues>

namespace sera::tuning {
namespace {

Mode MakeMode(std::complex<double> z, double sample_time_s) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  Mode m;
  m.z = z;
  m.magnitude = std::abs(z);
  if (m.magnitude < 1e-300) {  // deadbeat: infinitely fast
    m.damping = 1.0, m.natural_frequency_rad_s = kInf, m.time_constant_s = 0.0;
    return m;
  }
  const std::complex<double> s = std::log(z) / sample_time_s;
  m.natural_frequency_rad_s = std::abs(s);
  m.damping = m.natural_frequency_rad_s > 0.0 ? -s.real() / m.natural_frequency_rad_s : -1.0;  // z = 1: not damped
  m.time_constant_s = m.magnitude < 1.0 ? -sample_time_s / std::log(m.magnitude) : kInf;
  return m;
}

}  // namespace

ModeSummary AnalyseModes(const Eigen::MatrixXd& a, double sample_time_s) {
  if (a.rows() != a.cols() || a.rows() == 0) throw std::invalid_argument("modes: expected a non-empty square matrix");
  if (!a.allFinite()) throw std::invalid_argument("modes: the closed-loop matrix has a non-finite entry");
  const Eigen::EigenSolver<Eigen::MatrixXd> solver(a, false);
  if (solver.info() != Eigen::Success) throw std::runtime_error("modes: the eigenvalue iteration did not converge");
  ModeSummary s;
  for (int i = 0; i < a.rows(); ++i) s.modes.push_back(MakeMode(solver.eigenvalues()[i], sample_time_s));
  std::stable_sort(s.modes.begin(), s.modes.end(), [](const Mode& x, const Mode& y) { return x.magnitude > y.magnitude; });
  s.slowest = s.modes.front();
  s.spectral_radius = s.slowest.magnitude;
  s.stable = s.spectral_radius < 1.0;
  s.least_damped = *std::min_element(s.modes.begin(), s.modes.end(),
                                     [](const Mode& x, const Mode& y) { return x.damping < y.damping; });
  return s;
}

PointAnalysis AnalysePoint(const ClosedLoopModel& model, bool with_margins, const MarginOptions& options) {
  PointAnalysis p;
  p.point = model.point;
  p.trim_saturated = model.trim_saturated;
  p.modes = AnalyseModes(model.a, model.sample_time_s);
  if (with_margins)
    for (const LoopModel& loop : model.loops) p.loops.push_back({loop.name, ComputeMargins(loop.loop, options)});
  return p;
}

ClosedLoopAnalyser::ClosedLoopAnalyser(const models::AerialManipulatorParameters& plant,
                                       const PlantOptions& plant_options,
                                       const models::AerialManipulatorParameters& nominal,
                                       const CascadedPidOptions& controller_options, const Scenario& scenario) {
  for (LinearizationPoint& point : AnalysisPoints(scenario, nominal, controller_options))
    linearizers_.emplace_back(plant, plant_options, nominal, controller_options, std::move(point),
                              scenario.sample_time_s);
}

std::vector<PointAnalysis> ClosedLoopAnalyser::Analyse(const PidGains& gains, bool with_margins,
                                                       const MarginOptions& options) const {
  std::vector<PointAnalysis> out;
  for (const ClosedLoopLinearizer& l : linearizers_) {
    out.push_back(AnalysePoint(l.Linearize(gains), with_margins, options));
    out.back().t_s = l.point().t_s;
  }
  return out;
}

}  // namespace sera::tuning
