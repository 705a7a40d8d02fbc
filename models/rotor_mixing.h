#pragma once
// Rotor mixing Xi of (5.18): [f_z, mu_phi, mu_theta, mu_psi] = Xi f for the
// four rotor forces f (N), with c = gamma_d / gamma_t.
//
//   RotorMixing mixing(0.1, 7.5e-7 / 3.13e-5);
//   Eigen::Vector4d f = mixing.RotorForces(wrench);
//   Eigen::Vector4d applied = mixing.Wrench(mixing.Clip(f, 0.0, 22.6));

#include <Eigen/Core>

namespace sera::models {

class RotorMixing {
 public:
  /// arm_length_m: l > 0 (m); drag_thrust_ratio: c > 0 (m).
  RotorMixing(double arm_length_m, double drag_thrust_ratio);

  const Eigen::Matrix4d& matrix() const { return xi_; }
  /// [f_z, mu] from the rotor forces.
  Eigen::Vector4d Wrench(const Eigen::Vector4d& rotor_forces) const { return xi_ * rotor_forces; }
  /// Rotor forces that produce [f_z, mu] exactly.
  Eigen::Vector4d RotorForces(const Eigen::Vector4d& wrench) const { return xi_inverse_ * wrench; }
  /// Each force clipped to [f_min, f_max] (N).
  static Eigen::Vector4d Clip(const Eigen::Vector4d& rotor_forces, double f_min, double f_max);

 private:
  Eigen::Matrix4d xi_;
  Eigen::Matrix4d xi_inverse_;
};

}  // namespace sera::models
