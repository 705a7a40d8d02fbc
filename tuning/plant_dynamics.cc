#include "sera/tuning/plant_dynamics.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace sera::tuning {

using models::VectorQ;
using models::VectorW;

void PlantOptions::Validate() const {
  // Checked also when off: the band is what feasibility is measured against.
  if (!(std::isfinite(rotor_limits.min_n) && rotor_limits.min_n >= 0.0))
    throw std::invalid_argument("plant.rotor_force_limits.min_n: expected a finite value >= 0 N, got " +
                                std::to_string(rotor_limits.min_n));
  if (rotor_limits.max_n && !(std::isfinite(*rotor_limits.max_n) && *rotor_limits.max_n > rotor_limits.min_n))
    throw std::invalid_argument("plant.rotor_force_limits.max_n: expected a finite value > min_n (" +
                                std::to_string(rotor_limits.min_n) + " N), got " + std::to_string(*rotor_limits.max_n));
  if (!(actuator_lag.rotor_time_constant_s >= 0.0 && actuator_lag.rotor_time_constant_s <= 10.0))
    throw std::invalid_argument("plant.actuator_lag.rotor_time_constant_s: expected 0..10 s");
  if (!(actuator_lag.joint_time_constant_s >= 0.0 && actuator_lag.joint_time_constant_s <= 10.0))
    throw std::invalid_argument("plant.actuator_lag.joint_time_constant_s: expected 0..10 s");
}

models::RotorBand AirframeRotorBand(const models::AerialManipulatorParameters& p, const PlantOptions& o) {
  return {o.rotor_limits.min_n, o.rotor_limits.max_n.value_or(p.total_mass_kg() * p.gravity_mps2)};
}

PlantDynamics::PlantDynamics(const models::AerialManipulatorParameters& parameters,
                             const PlantOptions& options)
    : model_(parameters),
      dynamics_(parameters),
      mixing_(parameters.rotor_arm_length_m, parameters.drag_thrust_ratio()),
      options_(options),
      f_max_(AirframeRotorBand(parameters, options).max_n),
      dofs_(parameters.dofs()) {
  options_.Validate();
  SetCommand(Eigen::VectorXd::Zero(model_.num_inputs()));
}

int PlantDynamics::Dimension() const {
  return 2 * dofs_ + (options_.actuator_lag.enabled() ? 4 + model_.num_links() : 0);
}

void PlantDynamics::SetPayload(double payload_kg) {
  if (!(std::isfinite(payload_kg) && payload_kg >= 0.0))
    throw std::invalid_argument("payload_kg: expected >= 0, got " + std::to_string(payload_kg));
  models::AerialManipulatorParameters p = model_.parameters();
  p.payload_kg = payload_kg;
  model_ = models::AerialManipulator<double>(p);
  dynamics_ = models::FixedLinkDynamics(p);
}

const Eigen::VectorXd& PlantDynamics::SetCommand(const Eigen::VectorXd& w) {
  const int n = model_.num_links();
  Eigen::Vector4d f = mixing_.RotorForces(w.head<4>());
  demanded_rotor_forces_ = f;
  if (options_.rotor_limits.enabled) f = models::RotorMixing::Clip(f, options_.rotor_limits.min_n, f_max_);
  rotor_forces_ = f;
  joint_torques_ = w.tail(n);
  w_applied_.resize(4 + n);
  w_applied_.head<4>() = options_.rotor_limits.enabled ? mixing_.Wrench(f) : Eigen::Vector4d(w.head<4>());
  w_applied_.tail(n) = joint_torques_;
  return w_applied_;
}

void PlantDynamics::SetDisturbance(const double* wrench) {
  disturbed_ = wrench != nullptr;
  for (int i = 0; i < 6; ++i) external_[i] = wrench ? wrench[i] : 0.0;
}

Eigen::VectorXd PlantDynamics::InitialState(const Eigen::VectorXd& q, const Eigen::VectorXd& qd) const {
  Eigen::VectorXd x(Dimension());
  x.head(dofs_) = q;
  x.segment(dofs_, dofs_) = qd;
  if (options_.actuator_lag.enabled()) {
    const VectorW<double> hover = model_.HoverInput(VectorQ<double>(q));
    x.segment<4>(2 * dofs_) = mixing_.RotorForces(hover.head<4>());
    x.tail(model_.num_links()) = hover.tail(model_.num_links());
  }
  return x;
}

bool PlantDynamics::Derivative(double, const Eigen::VectorXd& x, Eigen::VectorXd& x_dot) {
  if (!x.allFinite()) return false;
  x_dot.head(dofs_) = x.segment(dofs_, dofs_);
  if (!options_.actuator_lag.enabled()) {
    dynamics_.Acceleration(x.data(), x.data() + dofs_, w_applied_.data(), x_dot.data() + dofs_,
                           disturbed_ ? external_ : nullptr);
    return x_dot.allFinite();
  }
  const int n = model_.num_links();
  VectorW<double> w(4 + n);
  const Eigen::Vector4d f = x.segment<4>(2 * dofs_);
  w.head<4>() = mixing_.Wrench(f);
  w.tail(n) = x.tail(n);
  const double tr = options_.actuator_lag.rotor_time_constant_s;
  const double tj = options_.actuator_lag.joint_time_constant_s;
  // A zero time constant means that actuator follows its command at once.
  x_dot.segment<4>(2 * dofs_) = tr > 0.0 ? Eigen::Vector4d((rotor_forces_ - f) / tr) : Eigen::Vector4d::Zero();
  if (tr == 0.0) w.head<4>() = w_applied_.head<4>();
  if (tj > 0.0) {
    x_dot.tail(n) = (joint_torques_ - x.tail(n)) / tj;
  } else {
    x_dot.tail(n).setZero();
    w.tail(n) = joint_torques_;
  }
  dynamics_.Acceleration(x.data(), x.data() + dofs_, w.data(), x_dot.data() + dofs_, disturbed_ ? external_ : nullptr);
  return x_dot.allFinite();
}

}  // namespace sera::tuning
