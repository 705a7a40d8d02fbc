#pragma once
// White Gaussian noise on what the controller measures: at every sample each
// coordinate of the measured position (m), attitude (rad), joint angles
// (rad) and of their rates gets an independent zero-mean normal draw with
// the configured standard deviation. The plant, the divergence checks and
// the metrics see the true state; only the controller sees the noisy one.
// Draws come from RandomStream(seed, kStream, 0), 2 (6 + n) per sample in
// coordinate order [q, q'], so a flight's noise depends only on its seed.
//
//   SensorNoise noise;
//   noise.position_m = 0.01;               // 1 cm
//   SensorNoiseGenerator gen(noise, n, seed);
//   gen.Apply(q, qd, &q_measured, &qd_measured);

#include <cstdint>
#include <string>

#include <Eigen/Core>

#include "sera/solvers/random_stream.h"

namespace sera::tuning {

/// Standard deviations (SI units); 0 leaves that signal exact.
struct SensorNoise {
  double position_m = 0.0;
  double attitude_rad = 0.0;
  double joints_rad = 0.0;
  double velocity_mps = 0.0;
  double attitude_rate_rad_s = 0.0;
  double joint_rates_rad_s = 0.0;
  bool active() const;
  /// Throws std::invalid_argument naming the field (`path`.key, with the
  /// YAML's _deg names for angles): each finite and >= 0, and at most 1 m,
  /// 10 m/s, 30 deg or 300 deg/s (beyond that no loop can fly).
  void Validate(const std::string& path) const;
};

class SensorNoiseGenerator {
 public:
  static constexpr std::uint64_t kStream = 2;
  /// num_links: n; the state has 6 + n coordinates.
  SensorNoiseGenerator(const SensorNoise& noise, int num_links, std::uint64_t seed);
  void Reset();
  /// q_measured = q + noise, qd_measured = qd + noise (sized 6 + n; their
  /// storage is kept). One call per sample, in order.
  void Apply(const Eigen::VectorXd& q, const Eigen::VectorXd& qd, Eigen::VectorXd* q_measured,
             Eigen::VectorXd* qd_measured);

 private:
  Eigen::VectorXd std_q_, std_qd_;
  std::uint64_t seed_;
  solvers::RandomStream rng_;
};

}  // namespace sera::tuning
