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
    m.damping = 1.0, m.natural_frequency_rad_s = kInf, m.time_constant_s = 0.0, m.doubling_time_s = kInf;
    return m;
  }
  const std::complex<double> s = std::log(z) / sample_time_s;
  m.natural_frequency_rad_s = std::abs(s);
  m.damping = m.natural_frequency_rad_s > 0.0 ? -s.real() / m.natural_frequency_rad_s : -1.0;  // z = 1: not damped
  m.time_constant_s = m.magnitude < 1.0 ? -sample_time_s / std::log(m.magnitude) : kInf;
  m.doubling_time_s = m.magnitude > 1.0 ? sample_time_s * std::log(2.0) / std::log(m.magnitude) : kInf;
  return m;
}

// The closed loop's eigen-decomposition, with the eigenvectors when asked
// (the disk margins and the dominant states need them): one per point.
Eigen::EigenSolver<Eigen::MatrixXd> Decompose(const Eigen::MatrixXd& a, bool with_vectors) {
  if (a.rows() != a.cols() || a.rows() == 0) throw std::invalid_argument("modes: expected a non-empty square matrix");
  if (!a.allFinite()) throw std::invalid_argument("modes: the closed-loop matrix has a non-finite entry");
  Eigen::EigenSolver<Eigen::MatrixXd> solver(a, with_vectors);
  if (solver.info() != Eigen::Success) throw std::runtime_error("modes: the eigenvalue iteration did not converge");
  return solver;
}

ModeSummary ModesOf(const Eigen::EigenSolver<Eigen::MatrixXd>& solver, double sample_time_s) {
  ModeSummary s;
  for (Eigen::Index i = 0; i < solver.eigenvalues().size(); ++i)
    s.modes.push_back(MakeMode(solver.eigenvalues()[i], sample_time_s));
  std::stable_sort(s.modes.begin(), s.modes.end(), [](const Mode& x, const Mode& y) { return x.magnitude > y.magnitude; });
  s.slowest = s.modes.front();
  s.spectral_radius = s.slowest.magnitude;
  s.stable = s.spectral_radius < 1.0;
  s.least_damped = *std::min_element(s.modes.begin(), s.modes.end(),
                                     [](const Mode& x, const Mode& y) { return x.damping < y.damping; });
  return s;
}

}  // namespace

ModeSummary AnalyseModes(const Eigen::MatrixXd& a, double sample_time_s) {
  return ModesOf(Decompose(a, false), sample_time_s);
}

namespace {

// Names the slowest and the least damped mode by their eigenvectors' largest entries.
void NameDominantStates(const ClosedLoopModel& model, const Eigen::EigenSolver<Eigen::MatrixXd>& es, ModeSummary* s) {
  for (Mode* m : {&s->slowest, &s->least_damped}) {
    Eigen::Index nearest = 0;
    for (Eigen::Index i = 1; i < es.eigenvalues().size(); ++i)
      if (std::abs(es.eigenvalues()[i] - m->z) < std::abs(es.eigenvalues()[nearest] - m->z)) nearest = i;
    Eigen::Index largest = 0;
    es.eigenvectors().col(nearest).cwiseAbs().maxCoeff(&largest);
    if (largest < static_cast<Eigen::Index>(model.states.size())) m->dominant_state = model.states[largest];
  }
}

}  // namespace

PointAnalysis AnalysePoint(const ClosedLoopModel& model, MarginDetail detail, const MarginOptions& options) {
  PointAnalysis p;
  p.point = model.point;
  p.trim_saturated = model.trim_saturated;
  const Eigen::EigenSolver<Eigen::MatrixXd> es = Decompose(model.a, detail != MarginDetail::kNone);
  p.modes = ModesOf(es, model.sample_time_s);
  if (detail == MarginDetail::kFull) NameDominantStates(model, es, &p.modes);
  if (detail == MarginDetail::kFull)
    for (const LoopModel& loop : model.loops) p.loops.push_back({loop.name, ComputeMargins(loop.loop, options)});
  if (detail == MarginDetail::kDisk) {
    const std::vector<double> alpha = DiskMargins(model, es);
    for (size_t i = 0; i < model.loops.size(); ++i) {
      LoopMargins m;
      m.disk_margin = alpha[i];
      p.loops.push_back({model.loops[i].name, m});
    }
  }
  return p;
}

namespace {

// |S_i(w) - 1/2| of every loop in the closed loop's eigenbasis.
class ModalSensitivity {
 public:
  ModalSensitivity(const ClosedLoopModel& model, const Eigen::EigenSolver<Eigen::MatrixXd>& es)
      : lambda_(es.eigenvalues()), t_(model.sample_time_s) {
    const Eigen::MatrixXcd v = es.eigenvectors();
    const Eigen::MatrixXcd v_inv = v.inverse();
    residues_.resize(static_cast<Eigen::Index>(model.loops.size()), lambda_.size());
    for (size_t i = 0; i < model.loops.size(); ++i) {
      const DiscreteSiso& l = model.loops[i].loop;
      const Eigen::RowVectorXcd left = l.c.cast<std::complex<double>>() * v;
      const Eigen::VectorXcd right = v_inv * l.b.cast<std::complex<double>>();
      residues_.row(static_cast<Eigen::Index>(i)) = left.cwiseProduct(right.transpose());
    }
    conditioning_ = v.cwiseAbs().colwise().sum().maxCoeff() * v_inv.cwiseAbs().colwise().sum().maxCoeff();
  }
  double conditioning() const { return conditioning_; }
  double Gap(int loop, double omega) const {
    const std::complex<double> z = std::polar(1.0, omega * t_);
    const std::complex<double> s = 1.0 - (residues_.row(loop).transpose().array() / (z - lambda_.array())).sum();
    return std::abs(s - 0.5);
  }

