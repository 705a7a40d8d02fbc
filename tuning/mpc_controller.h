#pragma once
// Linear time-varying model predictive control of the aerial manipulator, the
// comparator of seed Table 5.6 (prediction horizon N = 10, control horizon
// M = 10, sample 0.02 s). At each sample the controller's nominal model is
// linearised exactly (automatic differentiation) at the measured state and
// the previous input and discretised with a zero-order hold; the inputs are
// the four rotor forces and the n joint torques, so rotor limits and joint
// torque limits are box bounds. Inputs after the control horizon repeat the
// last one. The condensed problem
//   min sum_i (x_i - x_ref,i)^T Q (x_i - x_ref,i) + sum_k du_k^T R du_k,
//   u_min <= u_k <= u_max,
// is a dense box-constrained QP solved by projected Newton (solvers/box_qp.h),
// warm-started from the previous solution shifted by one sample. When the
// solve fails, the previous input is held and the sample is counted.
//
// Default weights follow Bryson's rule (Bryson & Ho 1975: 1 / acceptable
// deviation^2): 5 cm of position, 3 deg of yaw, 2 deg of joint angle, 0.5 m/s
// of velocity; roll and pitch are free to serve the position (30 deg); an
// input change of 0.5 N per rotor force and 0.05 N m per joint torque.
//
//   MpcController mpc(nominal, scenario, RotorForceLimits{}, MpcOptions{});
//   SimulationResult r = simulator.Run(mpc);
//   auto stats = mpc.statistics();   // per-sample solve times

#include <optional>
#include <vector>

#include "sera/models/aerial_manipulator_parameters.h"
#include "sera/solvers/box_qp.h"
#include "sera/models/control_allocation.h"
#include "sera/tuning/controller.h"
#include "sera/tuning/linearized_model.h"
#include "sera/tuning/plant_dynamics.h"
#include "sera/tuning/scenario.h"

namespace sera::tuning {

struct MpcWeights {
  double position = 1.0 / (0.05 * 0.05);
  double tilt = 1.0 / (0.52 * 0.52);    ///< roll and pitch (rad^-2)
  double yaw = 1.0 / (0.052 * 0.052);
  double joint = 1.0 / (0.035 * 0.035);
  double velocity = 1.0 / (0.5 * 0.5);  ///< translational velocity
  double rate = 1.0;                    ///< Euler and joint rates (rad/s)^-2
  double rotor_force_change = 1.0 / (0.5 * 0.5);
  double joint_torque_change = 1.0 / (0.05 * 0.05);
};

struct MpcOptions {
  int prediction_horizon = 10;  ///< N
  int control_horizon = 10;     ///< M <= N
  MpcWeights weights;
  /// Terminal cost on the last predicted state from the discrete Riccati
  /// equation of the current linearisation (input changes as the LQR input).
  bool terminal_cost = true;
  /// |tau_i| limit (N m).
  double joint_torque_limit_nm = 10.0;
  solvers::BoxQpOptions qp;
  bool IsValid(std::string* why) const;
};

struct MpcStatistics {
  std::vector<double> solve_time_s;  ///< per sample: linearise + condense + QP
  std::vector<int> qp_iterations;
  int failed_samples = 0;
  int terminal_cost_failures = 0;  ///< samples where the Riccati iteration did not converge
  std::string failure_action = "held the previous input";
  double Median() const;
  double Percentile(double p) const;
  double Max() const;
  /// Solves that took longer than `seconds` (the sample time: those would
  /// not finish before the next sample on a vehicle).
  int SolvesOver(double seconds) const;
};

class MpcController final : public Controller {
 public:
  /// nominal: the controller's model; scenario: for the reference preview;
  /// limits: the rotor force bounds (when enabled; otherwise unbounded).
  MpcController(const models::AerialManipulatorParameters& nominal, const Scenario& scenario,
                const RotorForceLimits& limits, const MpcOptions& options);
  void Reset() override;
  ControlCommand Update(const ControllerInput& input) override;
  std::string Name() const override { return "mpc"; }
  const MpcStatistics& statistics() const { return statistics_; }

 private:
  Eigen::VectorXd ReferenceState(double t) const;

  models::AerialManipulatorParameters nominal_;
  Scenario scenario_;
  MpcOptions options_;
  LinearizedModel model_;
  Eigen::VectorXd u_lower_, u_upper_;
  Eigen::VectorXd q_diag_, r_diag_;
  Eigen::VectorXd u_previous_;
  Eigen::VectorXd warm_start_;
  MpcStatistics statistics_;
  std::optional<models::ControlAllocator> allocator_;  // with rotor limits
};

}  // namespace sera::tuning
