#pragma once
// What a control engineer reads before flying a gain set: the sampled closed
// loop's eigenvalues (stability, the slowest and the least damped mode) and
// every loop's gain, phase, delay and disk margins, at each operating point
// of tuning/closed_loop_linearization.h.
//
// A discrete eigenvalue z maps to s = ln(z) / T_s: natural frequency
// omega_n = |s|, damping zeta = -Re(s) / |s|, time constant -T_s / ln|z|.
// The slowest mode has the largest |z| (the spectral radius); the least
// damped the smallest zeta.
//
//   ClosedLoopAnalyser analyser(plant, {}, plant, pid_options, scenario);
//   std::vector<PointAnalysis> a = analyser.Analyse(PidGains::Named("set4", 3));
//   a[0].modes.stable, a[0].loops[0].margins.gain_margin_db

#include <complex>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include "sera/tuning/closed_loop_linearization.h"
#include "sera/tuning/loop_margins.h"

namespace sera::tuning {

struct Mode {
  std::complex<double> z;  ///< the discrete eigenvalue
  double magnitude = 0.0;
  double damping = 1.0;                  ///< zeta; 1 for z = 0
  double natural_frequency_rad_s = 0.0;  ///< omega_n; inf for z = 0
  double time_constant_s = 0.0;          ///< -T_s / ln|z|; inf for |z| >= 1
  double doubling_time_s = 0.0;          ///< T_s ln 2 / ln|z| for |z| > 1 (it grows); inf otherwise
  /// With MarginDetail::kFull: the state with the largest entry of the mode's
  /// eigenvector (ClosedLoopModel::states; units differ between states, so a
  /// pointer to where the mode lives, not a measure); empty otherwise.
  std::string dominant_state;
};

struct ModeSummary {
  bool stable = false;  ///< spectral radius < 1
  double spectral_radius = 0.0;
  Mode slowest, least_damped;
  std::vector<Mode> modes;  ///< every eigenvalue, largest |z| first
};

/// Throws std::invalid_argument for a non-square or non-finite matrix.
ModeSummary AnalyseModes(const Eigen::MatrixXd& a, double sample_time_s);

struct LoopAnalysis {
  std::string name;
  LoopMargins margins;
};

struct PointAnalysis {
  std::string point;
  double t_s = 0.0;
  bool trim_saturated = false;
  ModeSummary modes;
  std::vector<LoopAnalysis> loops;  ///< empty when margins were not asked for
};

/// kNone: the modes only; kDisk: also every loop's disk margin (all the
/// margins goal needs; DiskMargins); kFull: every margin (ComputeMargins).
enum class MarginDetail { kNone, kDisk, kFull };

PointAnalysis AnalysePoint(const ClosedLoopModel& model, MarginDetail detail, const MarginOptions& options = {});

/// Every loop's disk margin at once from the closed loop: breaking loop i,
/// L_i = c_i (zI - A_i)^-1 b_i with A_i - b_i c_i = A, so its sensitivity is
/// S_i = 1 / (1 + L_i) = 1 - c_i (zI - A)^-1 b_i (the matrix inversion
/// lemma), evaluated in A's eigenbasis in O(n) per frequency. The peak of
/// |S_i - 1/2| is sought on a logarithmic grid plus the closed-loop poles'
/// frequencies, refined around the largest values. Falls back to
/// ComputeMargins where A's eigenvectors are ill-conditioned. Same order as
/// model.loops; agrees with ComputeMargins(loop).disk_margin.
std::vector<double> DiskMargins(const ClosedLoopModel& model);
/// The same with the closed loop's decomposition already made (with its eigenvectors).
std::vector<double> DiskMargins(const ClosedLoopModel& model, const Eigen::EigenSolver<Eigen::MatrixXd>& eigen);

class ClosedLoopAnalyser {
 public:
  /// One linearizer per operating point (AnalysisPoints of the scenario).
  ClosedLoopAnalyser(const models::AerialManipulatorParameters& plant, const PlantOptions& plant_options,
                     const models::AerialManipulatorParameters& nominal, const CascadedPidOptions& controller_options,
                     const Scenario& scenario);
  std::vector<PointAnalysis> Analyse(const PidGains& gains, MarginDetail detail = MarginDetail::kFull,
                                     const MarginOptions& options = {}) const;
  const std::vector<ClosedLoopLinearizer>& linearizers() const { return linearizers_; }

 private:
  std::vector<ClosedLoopLinearizer> linearizers_;
};

}  // namespace sera::tuning
