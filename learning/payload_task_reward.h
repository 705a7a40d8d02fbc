#pragma once
// The reward, features and failure rule of the MDP controller of the payload
// task (seed §2.4.2, L163-L171, L306-L308), on plain numbers so they can be
// tested without a simulator.
//
//   r(s) = β1 r1 + β2 r2 + β3 r3,  r1 = -|p - p_r|^2,  r2 = -|p_e - p_er|^2,
//   r3 = r3_value when z < z_floor else 0;
//   F(s) = [1, |p - p_r|^2, |p'|^2, |p_e - p_er|^2, |p_e'|^2].
// Displacements are taken from the goal, as "penalize the distance from the
// goal state" says (A9 of the notes); the leading 1 is the bias a linear
// approximator needs (not in the seed; `bias_feature` switches it off).
// z_floor = p_r,z - floor_tolerance (A10: the literal floor equals the hover
// height, so every sub-millimetre dip would be a failure; tolerance 0 is the
// literal form).
//
//   learning::PayloadRewardParameters p;
//   learning::PayloadTaskState s;  s.altitude_m = 0.3;
//   double r = learning::PayloadReward(s, p);        // 0 on target
//   bool failed = learning::IsPayloadFailure(s, r, p);

#include <array>
#include <string>
#include <vector>

namespace sera::learning {

struct PayloadRewardParameters {
  double beta1 = 10000.0;  // Table 2.2
  double beta2 = 800.0;
  double beta3 = 50.0;
  double r3_value = -10000.0;       // r3 below the floor (L170)
  double altitude_floor_m = 0.3;    // z bound of r3 (L170)
  double floor_tolerance_m = 0.01;  // δ_z below the bound before r3 applies (A10), >= 0
  double failure_reward = -10000.0;  // r(s) below this is a task failure (L308)
  double max_tilt_rad = 60.0 * 3.14159265358979323846 / 180.0;  // |φ|, |θ| above: physical failure (L306)
  bool bias_feature = true;

  // False with a reason naming the field and its range.
  bool IsValid(std::string* why) const;
};

// One sample of the task, relative to its goal.
struct PayloadTaskState {
  std::array<double, 3> position_error_m = {0, 0, 0};      // p - p_r
  std::array<double, 3> velocity_mps = {0, 0, 0};          // p'
  std::array<double, 3> end_effector_error_m = {0, 0, 0};  // p_e - p_er
  std::array<double, 3> end_effector_velocity_mps = {0, 0, 0};  // p_e'
  double altitude_m = 0.0;  // z
  double roll_rad = 0.0;
  double pitch_rad = 0.0;
};

double PayloadReward(const PayloadTaskState& s, const PayloadRewardParameters& p);
// |φ| or |θ| above max_tilt_rad, or r(s) < failure_reward.
bool IsPayloadFailure(const PayloadTaskState& s, double reward, const PayloadRewardParameters& p);
// F(s): 5 features with the bias, 4 without.
std::vector<double> PayloadFeatures(const PayloadTaskState& s, const PayloadRewardParameters& p);
inline int PayloadFeatureCount(const PayloadRewardParameters& p) { return p.bias_feature ? 5 : 4; }

}  // namespace sera::learning
