#pragma once
// Linear time-varying model predictive control of the aerial manipulator, the
// comparator of seed Table 5.6 (prediction horizon N = 10, control horizon
// M = 10, sample 0.02 s). At each sample the controller's nominal model is
// linearised exactly (automatic differentiation) at the measured state and
// the previous input and discretised with a zero-order hold
// (mpc_prediction_model.h); the inputs are the four rotor forces and the n
// joint torques, so rotor limits and joint torque limits are box bounds.
// Inputs after the control horizon repeat the last one. The condensed problem
//   min sum_i (x_i - x_ref,i)^T Q (x_i - x_ref,i) + sum_k du_k^T R du_k,
//   u_min <= u_k <= u_max,
// is a dense box-constrained QP solved by projected Newton (solvers/box_qp.h),
// warm-started from the previous solution shifted by one sample. When the
// solve fails, the previous input is held and the sample is counted.
//
// Offset-free (options.offset_free, on by default): a constant disturbance on
// every generalised acceleration is estimated from the one-step prediction
// error (mpc_disturbance_observer.h) and predicted over the horizon, so a
// payload or a model error the nominal model does not know leaves no steady
// error. Actuation: the rotor band and the allocation are the PID's
// (CascadedPidOptions::rotor_band, allocation): the QP's box is the band, and
// its rotor forces go through the same models::ControlAllocator.
//
// Cost per sample: options.relinearise_deg > 0 keeps the Jacobians, the
// condensed Hessian and the terminal cost until an angle (roll, pitch, yaw,
// a joint) has moved that far from where they were taken; the affine term is
// still evaluated at the measured state every sample, and the disturbance
// observer takes up what the frozen Jacobians miss. options.max_solve_s caps
// one QP in wall-clock time: the best iterate so far is used and the sample
// is counted (statistics().capped_solves).
//
// Default weights follow Bryson's rule (Bryson & Ho 1975: 1 / acceptable
// deviation^2): 5 cm of position, 3 deg of yaw, 2 deg of joint angle, 0.5 m/s
// of velocity; roll and pitch are free to serve the position (30 deg); an
// input change of 0.5 N per rotor force and 0.05 N m per joint torque.
//
//   MpcController mpc(nominal, scenario, config.controller_options.rotor_band,
//                     config.controller_options.allocation, MpcOptions{});
//   SimulationResult r = simulator.Run(mpc);
//   auto stats = mpc.statistics();   // per-sample solve times

#include <optional>
#include <string>
#include <vector>

#include "sera/models/aerial_manipulator_parameters.h"
#include "sera/models/control_allocation.h"
#include "sera/solvers/box_qp.h"
#include "sera/tuning/controller.h"
#include "sera/tuning/linear_mpc.h"
#include "sera/tuning/mpc_options.h"
#include "sera/tuning/mpc_disturbance_observer.h"
#include "sera/tuning/mpc_prediction_model.h"
#include "sera/tuning/scenario.h"

namespace sera::tuning {

struct MpcStatistics {
  std::vector<double> solve_time_s;  ///< per sample: linearise + condense + QP
  std::vector<int> qp_iterations;
  int failed_samples = 0;
  int terminal_cost_failures = 0;  ///< samples where the Riccati iteration did not converge
  /// Solves stopped by the time cap (the best iterate so far was used).
  int capped_solves = 0;
  /// Samples at which the model was linearised anew (all of them unless relinearise_rad > 0).
  int linearisations = 0;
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
  /// rotor_band: the rotors' band (unset: unbounded, the seed's idealised
  /// rotors) and allocation: how a demand outside it is allocated, the same
  /// as the PID's (CascadedPidOptions). Throws std::invalid_argument for
  /// invalid options or band.
  MpcController(const models::AerialManipulatorParameters& nominal, const Scenario& scenario,
                const std::optional<models::RotorBand>& rotor_band, models::AllocationMode allocation,
                const MpcOptions& options);
  void Reset() override;
  ControlCommand Update(const ControllerInput& input) override;
  std::string Name() const override { return "mpc"; }
  const MpcStatistics& statistics() const { return statistics_; }
  const MpcOptions& options() const { return options_; }
  /// The disturbance estimate d (6 + n generalised accelerations; empty before the first sample).
  const Eigen::VectorXd& disturbance_estimate() const { return observer_.estimate(); }

 private:
  Eigen::VectorXd ReferenceState(double t) const;
  // Whether the cached linearisation is missing or too far from x.
  bool NeedsLinearisation(const Eigen::VectorXd& x) const;
  void Linearise(const Eigen::VectorXd& x);
  Eigen::MatrixXd References(double t, const Eigen::VectorXd& x0) const;
  ControlCommand Command(const Eigen::VectorXd& u0, const ControllerInput& in) const;

  models::AerialManipulatorParameters nominal_;
  Scenario scenario_;
  MpcOptions options_;
  MpcPredictionModel model_;
  Eigen::VectorXd u_lower_, u_upper_;
  Eigen::VectorXd q_diag_, r_diag_;
  Eigen::VectorXd u_previous_;
  Eigen::VectorXd warm_start_;
  MpcStatistics statistics_;
  MpcDisturbanceObserver observer_;
  std::optional<MpcLinearisation> linearisation_;
  std::optional<CondensedMpc> condensed_;
  std::optional<models::ControlAllocator> allocator_;  // with rotor limits
};

}  // namespace sera::tuning
