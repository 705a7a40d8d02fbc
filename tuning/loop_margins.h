#pragma once
// Stability margins of a sampled single-input single-output loop, as
// MATLAB's margin, allmargin and diskmargin define them. The loop transfer
// L(z) = C (zI - A)^-1 B + D follows the negative-feedback convention: the
// loop is closed by u = -y, so the closed loop fails where L(e^{jwT}) = -1.
//
//  - gain margin: at a phase crossover (L real and negative, w in (0, pi/T]),
//    the factor 1/|L| the loop gain may be multiplied by before the Nyquist
//    curve passes through -1, in dB; the crossover closest to 0 dB counts
//    (a negative value: the loop fails when its gain falls by that much).
//  - phase margin: at a gain crossover (|L| = 1), 180 deg + arg L wrapped to
//    (-180, 180]; the crossover with the smallest |margin| counts.
//  - delay margin: at each gain crossover, the phase margin (rad, wrapped to
//    [0, 2 pi)) over the crossover frequency; the smallest.
//  - disk margin alpha (balanced, diskmargin's skew sigma = 0):
//    alpha = 1 / max_w |S - 1/2| = 1 / max_w |(1 - L) / (2 (1 + L))|. The
//    loop stays stable for any gain and phase change f of the disk
//    {(1 + d/2) / (1 - d/2) : |d| < alpha}: gain within
//    [(2 - alpha)/(2 + alpha), (2 + alpha)/(2 - alpha)] together with phase
//    within +-2 atan(alpha / 2).
//
// L is evaluated on a logarithmic frequency grid up to the Nyquist frequency
// pi/T (A in Hessenberg form, so each frequency costs O(n^2)), and every
// crossing and the disk margin's peak are refined by bisection. The margins
// describe the loop only when the closed loop is stable; the caller checks.
//
//   DiscreteSiso integrator{A, B, C, 0.0, 0.02};   // K T / (z - 1)
//   LoopMargins m = ComputeMargins(integrator);   // m.gain_margin_db = 20 log10(2 / (K T))

#include <complex>
#include <limits>
#include <vector>

#include <Eigen/Core>

namespace sera::tuning {

struct DiscreteSiso {
  Eigen::MatrixXd a;     ///< n x n
  Eigen::VectorXd b;     ///< n
  Eigen::RowVectorXd c;  ///< n
  double d = 0.0;
  double sample_time_s = 0.02;
};

struct MarginOptions {
  /// Grid points from min_frequency_rad_s to pi / T (logarithmic).
  int grid_points = 400;
  double min_frequency_rad_s = 1e-3;
};

struct LoopMargins {
  static constexpr double kInf = std::numeric_limits<double>::infinity();
  double gain_margin_db = kInf;  ///< +inf: no phase crossover
  /// As allmargin lists them: the smallest gain increase (dB > 0, +inf when
  /// none) and the smallest decrease (dB < 0, -inf when none) that reach a
  /// phase crossover; gain_margin_db is the one of the two nearer 0 dB.
  /// Crossovers where |L| > 1e6 (below -120 dB) are not counted.
  double upper_gain_margin_db = kInf;
  double lower_gain_margin_db = -kInf;
  double phase_crossover_rad_s = std::numeric_limits<double>::quiet_NaN();
  double phase_margin_deg = kInf;  ///< +inf: no gain crossover
  double crossover_rad_s = std::numeric_limits<double>::quiet_NaN();  ///< gain crossover of the phase margin
  double delay_margin_s = kInf;
  double disk_margin = kInf;             ///< alpha; 2 or more: no disk limit below infinite gain
  double disk_gain_margin_db = kInf;     ///< 20 log10((2 + alpha) / (2 - alpha))
  double disk_phase_margin_deg = 180.0;  ///< 2 atan(alpha / 2)
  double disk_frequency_rad_s = std::numeric_limits<double>::quiet_NaN();
};

/// L(e^{jwT}) at any w, in O(n^2) per frequency after one Hessenberg reduction.
class FrequencyResponse {
 public:
  explicit FrequencyResponse(const DiscreteSiso& loop);
  std::complex<double> At(double omega_rad_s) const;
  double sample_time_s() const { return sample_time_s_; }
  double nyquist_rad_s() const;

 private:
  Eigen::MatrixXd h_;                   // Q^T A Q, upper Hessenberg
  Eigen::VectorXd b_;                   // Q^T B
  Eigen::RowVectorXd c_;                // C Q
  double d_ = 0.0, sample_time_s_ = 0.0;
};

/// The logarithmic grid ComputeMargins evaluates (ascending, ends at pi/T).
std::vector<double> FrequencyGrid(double sample_time_s, const MarginOptions& options = {});

/// Throws std::invalid_argument for mismatched sizes, a non-finite entry or
/// T <= 0.
LoopMargins ComputeMargins(const DiscreteSiso& loop, const MarginOptions& options = {});

}  // namespace sera::tuning