 private:
  Eigen::VectorXcd lambda_;
  Eigen::MatrixXcd residues_;
  double t_, conditioning_ = 0.0;
};

// Golden-section search for the largest |S - 1/2| of one loop on [lo, hi].
double PeakNear(const ModalSensitivity& s, int loop, double lo, double hi) {
  const double r = (std::sqrt(5.0) - 1.0) / 2.0;
  double a = lo, b = hi, x1 = b - r * (b - a), x2 = a + r * (b - a);
  double g1 = s.Gap(loop, x1), g2 = s.Gap(loop, x2);
  for (int i = 0; i < 50 && b - a > 1e-10 * std::max(1.0, b); ++i) {
    if (g1 < g2) a = x1, x1 = x2, g1 = g2, x2 = a + r * (b - a), g2 = s.Gap(loop, x2);
    else b = x2, x2 = x1, g2 = g1, x1 = b - r * (b - a), g1 = s.Gap(loop, x1);
  }
  return std::max({g1, g2, s.Gap(loop, lo), s.Gap(loop, hi)});
}

}  // namespace

std::vector<double> DiskMargins(const ClosedLoopModel& model) { return DiskMargins(model, Decompose(model.a, true)); }

std::vector<double> DiskMargins(const ClosedLoopModel& model, const Eigen::EigenSolver<Eigen::MatrixXd>& es) {
  const ModalSensitivity sensitivity(model, es);
  std::vector<double> alpha;
  if (es.info() != Eigen::Success || !(sensitivity.conditioning() < 1e8)) {
    for (const LoopModel& l : model.loops) alpha.push_back(ComputeMargins(l.loop).disk_margin);
    return alpha;
  }
  MarginOptions coarse;
  coarse.grid_points = 200;
  std::vector<double> w = FrequencyGrid(model.sample_time_s, coarse);
  w.insert(w.begin(), 0.0);
  const double nyquist = w.back();
  for (const std::complex<double>& z : es.eigenvalues()) {  // where S peaks: near its poles
    const double omega = std::abs(std::arg(z)) / model.sample_time_s;
    const double sigma = std::abs(std::log(std::max(std::abs(z), 1e-300))) / model.sample_time_s;
    for (double f : {-1.0, -0.5, 0.0, 0.5, 1.0})
      if (omega + f * sigma > 0.0 && omega + f * sigma < nyquist) w.push_back(omega + f * sigma);
  }
  std::sort(w.begin(), w.end());
  std::vector<double> gap(w.size());
  for (int i = 0; i < static_cast<int>(model.loops.size()); ++i) {
    for (size_t k = 0; k < w.size(); ++k) gap[k] = sensitivity.Gap(i, w[k]);
    // Refine around the three largest local maxima of the grid.
    std::vector<size_t> maxima;
    for (size_t k = 0; k < w.size(); ++k)
      if ((k == 0 || gap[k] >= gap[k - 1]) && (k + 1 == w.size() || gap[k] >= gap[k + 1])) maxima.push_back(k);
    std::sort(maxima.begin(), maxima.end(), [&](size_t a, size_t b) { return gap[a] > gap[b]; });
    double peak = 0.0;
    for (size_t j = 0; j < maxima.size() && j < 3; ++j) {
      const size_t k = maxima[j];
      peak = std::max({peak, gap[k], PeakNear(sensitivity, i, w[k == 0 ? 0 : k - 1], w[std::min(k + 1, w.size() - 1)])});
    }
    alpha.push_back(peak > 0.0 ? 1.0 / peak : LoopMargins::kInf);
  }
  return alpha;
}

ClosedLoopAnalyser::ClosedLoopAnalyser(const models::AerialManipulatorParameters& plant,
                                       const PlantOptions& plant_options,
                                       const models::AerialManipulatorParameters& nominal,
                                       const CascadedPidOptions& controller_options, const Scenario& scenario) {
  for (LinearizationPoint& point : AnalysisPoints(scenario, nominal, controller_options))
    linearizers_.emplace_back(plant, plant_options, nominal, controller_options, std::move(point),
                              scenario.sample_time_s);
}

std::vector<PointAnalysis> ClosedLoopAnalyser::Analyse(const PidGains& gains, MarginDetail detail,
                                                       const MarginOptions& options) const {
  std::vector<PointAnalysis> out;
  for (const ClosedLoopLinearizer& l : linearizers_) {
    out.push_back(AnalysePoint(l.Linearize(gains), detail, options));
    out.back().t_s = l.point().t_s;
  }
  return out;
}

}  // namespace sera::tuning
