#pragma once
// The aerial manipulator as an ODE system for the integrators, with the input
// held between samples: x = [q, q'] (and, with actuator lag, the four rotor
// forces and n joint torques as first-order lag states, x = [q, q', f, tau]).
// Rotor limits clip each commanded rotor force to [f_min, f_max] and the
// applied w is recomputed from the clipped forces (5.18).
//
//   PlantDynamics plant(params, {});
//   Eigen::VectorXd applied = plant.SetCommand(w_commanded);
//   integrator.Integrate(plant, t, t + 0.02, x);

#include <optional>

#include <Eigen/Core>

#include "sera/models/aerial_manipulator.h"
#include "sera/models/control_allocation.h"
#include "sera/models/fixed_link_dynamics.h"
#include "sera/models/rotor_mixing.h"
#include "sera/solvers/ode_integrator.h"

namespace sera::tuning {

struct RotorForceLimits {
  bool enabled = false;  ///< off: the seed's idealisation, any thrust and torque
  double min_n = 0.0;    ///< f_min per rotor (N)
  /// f_max per rotor (N); unset: the system's total weight (thrust-to-weight 4).
  std::optional<double> max_n;
};

struct ActuatorLag {
  double rotor_time_constant_s = 0.0;  ///< 0: ideal rotors
  double joint_time_constant_s = 0.0;  ///< 0: ideal joint motors
  bool enabled() const { return rotor_time_constant_s > 0.0 || joint_time_constant_s > 0.0; }
};

struct PlantOptions {
  RotorForceLimits rotor_limits;
  ActuatorLag actuator_lag;
  /// Throws std::invalid_argument naming the bad field.
  void Validate() const;
};

/// The airframe's rotor band [min_n, max_n or the total weight] (N), whether
/// or not the plant clips: what feasibility is measured against.
models::RotorBand AirframeRotorBand(const models::AerialManipulatorParameters& plant, const PlantOptions& options);

class PlantDynamics final : public solvers::OdeSystem {
 public:
  PlantDynamics(const models::AerialManipulatorParameters& parameters, const PlantOptions& options);

  const models::AerialManipulator<double>& model() const { return model_; }
  int Dimension() const override;
  bool Derivative(double t, const Eigen::VectorXd& x, Eigen::VectorXd& x_dot) override;

  /// Holds a commanded w (4 + n) and returns the input that will actually be
  /// applied (after rotor clipping); with actuator lag that is the lag's target.
  /// The reference stays valid until the next call; no heap allocation.
  const Eigen::VectorXd& SetCommand(const Eigen::VectorXd& w_commanded);
  /// Changes the payload m_p (kg, >= 0) at the end effector: picked up
  /// (> 0) or dropped (0). The state x is untouched, so q and q' stay
  /// continuous: the payload is taken to move with the end effector at the
  /// instant of the change (caught or released with zero relative velocity);
  /// the system's momentum changes by the payload's own. The rotor limit
  /// f_max keeps its value (the rotors do not change). The held command is
  /// kept. Throws std::invalid_argument for a negative or non-finite mass.
  void SetPayload(double payload_kg);
  double payload_kg() const { return model_.parameters().payload_kg; }
  /// Holds an external wrench on the body until the next call, like the
  /// command: wrench = [F (world, N), tau (body, N m)] (6 values), entering
  /// q'' as the generalised force [F; Q^T tau; 0]
  /// (models::FixedLinkDynamics::Acceleration with external). Null removes it
  /// (the default: nothing is added, exactly the undisturbed plant).
  void SetDisturbance(const double* wrench);
  /// The held wrench (zeros when none).
  const double* disturbance() const { return external_; }
  bool disturbed() const { return disturbed_; }
  /// Rotor forces (N) of the held command, after clipping.
  const Eigen::Vector4d& rotor_forces() const { return rotor_forces_; }
  /// Rotor forces (N) the held command asked for, before clipping.
  const Eigen::Vector4d& demanded_rotor_forces() const { return demanded_rotor_forces_; }
  double rotor_force_max_n() const { return f_max_; }

  /// Initial ODE state from q, q' (lag states start at the hover input).
  Eigen::VectorXd InitialState(const Eigen::VectorXd& q, const Eigen::VectorXd& qd) const;

 private:
  models::AerialManipulator<double> model_;
  models::FixedLinkDynamics dynamics_;  // the same q'' with fixed sizes, for Derivative
  models::RotorMixing mixing_;
  PlantOptions options_;
  double f_max_;
  int dofs_;
  Eigen::VectorXd w_applied_;      // 4 + n, without lag
  Eigen::Vector4d rotor_forces_;   // target rotor forces
  Eigen::Vector4d demanded_rotor_forces_;
  Eigen::VectorXd joint_torques_;  // target joint torques
  double external_[6] = {};        // held external wrench
  bool disturbed_ = false;
};

}  // namespace sera::tuning
