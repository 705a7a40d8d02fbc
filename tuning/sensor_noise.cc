#include "sera/tuning/sensor_noise.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "sera/models/angles.h"
#include "sera/tuning/disturbance.h"

namespace sera::tuning {

bool SensorNoise::active() const {
  return position_m > 0.0 || attitude_rad > 0.0 || joints_rad > 0.0 || velocity_mps > 0.0 ||
         attitude_rate_rad_s > 0.0 || joint_rates_rad_s > 0.0;
}

void SensorNoise::Validate(const std::string& path) const {
  using models::kDeg;
  auto check = [&](const char* key, double value, double scale, double max, const char* unit) {
    if (std::isfinite(value) && value >= 0.0 && value <= max * scale) return;
    char b[160];
    std::snprintf(b, sizeof b, ": expected a standard deviation 0..%g %s, got %.10g", max, unit, value / scale);
    throw std::invalid_argument(path + "." + key + b);
  };
  check("position_m", position_m, 1.0, 1.0, "m");
  check("attitude_deg", attitude_rad, kDeg, 30.0, "deg");
  check("joints_deg", joints_rad, kDeg, 30.0, "deg");
  check("velocity_mps", velocity_mps, 1.0, 10.0, "m/s");
  check("attitude_rate_deg_s", attitude_rate_rad_s, kDeg, 300.0, "deg/s");
  check("joint_rates_deg_s", joint_rates_rad_s, kDeg, 300.0, "deg/s");
}

SensorNoiseGenerator::SensorNoiseGenerator(const SensorNoise& noise, int num_links, std::uint64_t seed)
    : seed_(seed), rng_(seed, kStream, 0) {
  const int dofs = 6 + num_links;
  std_q_.resize(dofs);
  std_qd_.resize(dofs);
  std_q_.head<3>().setConstant(noise.position_m);
  std_q_.segment<3>(3).setConstant(noise.attitude_rad);
  std_q_.tail(num_links).setConstant(noise.joints_rad);
  std_qd_.head<3>().setConstant(noise.velocity_mps);
  std_qd_.segment<3>(3).setConstant(noise.attitude_rate_rad_s);
  std_qd_.tail(num_links).setConstant(noise.joint_rates_rad_s);
}

void SensorNoiseGenerator::Reset() { rng_ = solvers::RandomStream(seed_, kStream, 0); }

void SensorNoiseGenerator::Apply(const Eigen::VectorXd& q, const Eigen::VectorXd& qd, Eigen::VectorXd* q_measured,
                                 Eigen::VectorXd* qd_measured) {
  const Eigen::Index dofs = std_q_.size();
  q_measured->resize(dofs);
  qd_measured->resize(dofs);
  // Every coordinate draws, even one with a zero std, so that turning one
  // signal's noise on does not change the others' draws.
  for (Eigen::Index i = 0; i < dofs; ++i) (*q_measured)[i] = q[i] + std_q_[i] * StandardNormal(rng_);
  for (Eigen::Index i = 0; i < dofs; ++i) (*qd_measured)[i] = qd[i] + std_qd_[i] * StandardNormal(rng_);
}

}  // namespace sera::tuning
