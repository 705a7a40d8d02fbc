#include "sera/tuning/mpc_options.h"

#include <cmath>
#include <stdexcept>

namespace sera::tuning {

const std::vector<std::string>& MpcWeightNames() {
  static const std::vector<std::string> names = {"position", "tilt",     "yaw",  "joint", "velocity",
                                                 "rate",     "rotor_force_change", "joint_torque_change"};
  return names;
}

Eigen::VectorXd MpcWeightsVector(const MpcWeights& w) {
  Eigen::VectorXd v(8);
  v << w.position, w.tilt, w.yaw, w.joint, w.velocity, w.rate, w.rotor_force_change, w.joint_torque_change;
  return v;
}

MpcWeights MpcWeightsFromVector(const Eigen::VectorXd& v) {
  if (v.size() != 8) throw std::invalid_argument("MPC weights: expected 8 values, got " + std::to_string(v.size()));
  return {v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7]};
}

bool MpcOptions::IsValid(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (prediction_horizon < 1 || prediction_horizon > 200) return fail("mpc.prediction_horizon: expected 1..200");
  if (control_horizon < 1 || control_horizon > prediction_horizon)
    return fail("mpc.control_horizon: expected 1..prediction_horizon");
  if (!(joint_torque_limit_nm > 0.0)) return fail("mpc.joint_torque_limit_nm: expected > 0");
  const Eigen::VectorXd w = MpcWeightsVector(weights);
  for (int i = 0; i < 6; ++i)
    if (!(w[i] >= 0.0) || !std::isfinite(w[i]))
      return fail("mpc.weights." + MpcWeightNames()[i] + ": expected a finite weight >= 0");
  for (int i = 6; i < 8; ++i)
    if (!(w[i] > 0.0) || !std::isfinite(w[i]))
      return fail("mpc.weights." + MpcWeightNames()[i] +
                  ": expected a finite weight > 0 (input-change weights keep the QP strictly convex)");
  if (!(disturbance_time_constant_s >= 0.0) || !std::isfinite(disturbance_time_constant_s))
    return fail("mpc.disturbance_time_constant_s: expected >= 0 (s)");
  if (!(relinearise_rad >= 0.0) || !std::isfinite(relinearise_rad))
    return fail("mpc.relinearise_deg: expected >= 0 (0: every sample)");
  if (!(max_solve_s >= 0.0) || !std::isfinite(max_solve_s)) return fail("mpc.max_solve_ms: expected >= 0 (0: no cap)");
  return qp.IsValid(why);
}

}  // namespace sera::tuning
