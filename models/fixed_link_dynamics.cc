#include "sera/models/fixed_link_dynamics.h"

#include <algorithm>

#include "sera/models/fixed_link_lanes.h"

namespace sera::models {

FixedLinkDynamics::FixedLinkDynamics(const AerialManipulatorParameters& parameters)
    : parameters_(parameters), num_links_(parameters.num_links()) {
  parameters_.Validate();
  for (int i = 0; i < num_links_; ++i) {
    ArmPoint& cog = points_[num_points_++];
    cog.last_link = i;
    for (int j = 0; j < i; ++j) cog.coefficients[j] = parameters_.links[j].length_m;
    cog.coefficients[i] = 0.5 * parameters_.links[i].length_m;
    cog.mass = parameters_.links[i].mass_kg;
  }
  if (parameters_.payload_kg > 0.0) {
    ArmPoint& payload = points_[num_points_++];
    payload.last_link = num_links_ - 1;
    for (int j = 0; j < num_links_; ++j) payload.coefficients[j] = parameters_.links[j].length_m;
    payload.mass = parameters_.payload_kg;
  }
}

void FixedLinkDynamics::Acceleration(const double* q, const double* qd, const double* w, double* qdd) const {
  Acceleration(q, qd, w, qdd, nullptr);
}

void FixedLinkDynamics::Acceleration(const double* q, const double* qd, const double* w, double* qdd,
                                     const double* external) const {
  lanes::Widest().acceleration(parameters_, points_.data(), num_points_, q, qd, w, qdd, external);
}

void FixedLinkDynamics::AccelerationLanes(const double* q, const double* qd, const double* w, double* qdd,
                                          int lanes) const {
  AccelerationLanes(q, qd, w, qdd, lanes, lanes);
}

void FixedLinkDynamics::AccelerationLanes(const double* q, const double* qd, const double* w, double* qdd, int lanes,
                                          int count) const {
  AccelerationLanes(q, qd, w, qdd, lanes, count, nullptr);
}

void FixedLinkDynamics::AccelerationLanes(const double* q, const double* qd, const double* w, double* qdd, int lanes,
                                          int count, const double* external) const {
  lanes::Widest().kernel(parameters_, points_.data(), num_points_, q, qd, w, qdd, lanes, std::min(count, lanes),
                         external);
}

const char* FixedLinkDynamics::LaneInstructionSet() { return lanes::Widest().name; }
int FixedLinkDynamics::LaneWidth() { return lanes::Widest().width; }

void FixedLinkDynamics::InverseDynamics(const double* q, const double* qd, const double* qdd, double* force) const {
  InverseDynamics(q, qd, qdd, force, nullptr);
}

void FixedLinkDynamics::InverseDynamics(const double* q, const double* qd, const double* qdd, double* force,
                                        EulerSinCos* euler) const {
  lanes::Widest().inverse_dynamics(parameters_, points_.data(), num_points_, q, qd, qdd, force, euler);
}

}  // namespace sera::models
