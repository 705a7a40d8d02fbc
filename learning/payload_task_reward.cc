#include "sera/learning/payload_task_reward.h"

#include "sera/models/field_error.h"
#include <cmath>
#include <sstream>

namespace sera::learning {
namespace {

using models::FailWith;
using models::FieldGot;

double SquaredNorm(const std::array<double, 3>& x) { return x[0] * x[0] + x[1] * x[1] + x[2] * x[2]; }

}  // namespace

bool PayloadRewardParameters::IsValid(std::string* why) const {
  if (!std::isfinite(beta1) || beta1 < 0.0) return FailWith(why, "beta1", "a finite value >= 0", beta1);
  if (!std::isfinite(beta2) || beta2 < 0.0) return FailWith(why, "beta2", "a finite value >= 0", beta2);
  if (!std::isfinite(beta3) || beta3 < 0.0) return FailWith(why, "beta3", "a finite value >= 0", beta3);
  if (!std::isfinite(r3_value) || r3_value > 0.0) return FailWith(why, "r3_value", "a finite value <= 0", r3_value);
  if (!std::isfinite(altitude_floor_m)) return FailWith(why, "altitude_floor", "a finite value", altitude_floor_m);
  if (!std::isfinite(floor_tolerance_m) || floor_tolerance_m < 0.0) {
    return FailWith(why, "floor_tolerance", "a finite value >= 0 (m)", floor_tolerance_m);
  }
  if (!std::isfinite(failure_reward)) return FailWith(why, "failure_reward", "a finite value", failure_reward);
  if (!(max_tilt_rad > 0.0 && max_tilt_rad <= 3.14159265358979323846)) {
    return FailWith(why, "max_tilt", "(0, pi] rad", max_tilt_rad);
  }
  return true;
}

double PayloadReward(const PayloadTaskState& s, const PayloadRewardParameters& p) {
  const double r1 = -SquaredNorm(s.position_error_m);
  const double r2 = -SquaredNorm(s.end_effector_error_m);
  const double r3 = s.altitude_m < p.altitude_floor_m - p.floor_tolerance_m ? p.r3_value : 0.0;
  return p.beta1 * r1 + p.beta2 * r2 + p.beta3 * r3;
}

bool IsPayloadFailure(const PayloadTaskState& s, double reward, const PayloadRewardParameters& p) {
  return std::abs(s.roll_rad) > p.max_tilt_rad || std::abs(s.pitch_rad) > p.max_tilt_rad ||
         reward < p.failure_reward || !std::isfinite(reward);
}

std::vector<double> PayloadFeatures(const PayloadTaskState& s, const PayloadRewardParameters& p) {
  std::vector<double> f;
  f.reserve(5);
  if (p.bias_feature) f.push_back(1.0);
  f.push_back(SquaredNorm(s.position_error_m));
  f.push_back(SquaredNorm(s.velocity_mps));
  f.push_back(SquaredNorm(s.end_effector_error_m));
  f.push_back(SquaredNorm(s.end_effector_velocity_mps));
  return f;
}

}  // namespace sera::learning
