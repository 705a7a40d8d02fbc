#include "sera/tuning/cascaded_pid_controller.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "sera/models/angles.h"

namespace sera::tuning {

using models::VectorQ;
using models::VectorW;

bool CascadedPidOptions::IsValid(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (!(integral_limit > 0.0))
    return fail("controller.integral_limit: expected > 0, got " + std::to_string(integral_limit));
  if (tilt_limit_rad && !(*tilt_limit_rad > 0.0 && *tilt_limit_rad < std::numbers::pi / 2))
    return fail("controller.tilt_limit_deg: expected 0 < value < 90");
  if (rotor_band) {
    try {
      rotor_band->Validate("plant.rotor_force_limits");
    } catch (const std::invalid_argument& e) {
      return fail(e.what());
    }
  }
  return true;
}

CascadedPidController::CascadedPidController(const PidGains& gains,
                                             const models::AerialManipulatorParameters& nominal,
                                             const CascadedPidOptions& options)
    : CascadedPidController(gains, std::make_shared<const models::FixedLinkDynamics>(nominal), options) {}

CascadedPidController::CascadedPidController(const PidGains& gains,
                                             std::shared_ptr<const models::FixedLinkDynamics> nominal_model,
                                             const CascadedPidOptions& options)
    : gains_(gains), model_(std::move(nominal_model)), options_(options) {
  if (!model_) throw std::invalid_argument("controller: expected a nominal model, got none");
  const models::AerialManipulatorParameters& nominal = model_->parameters();
  if (gains_.num_links() != nominal.num_links()) {
    throw std::invalid_argument("gains: expected " + std::to_string(3 * nominal.dofs()) +
                                " gains for a " + std::to_string(nominal.num_links()) +
                                "-link arm, got " + std::to_string(3 * gains_.num_variables()));
  }
  gains_.Validate();
  std::string why;
  if (!options_.IsValid(&why)) throw std::invalid_argument(why);
  if (options_.rotor_band)
    allocator_.emplace(models::RotorMixing(nominal.rotor_arm_length_m, nominal.drag_thrust_ratio()),
                       *options_.rotor_band, options_.allocation);
  Reset();
}

void CascadedPidController::SetGains(const PidGains& gains) {
  if (gains.num_links() != model_->num_links()) {
    throw std::invalid_argument("gains: expected " + std::to_string(3 * (models::kBaseDofs + model_->num_links())) + " gains for a " +
                                std::to_string(model_->num_links()) + "-link arm, got " +
                                std::to_string(3 * gains.num_variables()));
  }
  gains.Validate();
  gains_ = gains;
}

void CascadedPidController::SetNominalPayload(double payload_kg) {
  if (!(std::isfinite(payload_kg) && payload_kg >= 0.0))
    throw std::invalid_argument("nominal payload_kg: expected >= 0, got " + std::to_string(payload_kg));
  models::AerialManipulatorParameters p = model_->parameters();
  p.payload_kg = payload_kg;
  model_ = std::make_shared<const models::FixedLinkDynamics>(p);
}

void CascadedPidController::Reset() {
  integral_ = Eigen::VectorXd::Zero(gains_.num_variables());
  previous_tilt_reference_.setZero();
  first_sample_ = true;
  saturated_ = tilt_clipped_ = false;
}

double CascadedPidController::Integrate(int variable, double error, double ts, bool hold) {
  double& i = integral_[variable];
  const double next = std::clamp(i + error * ts, -options_.integral_limit, options_.integral_limit);
  if (!hold || std::abs(next) <= std::abs(i)) i = next;
  return i;
}

ControlCommand CascadedPidController::Update(const ControllerInput& in) {
  ControlCommand command;
  UpdateInto(in, &command);
  return command;
}

void CascadedPidController::UpdateInto(const ControllerInput& in, ControlCommand* command) {
  VectorQ<double> sigma(models::kBaseDofs + model_->num_links());
  const Eigen::Vector2d tilt = PositionLoop(in, sigma.data());
  InnerLoops(in, tilt, sigma.data(), command);
}

void CascadedPidController::BeginUpdate(const ControllerInput& in, double* desired_acceleration,
                                        ControlCommand* command) {
  const Eigen::Vector2d tilt = PositionLoop(in, desired_acceleration);
  AttitudeAndJointLoops(in, tilt, desired_acceleration, command);
}

Eigen::Vector2d CascadedPidController::UpdateWithTilt(const ControllerInput& in, const Eigen::Vector2d& tilt,
                                                      ControlCommand* command) {
  VectorQ<double> sigma(models::kBaseDofs + model_->num_links());
  const Eigen::Vector2d asked = PositionLoop(in, sigma.data());
  InnerLoops(in, tilt, sigma.data(), command);
  return asked;
}

Eigen::VectorXd CascadedPidController::LinearState() const {
  Eigen::VectorXd z(integral_.size() + 2);
  z << integral_, previous_tilt_reference_;
  return z;
}

void CascadedPidController::SetLinearState(const Eigen::VectorXd& z) {
  if (z.size() != integral_.size() + 2)
    throw std::invalid_argument("controller state: expected " + std::to_string(integral_.size() + 2) + " entries");
  integral_ = z.head(integral_.size());
  previous_tilt_reference_ = z.tail<2>();
  first_sample_ = false;
  saturated_ = tilt_clipped_ = false;
}

Eigen::Vector2d CascadedPidController::PositionLoop(const ControllerInput& in, double* sigma) {
  const double g = model_->parameters().gravity_mps2;
  const double ts = in.sample_time_s;
  if (!(ts > 0.0)) throw std::invalid_argument("controller input: sample_time_s must be > 0");
  const ReferenceSample& ref = in.reference;

  // Desired translational acceleration.
  for (int a = 0; a < 3; ++a) {
    const PidTriple& k = gains_[a];
    const double e = ref.position[a] - in.q[a];
    const double e_rate = ref.velocity[a] - in.qd[a];
    sigma[a] = k.kp * e + k.ki * Integrate(a, e, ts, saturated_ || (a < 2 && tilt_clipped_)) + k.kd * e_rate;
    if (options_.reference_acceleration_feedforward) sigma[a] += ref.acceleration[a];
  }

  // Desired roll and pitch from the thrust direction at the current yaw.
  const double psi = in.q[5];
  const double cy = std::cos(psi), sy = std::sin(psi);
  const Eigen::Vector3d thrust(sigma[0], sigma[1], sigma[2] + g);
  const double bx = cy * thrust[0] + sy * thrust[1];
  const double by = -sy * thrust[0] + cy * thrust[1];
  const double bz = thrust[2];
  double theta_d = std::atan2(bx, bz);
  double phi_d = std::atan2(-by, std::sqrt(bx * bx + bz * bz));
  if (options_.tilt_limit_rad) {
    const double limit = *options_.tilt_limit_rad;
    tilt_clipped_ = std::abs(theta_d) > limit || std::abs(phi_d) > limit;
    theta_d = std::clamp(theta_d, -limit, limit);
    phi_d = std::clamp(phi_d, -limit, limit);
  }
  return Eigen::Vector2d(phi_d, theta_d);
}

void CascadedPidController::InnerLoops(const ControllerInput& in, const Eigen::Vector2d& tilt, double* sigma,
                                       ControlCommand* command) {
  AttitudeAndJointLoops(in, tilt, sigma, command);
  // Computed torque (5.22) with the nominal model.
  Eigen::Matrix<double, models::kMaxDofs, 1> force;
  models::FixedLinkDynamics::EulerSinCos euler;
  model_->InverseDynamics(in.q.data(), in.qd.data(), sigma, force.data(), &euler);
  FinishUpdate(force.data(), euler, command);
}

void CascadedPidController::AttitudeAndJointLoops(const ControllerInput& in, const Eigen::Vector2d& tilt,
                                                  double* sigma, ControlCommand* command) {
  const int n = model_->num_links();
  const double ts = in.sample_time_s;
  const ReferenceSample& ref = in.reference;
  const Eigen::Vector2d tilt_rate =
      first_sample_ ? Eigen::Vector2d::Zero() : Eigen::Vector2d((tilt - previous_tilt_reference_) / ts);
  previous_tilt_reference_ = tilt;
  first_sample_ = false;

  // Attitude loop.
  const Eigen::Vector3d attitude_ref(tilt[0], tilt[1], ref.yaw);
  const Eigen::Vector3d attitude_rate_ref(tilt_rate[0], tilt_rate[1], ref.yaw_rate);
  for (int a = 0; a < 3; ++a) {
    const PidTriple& k = gains_[3 + a];
    double e = attitude_ref[a] - in.q[3 + a];
    if (a == 2) e = models::WrapToPi(e);  // shortest way round in yaw
    const double e_rate = attitude_rate_ref[a] - in.qd[3 + a];
    sigma[3 + a] = k.kp * e + k.ki * Integrate(3 + a, e, ts, saturated_) + k.kd * e_rate;
  }

  // Joint loops.
  for (int i = 0; i < n; ++i) {
    const PidTriple& k = gains_[6 + i];
    const double e = ref.joints[i] - in.q[6 + i];
    const double e_rate = ref.joint_rates[i] - in.qd[6 + i];
    sigma[6 + i] = k.kp * e + k.ki * Integrate(6 + i, e, ts) + k.kd * e_rate;
  }

  command->attitude_reference = attitude_ref;
}

void CascadedPidController::FinishUpdate(const double* force_data, const models::FixedLinkDynamics::EulerSinCos& euler,
                                         ControlCommand* command) {
  const int n = model_->num_links();
  // The least-squares fit of the available inputs to the computed torque,
  // in the types InnerLoops always had (so the arithmetic is the same).
  Eigen::Matrix<double, models::kMaxDofs, 1> force;
  for (int i = 0; i < models::kBaseDofs + n; ++i) force[i] = force_data[i];
  // w: f_z = (R e_z) . F_p, tau = F_eta, and mu from Q^T mu = F_Omega, solved
  // in closed form (Q^T is [1 0 0; 0 cf -sf; -st sf ct cf ct], det = cos theta),
  // with the sines and cosines the inverse dynamics took.
  const double cf = euler.cos[0], sf = euler.sin[0];
  const double ct = euler.cos[1], st = euler.sin[1];
  const double cp = euler.cos[2], sp = euler.sin[2];
  const Eigen::Vector3d body_z(cp * st * cf + sp * sf, sp * st * cf - cp * sf, ct * cf);  // R e_z
  const double f1 = force[4], r2 = force[5] + st * force[3];
  Eigen::VectorXd& w = command->w;
  w.resize(4 + n);  // no allocation once sized
  w[0] = body_z.dot(force.head<3>());
  w[1] = force[3];
  w[2] = cf * f1 + sf * r2 / ct;
  w[3] = -sf * f1 + cf * r2 / ct;
  w.tail(n) = force.segment(6, n);
  Allocate(command);
}

void CascadedPidController::Allocate(ControlCommand* command) {
  command->demand_known = allocator_.has_value();
  command->saturated = false;
  if (!allocator_) return;
  Eigen::VectorXd& w = command->w;
  const models::Allocation a = allocator_->Allocate(w.head<4>());
  command->demanded_rotor_forces = a.demanded_forces;
  command->saturated = saturated_ = a.saturated;
  // A demand inside the band stays bit-for-bit the loop's own wrench.
  if (a.saturated) w.head<4>() = allocator_->mixing().Wrench(a.forces);
}

}  // namespace sera::tuning
