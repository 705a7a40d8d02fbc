#pragma once
// Cascaded parallel PID with computed torque for the underactuated quadrotor
// with arm (seed §5.4.1, (5.22)–(5.24)).
//
// Position loop: a_d = Kp e + Ki int(e) + Kd (p_ref' - p') (+ p_ref'' when
// feed-forward is on). The quadrotor can only push along body z, so a_d
// becomes desired roll and pitch by exact inversion of the thrust direction
// b = Rz(psi)^T (a_d + g e_z): theta_d = atan2(b_x, b_z),
// phi_d = atan2(-b_y, sqrt(b_x^2 + b_z^2)). Attitude and joint loops give
// desired angular accelerations Kp e + Ki int(e) + Kd (ref' - actual'), where
// the rates of phi_d, theta_d are backward differences over one sample.
// Computed torque with the controller's nominal model: F = M sigma + C q' + G,
// then w is the least-squares fit of B(q) w = F: f_z = (R e_z) . F_p,
// mu = Q^-T F_Omega, tau = F_eta. Errors are reference - actual; integrals by
// the rectangle rule over the sample time the simulator passes in, clamped to
// +-integral_limit.
//
// With a rotor band (the airframe's rotor limits), the demanded [f_z, mu] is
// allocated to four rotor forces inside [f_min, f_max] (ControlAllocator,
// priority or clip) and the allocated wrench is what the loop commands.
// Anti-windup by conditional integration: while the previous sample's
// allocation saturated, the position and attitude integrators may shrink but
// not grow; while the tilt limit clips phi_d or theta_d, the x and y
// integrators likewise (the tilt is the position loop's actuator).
//
// Gains and the nominal model's payload can be changed between samples
// (SetGains, SetNominalPayload) without losing the integrators or the
// previous tilt references: a re-tuned or re-modelled loop continues smoothly.
//
//   CascadedPidController pid(PidGains::Named("set4", 3),
//                             AerialManipulatorParameters::Seed(), {});
//   ... fly a while, then the arm picks up 0.2 kg and the controller is told:
//   pid.SetNominalPayload(0.2);

#include <memory>
#include <optional>

#include "sera/models/aerial_manipulator.h"
#include "sera/models/control_allocation.h"
#include "sera/models/fixed_link_dynamics.h"
#include "sera/tuning/controller.h"
#include "sera/tuning/pid_gains.h"

namespace sera::tuning {

struct CascadedPidOptions {
  /// |integral of e| limit per loop (m s or rad s).
  double integral_limit = 10.0;
  bool reference_acceleration_feedforward = false;
  /// Limit on |phi_d| and |theta_d| (rad); none by default (the seed's
  /// loop). The embedded default airframe sets 30 deg (see its config).
  std::optional<double> tilt_limit_rad;
  /// The rotors' force band; unset: no allocation (the seed's idealised
  /// rotors give any wrench), and the loop commands the demand itself.
  std::optional<models::RotorBand> rotor_band;
  models::AllocationMode allocation = models::AllocationMode::kPriority;
  bool IsValid(std::string* why) const;
};

class CascadedPidController final : public Controller {
 public:
  /// Throws std::invalid_argument for gains of the wrong size, negative gains,
  /// invalid options or an invalid nominal model.
  CascadedPidController(const PidGains& gains,
                        const models::AerialManipulatorParameters& nominal_model,
                        const CascadedPidOptions& options);
  /// The same with a nominal model shared by many controllers (a tuning's
  /// flights of one plant): lanes flying them compute their torques in one
  /// batch without comparing the models (LaneFlights). Throws
  /// std::invalid_argument for a null model too.
  CascadedPidController(const PidGains& gains, std::shared_ptr<const models::FixedLinkDynamics> nominal_model,
                        const CascadedPidOptions& options);

  void Reset() override;
  ControlCommand Update(const ControllerInput& input) override;
  void UpdateInto(const ControllerInput& input, ControlCommand* command) override;
  std::string Name() const override { return "cascaded-pid"; }
  /// The nominal model: the update is split at its computed torque (5.22).
  const models::FixedLinkDynamics* ComputedTorqueModel() const override { return model_.get(); }
  void BeginUpdate(const ControllerInput& input, double* desired_acceleration, ControlCommand* command) override;
  void FinishUpdate(const double* force, const models::FixedLinkDynamics::EulerSinCos& euler,
                    ControlCommand* command) override;

  /// New gains from the next sample on; integrals and the previous tilt
  /// references are kept. Throws std::invalid_argument (as the constructor)
  /// and then leaves the controller unchanged.
  void SetGains(const PidGains& gains);
  /// The nominal model's payload m_p (kg, >= 0) from the next sample on,
  /// integrals kept. Throws std::invalid_argument for a negative or
  /// non-finite mass and then leaves the controller unchanged.
  void SetNominalPayload(double payload_kg);
  const PidGains& gains() const { return gains_; }
  const models::AerialManipulatorParameters& nominal_model() const { return model_->parameters(); }
  /// Integral of each loop's error (m s or rad s), in PidGains variable order.
  const Eigen::VectorXd& integrals() const { return integral_; }
  /// Whether the last sample's allocation saturated (false without a band).
  bool saturated() const { return saturated_; }

  // For linear analysis (tuning/closed_loop_linearization.h).
  /// One sample with the loop broken at the tilt references: the position
  /// loop computes phi_d, theta_d (returned) while the attitude loop follows
  /// `tilt` instead. UpdateInto is this with tilt = the returned value.
  Eigen::Vector2d UpdateWithTilt(const ControllerInput& input, const Eigen::Vector2d& tilt, ControlCommand* command);
  /// The controller's state z as one vector: the integrals (PidGains variable
  /// order), then the previous sample's tilt references phi_d, theta_d.
  Eigen::VectorXd LinearState() const;
  /// Sets z (size num_variables + 2); the controller then runs on (not its
  /// first sample), unsaturated and with the tilt unclipped.
  void SetLinearState(const Eigen::VectorXd& z);

 private:
  // hold: conditional integration, the integral may shrink but not grow.
  double Integrate(int variable, double error, double sample_time_s, bool hold = false);
  void Allocate(ControlCommand* command);
  // The position loop: sigma[0..2] and the tilt references (clipped) it asks for.
  Eigen::Vector2d PositionLoop(const ControllerInput& input, double* sigma);
  // Attitude and joint loops following `tilt`, computed torque, allocation.
  void InnerLoops(const ControllerInput& input, const Eigen::Vector2d& tilt, double* sigma, ControlCommand* command);
  // InnerLoops up to the computed torque: sigma[3..], the attitude reference.
  void AttitudeAndJointLoops(const ControllerInput& input, const Eigen::Vector2d& tilt, double* sigma,
                             ControlCommand* command);

  PidGains gains_;
  // The nominal model (computed torque), never changed in place (a new
  // payload makes a new one), so controllers may share it.
  std::shared_ptr<const models::FixedLinkDynamics> model_;
  CascadedPidOptions options_;
  Eigen::VectorXd integral_;
  Eigen::Vector2d previous_tilt_reference_ = Eigen::Vector2d::Zero();
  bool first_sample_ = true;
  std::optional<models::ControlAllocator> allocator_;
  bool saturated_ = false;       // the last allocation saturated
  bool tilt_clipped_ = false;    // the last tilt reference was clipped
};

}  // namespace sera::tuning
