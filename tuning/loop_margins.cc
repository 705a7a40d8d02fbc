#include "sera/tuning/loop_margins.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <numbers>
#include <stdexcept>
#include <string>

#include <Eigen/Eigenvalues>

namespace sera::tuning {
namespace {

using Complex = std::complex<double>;
constexpr double kPi = std::numbers::pi;

// Solves (z I - H) y = b for upper Hessenberg H: elimination of the one
// subdiagonal entry per column with row pivoting, then back substitution.
// Returns false where z I - H is singular (z is an eigenvalue).
bool SolveShiftedHessenberg(const Eigen::MatrixXd& h, Complex z, const Eigen::VectorXd& b, Eigen::VectorXcd* y) {
  const int n = static_cast<int>(h.rows());
  Eigen::MatrixXcd m = -h.cast<Complex>();
  m.diagonal().array() += z;
  *y = b.cast<Complex>();
  for (int j = 0; j + 1 < n; ++j) {
    if (std::abs(m(j + 1, j)) > std::abs(m(j, j))) {
      m.row(j).tail(n - j).swap(m.row(j + 1).tail(n - j));
      std::swap((*y)[j], (*y)[j + 1]);
    }
    if (m(j, j) == 0.0) return false;
    const Complex l = m(j + 1, j) / m(j, j);
    m.row(j + 1).tail(n - j - 1) -= l * m.row(j).tail(n - j - 1);
    (*y)[j + 1] -= l * (*y)[j];
  }
  for (int j = n - 1; j >= 0; --j) {
    if (m(j, j) == 0.0) return false;
    const Complex above = (m.row(j).tail(n - j - 1) * y->tail(n - j - 1)).value();  // no conjugation
    (*y)[j] = ((*y)[j] - above) / m(j, j);
  }
  return true;
}

// Bisection on [lo, hi] (log frequency) for a sign change of f.
double Bisect(const std::function<double(double)>& f, double lo, double hi) {
  double f_lo = f(lo);
  for (int i = 0; i < 60 && hi - lo > 1e-13 * hi; ++i) {
    const double mid = std::sqrt(lo * hi);
    const double f_mid = f(mid);
    if ((f_mid < 0.0) == (f_lo < 0.0)) {
      lo = mid;
      f_lo = f_mid;
    } else {
      hi = mid;
    }
  }
  return std::sqrt(lo * hi);
}

// Golden-section search for the largest g on [lo, hi] (log frequency).
double MaximiseOn(const std::function<double(double)>& g, double lo, double hi) {
  const double r = (std::sqrt(5.0) - 1.0) / 2.0;
  double a = std::log(lo), b = std::log(hi);
  double x1 = b - r * (b - a), x2 = a + r * (b - a);
  double g1 = g(std::exp(x1)), g2 = g(std::exp(x2));
  for (int i = 0; i < 60 && b - a > 1e-12; ++i) {
    if (g1 < g2) {
      a = x1, x1 = x2, g1 = g2;
      x2 = a + r * (b - a), g2 = g(std::exp(x2));
    } else {
      b = x2, x2 = x1, g2 = g1;
      x1 = b - r * (b - a), g1 = g(std::exp(x1));
    }
  }
  return std::exp((a + b) / 2.0);
}

double PhaseMarginDeg(Complex l) {
  double pm = 180.0 + std::arg(l) * 180.0 / kPi;  // arg in (-180, 180]: pm in (0, 360]
  if (pm > 180.0) pm -= 360.0;
  return pm;
}

void Check(const DiscreteSiso& s) {
  const auto n = s.a.rows();
  if (s.a.cols() != n || s.b.size() != n || s.c.size() != n)
    throw std::invalid_argument("loop margins: A, B and C must be n x n, n and 1 x n");
  if (!(s.sample_time_s > 0.0) || !std::isfinite(s.sample_time_s))
    throw std::invalid_argument("loop margins: sample time must be > 0");
  if (!s.a.allFinite() || !s.b.allFinite() || !s.c.allFinite() || !std::isfinite(s.d))
    throw std::invalid_argument("loop margins: the loop has a non-finite entry");
}

}  // namespace

FrequencyResponse::FrequencyResponse(const DiscreteSiso& loop) : d_(loop.d), sample_time_s_(loop.sample_time_s) {
  Check(loop);
  if (loop.a.rows() == 0) return;
  Eigen::HessenbergDecomposition<Eigen::MatrixXd> hess(loop.a);
  h_ = hess.matrixH();
  const Eigen::MatrixXd q = hess.matrixQ();
  b_ = q.transpose() * loop.b;
  c_ = loop.c * q;
}

double FrequencyResponse::nyquist_rad_s() const { return kPi / sample_time_s_; }

Complex FrequencyResponse::At(double omega) const {
  if (h_.rows() == 0) return d_;
  const Complex z = std::polar(1.0, omega * sample_time_s_);
  Eigen::VectorXcd y;
  if (!SolveShiftedHessenberg(h_, z, b_, &y)) return Complex(std::numeric_limits<double>::infinity(), 0.0);
  return (c_.cast<Complex>() * y).value() + Complex(d_, 0.0);
}

std::vector<double> FrequencyGrid(double sample_time_s, const MarginOptions& options) {
  const double hi = kPi / sample_time_s;
  const double lo = std::min(options.min_frequency_rad_s, hi / 10.0);
  const int n = std::max(options.grid_points, 2);
  std::vector<double> w(n);
  for (int i = 0; i < n; ++i) w[i] = lo * std::pow(hi / lo, static_cast<double>(i) / (n - 1));
  w.back() = hi;
  return w;
}

namespace {
// The grid of FrequencyGrid plus the frequencies of the loop's lightly
// damped poles, then bisected wherever L turns by more than 15 degrees or
// changes its size by more than a third between neighbours, so that no
// crossing between two grid points goes unseen.
void SampleAdaptively(const FrequencyResponse& response, const DiscreteSiso& loop, const MarginOptions& options,
                      std::vector<double>* w, std::vector<Complex>* l) {
  *w = FrequencyGrid(loop.sample_time_s, options);
  const double lo = w->front(), hi = w->back();
  if (loop.a.rows() > 0) {
    const Eigen::EigenSolver<Eigen::MatrixXd> poles(loop.a, false);
    for (int i = 0; i < loop.a.rows(); ++i) {
      const Complex z = poles.eigenvalues()[i];
      const double omega = std::abs(std::arg(z)) / loop.sample_time_s;
      const double width = std::max(std::abs(1.0 - std::abs(z)), 1e-6);
      for (double f : {1.0 - width, 1.0, 1.0 + width})
        if (omega * f > lo && omega * f < hi) w->push_back(omega * f);
    }
    std::sort(w->begin(), w->end());
  }
  l->resize(w->size());
  for (size_t i = 0; i < w->size(); ++i) (*l)[i] = response.At((*w)[i]);
  constexpr size_t kMaxPoints = 20000;
  for (int pass = 0; pass < 12 && w->size() < kMaxPoints; ++pass) {
    std::vector<double> w_next = {w->front()};
    std::vector<Complex> l_next = {l->front()};
    bool refined = false;
    for (size_t i = 0; i + 1 < w->size(); ++i) {
      const Complex a = (*l)[i], b = (*l)[i + 1];
      const bool finite = std::isfinite(std::abs(a)) && std::isfinite(std::abs(b)) && std::abs(a) > 0.0 && std::abs(b) > 0.0;
      const bool coarse = finite && (std::abs(std::arg(b / a)) > 15.0 * kPi / 180.0 ||
                                     std::abs(std::log(std::abs(b) / std::abs(a))) > std::log(4.0 / 3.0));
      if (coarse && (*w)[i + 1] > (*w)[i] * (1.0 + 1e-9) && w->size() + w_next.size() < kMaxPoints) {
        const double mid = std::sqrt((*w)[i] * (*w)[i + 1]);
        w_next.push_back(mid);
        l_next.push_back(response.At(mid));
        refined = true;
      }
      w_next.push_back((*w)[i + 1]);
      l_next.push_back(b);
    }
    w->swap(w_next);
    l->swap(l_next);
    if (!refined) break;
  }
}
}  // namespace

LoopMargins ComputeMargins(const DiscreteSiso& loop, const MarginOptions& options) {
  const FrequencyResponse response(loop);
  std::vector<double> w;
  std::vector<Complex> l;
  SampleAdaptively(response, loop, options, &w, &l);
  auto log_gain = [&](double omega) { return std::log(std::abs(response.At(omega))); };
  auto imag = [&](double omega) { return response.At(omega).imag(); };
  auto sensitivity_gap = [&](double omega) {  // |S - 1/2|
    const Complex li = response.At(omega);
    return std::abs((1.0 - li) / (2.0 * (1.0 + li)));
  };

  LoopMargins m;
  double best_gm = LoopMargins::kInf;
  auto take_phase_crossover = [&](double omega, Complex li) {
    const double gm_db = -20.0 * std::log10(std::abs(li));
    // |L| above 1e6 (a gain cut of over 120 dB): at a pole of L, not a margin anyone can use.
    if (gm_db < -120.0) return;
    if (std::abs(gm_db) < std::abs(best_gm)) best_gm = gm_db, m.gain_margin_db = gm_db, m.phase_crossover_rad_s = omega;
    if (gm_db > 0.0) m.upper_gain_margin_db = std::min(m.upper_gain_margin_db, gm_db);
    if (gm_db < 0.0) m.lower_gain_margin_db = std::max(m.lower_gain_margin_db, gm_db);
  };
  for (size_t i = 0; i + 1 < w.size(); ++i) {
    const Complex a = l[i], b = l[i + 1];
    if (std::isfinite(std::abs(a)) && std::isfinite(std::abs(b)) && (std::abs(a) < 1.0) != (std::abs(b) < 1.0)) {
      const double wc = Bisect(log_gain, w[i], w[i + 1]);
      const Complex lc = response.At(wc);
      const double pm = PhaseMarginDeg(lc);
      if (std::abs(pm) < std::abs(m.phase_margin_deg)) m.phase_margin_deg = pm, m.crossover_rad_s = wc;
      double pm_rad = pm * kPi / 180.0;
      if (pm_rad < 0.0) pm_rad += 2.0 * kPi;
      m.delay_margin_s = std::min(m.delay_margin_s, pm_rad / wc);
    }
    // A phase crossover: Im L changes sign where L is negative (a sign change
    // through a pole, where |L| is unbounded, is not one).
    if ((a.imag() < 0.0) != (b.imag() < 0.0) && (a.real() < 0.0 || b.real() < 0.0)) {
      const double wp = Bisect(imag, w[i], w[i + 1]);
      const Complex lp = response.At(wp);
      if (lp.real() < 0.0 && std::abs(lp.imag()) <= 1e-6 * std::abs(lp)) take_phase_crossover(wp, lp);
    }
  }
  // At w = 0 (z = 1) and at the Nyquist frequency L is real: a finite
  // negative value there is a phase crossover too (allmargin counts both).
  const Complex l_dc = response.At(0.0);
  if (std::isfinite(l_dc.real()) && l_dc.real() < 0.0) take_phase_crossover(0.0, l_dc);
  if (l.back().real() < 0.0 && std::isfinite(l.back().real())) take_phase_crossover(w.back(), l.back());

  // The disk margin: the peak of |S - 1/2| on the grid, refined around it.
  w.insert(w.begin(), 0.0);
  l.insert(l.begin(), l_dc);
  size_t peak = 0;
  std::vector<double> gap(w.size());
  for (size_t i = 0; i < w.size(); ++i) {
    gap[i] = sensitivity_gap(w[i]);
    if (!(gap[i] <= gap[peak])) peak = i;  // NaN (L = -1 exactly) wins
  }
  double w_peak = w[peak], gap_peak = gap[peak];
  if (std::isfinite(gap_peak)) {
    const double lo = std::max(w[peak == 0 ? 0 : peak - 1], w[1] * 1e-3), hi = w[std::min(peak + 1, w.size() - 1)];
    const double refined = MaximiseOn(sensitivity_gap, lo, hi);
    if (sensitivity_gap(refined) > gap_peak) w_peak = refined, gap_peak = sensitivity_gap(refined);
  }
  m.disk_frequency_rad_s = w_peak;
  m.disk_margin = std::isfinite(gap_peak) ? 1.0 / gap_peak : 0.0;
  const double alpha = m.disk_margin;
  m.disk_gain_margin_db = alpha >= 2.0 ? LoopMargins::kInf : 20.0 * std::log10((2.0 + alpha) / (2.0 - alpha));
  m.disk_phase_margin_deg = 2.0 * std::atan(alpha / 2.0) * 180.0 / kPi;
  return m;
}

}  // namespace sera::tuning
