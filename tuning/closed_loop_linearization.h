#pragma once
// The sampled closed loop of the cascaded PID, linearised about an operating
// point: the plant's exact Jacobians (LinearizedModel, ceres::Jet) held over
// one sample (exact zero-order hold), and the controller's own sample map
// (integrators, the tilt references' backward difference, the thrust
// direction's inversion, computed torque with its nominal model) by central
// differences of CascadedPidController itself, so the analysis linearises
// the code that flies, not a copy of its equations.
//
// State X = [dq, dq', z]: the plant's deviation (2 (6 + n)) and the
// controller's state z: each integral whose ki is not 0 (an integral with no
// gain acts on nothing and would add an unobservable mode at z = 1), then
// the previous sample's phi_d, theta_d. The closed loop is X+ = A X.
//
// Each loop is broken in turn with the others closed (MATLAB's loop
// openings): at each actuator input w_i = f_z, mu_x, mu_y, mu_z, tau_1..tau_n
// (the plant takes an external input there while the controller's w_i is
// the output) and at each outer-loop command phi_d, theta_d (the attitude
// loop takes an external tilt while the position loop's tilt is the
// output). Each gives a SISO loop transfer L in the negative-feedback
// convention: closing it (u = -(-y)) gives A back.
//
// Operating points: hover at the task's target (the reference's position
// and yaw at the end of the flight, at rest, the arm at its reference) and
// frozen points along the path (the reference at a time, with its velocity
// and acceleration, the body at the tilt the position loop asks for there):
// a frozen-time model, valid while the reference moves slowly against the
// loop's modes (the §5.5 circle turns at 0.2 rad/s).
//
//   ClosedLoopLinearizer lin(plant, {}, plant, pid_options, HoverPoint(scenario, plant, pid_options), 0.02);
//   ClosedLoopModel m = lin.Linearize(PidGains::Named("set4", 3));   // m.a, m.loops

#include <string>
#include <vector>

#include <Eigen/Core>

#include "sera/models/aerial_manipulator_parameters.h"
#include "sera/tuning/cascaded_pid_controller.h"
#include "sera/tuning/loop_margins.h"
#include "sera/tuning/plant_dynamics.h"
#include "sera/tuning/scenario.h"

namespace sera::tuning {

struct LinearizationPoint {
  std::string name;  ///< "hover", "path_25", ...
  double t_s = 0.0;  ///< the reference's time
  Eigen::VectorXd q, qd;
  ReferenceSample reference;
};

/// Hover at the task's target: the reference at the flight's end, at rest.
LinearizationPoint HoverPoint(const Scenario& scenario, const models::AerialManipulatorParameters& nominal,
                              const CascadedPidOptions& options);
/// The reference frozen at t_s, named `name`.
LinearizationPoint PathPoint(const Scenario& scenario, const models::AerialManipulatorParameters& nominal,
                             const CascadedPidOptions& options, double t_s, const std::string& name);
/// Hover, then path points at 25, 50 and 75 % of the tracking phase (after
/// the approach): "hover", "path_25", "path_50", "path_75".
std::vector<LinearizationPoint> AnalysisPoints(const Scenario& scenario,
                                               const models::AerialManipulatorParameters& nominal,
                                               const CascadedPidOptions& options);

/// The loops in ClosedLoopModel::loops order: f_z, mu_x, mu_y, mu_z,
/// tau_1..tau_n, phi_d, theta_d.
std::vector<std::string> LoopNames(int num_links);

struct LoopModel {
  std::string name;  ///< f_z, mu_x, mu_y, mu_z, tau_1.., phi_d, theta_d
  DiscreteSiso loop;
};

struct ClosedLoopModel {
  std::string point;
  double sample_time_s = 0.0;
  Eigen::MatrixXd a;                ///< X+ = a X
  std::vector<std::string> states;  ///< X's entries: x, ..., eta3_rate, int_x, ..., phi_d_prev, theta_d_prev
  /// X's controller entries as indices into CascadedPidController::LinearState().
  std::vector<int> controller_states;
  std::vector<LoopModel> loops;
  /// The allocation saturates at the operating point itself: the linear
  /// model (unsaturated) does not hold there.
  bool trim_saturated = false;
};

class ClosedLoopLinearizer {
 public:
  /// The plant is linearised once here (its Jacobians do not depend on the
  /// gains: at zero error the loop's output is the feed-forward alone).
  /// Throws std::invalid_argument for a plant with actuator lag (not in the
  /// linear model), mismatched links or T_s <= 0.
  ClosedLoopLinearizer(const models::AerialManipulatorParameters& plant, const PlantOptions& plant_options,
                       const models::AerialManipulatorParameters& nominal, const CascadedPidOptions& controller_options,
                       LinearizationPoint point, double sample_time_s);

  ClosedLoopModel Linearize(const PidGains& gains) const;
  const LinearizationPoint& point() const { return point_; }
  /// The loop's output w at the operating point (zero error).
  const Eigen::VectorXd& trim_w() const { return trim_w_; }

 private:
  struct ControllerJacobian;
  ControllerJacobian Differentiate(const PidGains& gains) const;

  models::AerialManipulatorParameters nominal_;
  CascadedPidOptions controller_options_;
  LinearizationPoint point_;
  double sample_time_s_;
  Eigen::MatrixXd plant_a_, plant_b_;  // x+ = A x + B w (wrench input)
  Eigen::VectorXd trim_w_;
  bool trim_saturated_ = false;
};

}  // namespace sera::tuning
