#pragma once
// A discrete-time controller for the aerial manipulator: at each sample time
// t_k it maps the measured state and the references to the inputs
// w = [f_z, mu_phi, mu_theta, mu_psi, tau_1 ... tau_n] held on [t_k, t_k+1).
// It owns its internal state (integrators, previous references); the
// simulator owns time and passes the sample time T_s with every sample.
//
//   CascadedPidController pid(PidGains::Named("set4", 3), nominal, {});
//   pid.Reset();
//   ControlCommand u = pid.Update({k, t, 0.02, q, qd, reference});

#include <memory>
#include <string>

#include <Eigen/Core>

#include "sera/models/fixed_link_dynamics.h"
#include "sera/tuning/scenario.h"

namespace sera::tuning {

struct ControllerInput {
  int k = 0;                     ///< sample index
  double t = 0.0;                ///< t_k (s)
  double sample_time_s = 0.0;    ///< T_s = t_k+1 - t_k (s), owned by the simulator
  const Eigen::VectorXd& q;      ///< measured coordinates (6 + n)
  const Eigen::VectorXd& qd;     ///< measured rates (6 + n)
  const ReferenceSample& reference;
};

struct ControlCommand {
  Eigen::VectorXd w;  ///< 4 + n inputs (N, N m)
  /// Attitude references the loop used (rad): the cascade's phi_d, theta_d and
  /// the scenario's psi_d; G1 measures roll and pitch against them.
  Eigen::Vector3d attitude_reference = Eigen::Vector3d::Zero();
  /// Set by a controller that allocates its wrench to rotor forces: the rotor
  /// forces its control law demanded before allocation (N), and whether the
  /// allocation had to give something up. w then holds the allocated wrench.
  bool demand_known = false;
  Eigen::Vector4d demanded_rotor_forces = Eigen::Vector4d::Zero();
  bool saturated = false;
};

class Controller {
 public:
  virtual ~Controller() = default;
  /// Clears the internal state before a run.
  virtual void Reset() = 0;
  virtual ControlCommand Update(const ControllerInput& input) = 0;
  /// Same as Update, writing into *command, whose w keeps its storage: the
  /// simulator calls this once per sample, so a controller that overrides it
  /// keeps the hot path free of heap allocation. The default calls Update.
  virtual void UpdateInto(const ControllerInput& input, ControlCommand* command) {
    *command = Update(input);
  }
  virtual std::string Name() const = 0;

  // Computed torque handed out: a controller whose update ends in force =
  // M q''_d + C q' + G of a FixedLinkDynamics model may let its caller
  // compute that step, so that a caller flying many flights (LaneFlights)
  // computes the inverse dynamics of all those at their sample together, in
  // SIMD lanes. UpdateInto must equal, bit for bit, BeginUpdate, then
  // model.InverseDynamics(input.q, input.qd, q''_d, force, &euler), then
  // FinishUpdate; the model must stay the same between the two halves.
  /// The model of the computed torque, or null when the update is not split (the default).
  virtual const models::FixedLinkDynamics* ComputedTorqueModel() const { return nullptr; }
  /// The update up to the inverse dynamics: q''_d (6 + n values) into
  /// desired_acceleration; command may be written (not its w).
  virtual void BeginUpdate(const ControllerInput& input, double* desired_acceleration, ControlCommand* command);
  /// The rest of the update, from the generalised forces (6 + n) and the
  /// Euler angles' sines and cosines the inverse dynamics took.
  virtual void FinishUpdate(const double* force, const models::FixedLinkDynamics::EulerSinCos& euler,
                            ControlCommand* command);
};

/// w = 0 at every sample: free flight and fall.
class ZeroInputController final : public Controller {
 public:
  explicit ZeroInputController(int num_links) : num_links_(num_links) {}
  void Reset() override {}
  ControlCommand Update(const ControllerInput& input) override;
  std::string Name() const override { return "none"; }

 private:
  int num_links_;
};

}  // namespace sera::tuning
