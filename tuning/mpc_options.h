#pragma once
// The MPC comparator's options (MpcController, tuning/mpc_controller.h): the
// horizons, the diagonal weights of its cost, the terminal cost, the
// offset-free observer, relinearisation and the real-time cap. Apart from the
// controller so that a configuration can hold them without the controller's
// header.
//
//   MpcOptions options;
//   options.weights.position = 100.0;   // 10 cm (Bryson: 1 / deviation^2)
//   std::string why;
//   if (!options.IsValid(&why)) throw std::invalid_argument(why);

#include <string>
#include <vector>

#include <Eigen/Core>

#include "sera/solvers/box_qp.h"

namespace sera::tuning {

/// Diagonal weights of Q and R. Bryson's rule 1 / deviation^2, with the
/// deviation each default stands for.
struct MpcWeights {
  double position = 400.0;            ///< m^-2 (5 cm)
  double tilt = 3.7;                  ///< roll and pitch, rad^-2 (0.52 rad, 30 deg)
  double yaw = 370.0;                 ///< rad^-2 (0.052 rad, 3 deg)
  double joint = 816.0;               ///< rad^-2 (0.035 rad, 2 deg)
  double velocity = 4.0;              ///< translational velocity, (m/s)^-2 (0.5 m/s)
  double rate = 1.0;                  ///< Euler and joint rates, (rad/s)^-2 (1 rad/s)
  double rotor_force_change = 4.0;    ///< N^-2 per sample (0.5 N)
  double joint_torque_change = 400.0; ///< (N m)^-2 per sample (0.05 N m)
};
/// The weights' names in MpcWeights order (YAML keys, tuning variables).
const std::vector<std::string>& MpcWeightNames();
/// The weights as 8 values in MpcWeightNames order, and back (throws
/// std::invalid_argument unless 8 values are given).
Eigen::VectorXd MpcWeightsVector(const MpcWeights& weights);
MpcWeights MpcWeightsFromVector(const Eigen::VectorXd& values);

struct MpcOptions {
  int prediction_horizon = 10;  ///< N
  int control_horizon = 10;     ///< M <= N
  MpcWeights weights;
  /// Terminal cost on the last predicted state from the discrete Riccati
  /// equation of the current linearisation (input changes as the LQR input).
  bool terminal_cost = true;
  /// |tau_i| limit (N m).
  double joint_torque_limit_nm = 10.0;
  /// Estimate and predict a constant generalised-acceleration disturbance.
  bool offset_free = true;
  /// The observer's time constant tau (s), >= 0 (mpc_disturbance_observer.h).
  double disturbance_time_constant_s = 0.2;
  /// 0 (the default): linearise every sample; > 0: only when an angle moved
  /// further (rad). At 2 deg the default case flies the every-sample MPC's
  /// objectives to 1e-4 (smoothness 10.785 against 10.786, tracking 0.7544
  /// both) at about a tenth of the cost (bench_mpc, docs/mpc.md).
  double relinearise_rad = 0.0;
  /// Wall-clock cap on one QP (s); 0: none (then qp.max_time_s is used).
  double max_solve_s = 0.0;
  solvers::BoxQpOptions qp;
  /// Throws nothing; "mpc.<field>: expected ..." in *why.
  bool IsValid(std::string* why) const;
};

}  // namespace sera::tuning
