#pragma once
// Performance figures of one closed-loop run (seed Tables 5.3–5.6) and the
// tuning objectives G1, G2 of §5.4.2.
//
// G1 = sum_k sum_i e_i(k)^2 over k = 1..K and the 6 + n tracking errors
// (positions in m, angles in degrees; roll and pitch against the cascade's
// phi_d, theta_d). G2 = sum_k sum_j 1/2 (w_j(k) - w_j(k-1))^2 over the applied
// inputs (N, N m). Overshoot per link (deg): for a joint that moves, the
// largest excursion beyond its target in the direction of the move; for one
// whose reference does not change, the largest |deviation|. Settling time:
// the first time after which |error| stays inside max(fraction * |step|,
// min_band). Deviations are taken over the tracking phase, which starts when
// the position error first falls below tracking_threshold_m, at or after
// tracking_from_s (the end of the scenario's approach).
//
// Actuator feasibility, always measured: the demanded and applied rotor-force
// extremes, the time the demand lay outside the airframe's rotor band
// (saturation), the peak |tau_i| per joint, the lowest altitude z, and
// within_rotor_limits (every demanded force inside the band), whether or not
// the plant clips.

#include <optional>
#include <vector>

#include <Eigen/Core>

namespace sera::tuning {

struct MetricsOptions {
  double settling_fraction = 0.02;
  double settling_min_band_deg = 0.5;
  double tracking_threshold_m = 0.1;
  /// Not a user setting: the simulator sets it to the scenario's approach
  /// time, before which the tracking phase cannot start (s).
  double tracking_from_s = 0.0;
  /// Not a user setting: the airframe's rotor band [min, max] (N) the
  /// feasibility figures are measured against, set by the simulator from
  /// the plant's rotor limits (enabled or not); min > max: none.
  double rotor_band_min_n = 0.0;
  double rotor_band_max_n = -1.0;
  bool has_rotor_band() const { return rotor_band_max_n > rotor_band_min_n; }
  bool IsValid(std::string* why) const;
};

/// One row per control sample k = 0..K (fewer when a run diverged).
struct Trajectory {
  std::vector<double> t;
  Eigen::MatrixXd q;             ///< samples x (6 + n) measured coordinates (m, rad)
  Eigen::MatrixXd qd;            ///< samples x (6 + n) measured rates (m/s, rad/s)
  Eigen::MatrixXd reference;     ///< samples x (6 + n): p_ref, phi_d, theta_d, psi_d, eta_ref
  Eigen::MatrixXd w;             ///< samples x (4 + n) applied inputs (N, N m)
  Eigen::MatrixXd rotor_forces;  ///< samples x 4 applied rotor forces (N, after any clipping)
  /// samples x 4 rotor forces the controller demanded (N, before allocation
  /// and clipping); equal to rotor_forces when the plant has no rotor limits.
  Eigen::MatrixXd demanded_rotor_forces;
  int size() const { return static_cast<int>(t.size()); }
};

struct Metrics {
  std::vector<double> overshoot_deg;                   ///< per link
  std::vector<std::optional<double>> settling_time_s;  ///< per link; empty: never settled
  std::optional<double> tracking_starts_s;             ///< empty: never within the threshold
  std::optional<double> max_position_deviation_m;      ///< tracking phase
  std::optional<double> max_attitude_deviation_deg;    ///< tracking phase
  double g1 = 0.0;
  double g2 = 0.0;

  // Raw sums behind normalised objectives and tuning goals, in SI units, so
  // that any per-channel scale can be applied afterwards without re-running.
  /// sum_{k=1..K} e_i(k)^2 per coordinate i (6 + n; m^2, rad^2), roll and pitch
  /// against the cascade's phi_d, theta_d (the errors of G1, before its units).
  std::vector<double> squared_error_sum;
  /// sum_{k=1..K} 1/2 (w_j(k) - w_j(k-1))^2 per input j (4 + n; N^2, N^2 m^2).
  std::vector<double> squared_rate_sum;
  /// K: samples k = 1..K that entered the sums (0 when nothing was flown).
  int summed_samples = 0;
  /// max over the run of max(|phi|, |theta|) (rad); 0 without samples.
  double max_tilt_rad = 0.0;
  /// Extremes of the demanded rotor forces over the run (N); unset without samples.
  std::optional<double> min_demanded_rotor_force_n;
  std::optional<double> max_demanded_rotor_force_n;
  /// Extremes of the applied rotor forces (N); unset when not fed.
  std::optional<double> min_applied_rotor_force_n;
  std::optional<double> max_applied_rotor_force_n;
  /// Time with a demanded force outside the rotor band (s): each saturated
  /// sample counts its hold interval up to the next sample.
  double saturation_time_s = 0.0;
  /// Demanded forces inside the rotor band at every sample; unset without a
  /// band or without demanded forces.
  std::optional<bool> within_rotor_limits;
  /// Largest |tau_i| per joint over the run (N m).
  std::vector<double> peak_joint_torque_nm;
  /// Lowest z of the body over the run (m); unset without samples.
  std::optional<double> min_altitude_m;
  /// Time of the last sample (s), 0 without samples.
  double last_time_s = 0.0;
  /// Smallest position error over the run (m); unset without samples. Grades
  /// a tracking band never entered.
  std::optional<double> min_position_error_m;
  /// Per link: the last sample's |deviation| over its settling band (> 1
  /// when it ended outside the band). Grades a link that never settles.
  std::vector<double> settling_residual;
};

/// Metrics of a recorded trajectory. initial_joints: eta at t = 0 (rad), to
/// tell moving joints from held ones.
Metrics ComputeMetrics(const Trajectory& trajectory, const Eigen::VectorXd& initial_joints,
                       const MetricsOptions& options);

/// G1 term of one sample: sum of squared errors, positions in m, angles in deg.
double TrackingCost(const Eigen::VectorXd& q, const Eigen::VectorXd& reference);

}  // namespace sera::tuning
