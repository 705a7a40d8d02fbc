#pragma once
// The metrics of metrics.h computed as the loop runs, one sample at a time:
// the closed loop feeds every recorded sample k = 0..K and reads the Metrics
// at the end, without keeping a trajectory. Fixed-size storage (kMaxDofs), so
// Add never touches the heap. ComputeMetrics(Trajectory, ...) feeds the same
// accumulator row by row, so the offline and the online figures are the same
// numbers.
//
//   OnlineMetrics metrics(initial_joints, {});
//   for each sample k: metrics.Add(t, q, reference, w_applied, &demanded_rotor_forces);
//   Metrics m = metrics.Result();

#include <array>

#include <Eigen/Core>

#include "sera/models/aerial_manipulator_parameters.h"
#include "sera/tuning/metrics.h"

namespace sera::tuning {

class OnlineMetrics {
 public:
  /// initial_joints: eta at t = 0 (rad, n <= kMaxLinks), to tell moving joints
  /// from held ones. Throws std::invalid_argument for too many links.
  OnlineMetrics(const Eigen::VectorXd& initial_joints, const MetricsOptions& options);

  /// Forgets every sample.
  void Reset();
  /// Sample k at time t (s): q and reference (6 + n; m, rad, reference as in
  /// Trajectory::reference), the applied input w (4 + n; N, N m) and the
  /// demanded rotor forces (N), or nullptr when not known (then the demanded
  /// extremes stay unset); the applied rotor forces likewise.
  void Add(double t, const Eigen::Ref<const Eigen::VectorXd>& q,
           const Eigen::Ref<const Eigen::VectorXd>& reference, const Eigen::Ref<const Eigen::VectorXd>& w,
           const Eigen::Vector4d* demanded_rotor_forces, const Eigen::Vector4d* applied_rotor_forces = nullptr);
  int samples() const { return samples_; }
  /// The metrics of the samples so far.
  Metrics Result() const;

 private:
  void AddActuators(double t, const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& w,
                    const Eigen::Vector4d* demanded, const Eigen::Vector4d* applied);

  static constexpr int kMaxDofs = models::kMaxDofs;
  static constexpr int kMaxInputs = 4 + models::kMaxLinks;
  Eigen::VectorXd initial_joints_;
  MetricsOptions options_;
  int num_links_;
  int samples_ = 0;
  int dofs_, inputs_;
  double g1_ = 0.0, g2_ = 0.0;
  std::array<double, kMaxDofs> squared_error_sum_{};
  std::array<double, kMaxInputs> squared_rate_sum_{};
  std::array<double, kMaxInputs> previous_w_{};
  double max_tilt_rad_ = 0.0;
  bool demanded_all_ = true, applied_all_ = true;
  double min_demanded_ = 0.0, max_demanded_ = 0.0;
  double min_applied_ = 0.0, max_applied_ = 0.0;
  bool within_band_ = true, previous_saturated_ = false;
  double saturation_time_s_ = 0.0, previous_t_ = 0.0;
  std::array<double, models::kMaxLinks> peak_torque_{}, residual_{};
  double min_altitude_m_ = 0.0, min_position_error_m_ = 0.0;
  // Per link: target, step, band (deg), overshoot (rad) and the settling candidate.
  std::array<double, models::kMaxLinks> target_{}, step_{}, band_deg_{}, overshoot_{};
  std::array<double, models::kMaxLinks> settled_at_{};
  std::array<bool, models::kMaxLinks> settled_{};
  bool tracking_ = false;
  double tracking_starts_s_ = 0.0;
  double max_position_deviation_m_ = 0.0, max_attitude_deviation_deg_ = 0.0;
};

}  // namespace sera::tuning
