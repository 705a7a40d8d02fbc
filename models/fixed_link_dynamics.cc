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
  lanes::ByTail(lanes, std::min(count, lanes), [&](const lanes::InstructionSet& set, int first, int n) {
    set.kernel(parameters_, points_.data(), num_points_, q + first, qd + first, w + first, qdd + first, lanes, n,
               external ? external + first : nullptr);
  });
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

void FixedLinkDynamics::InverseDynamicsLanes(const double* q, const double* qd, const double* qdd, double* force,
                                             double* euler_sin, double* euler_cos, int lanes, int count) const {
  InverseDynamicsLanes(q, qd, qdd, force, euler_sin, euler_cos, lanes, count, nullptr);
}

void FixedLinkDynamics::InverseDynamicsLanes(const double* q, const double* qd, const double* qdd, double* force,
                                             double* euler_sin, double* euler_cos, int lanes, int count,
                                             double* kept) const {
  lanes::ByTail(lanes, std::min(count, lanes), [&](const lanes::InstructionSet& set, int first, int n) {
    set.inverse_dynamics_lanes(parameters_, points_.data(), num_points_, q + first, qd + first, qdd + first,
                               force + first, euler_sin ? euler_sin + first : nullptr,
                               euler_cos ? euler_cos + first : nullptr, lanes, n, kept ? kept + first : nullptr);
  });
}

void FixedLinkDynamics::AccelerationFromKept(const double* kept, const double* w, double* qdd, int lanes, int count,
                                             const double* external) const {
  lanes::ByTail(lanes, std::min(count, lanes), [&](const lanes::InstructionSet& set, int first, int n) {
    set.acceleration_kept_lanes(parameters_, kept + first, w + first, qdd + first, lanes, n,
                                external ? external + first : nullptr);
  });
}

int FixedLinkDynamics::KeptValuesPerLane() const { return lanes::KeptValuesPerLane(num_links_); }

bool FixedLinkDynamics::SameModel(const FixedLinkDynamics& other) const {
  const AerialManipulatorParameters &a = parameters_, &b = other.parameters_;
  if (a.body_mass_kg != b.body_mass_kg || a.body_inertia_diag_kgm2 != b.body_inertia_diag_kgm2 ||
      a.rotor_arm_length_m != b.rotor_arm_length_m || a.thrust_factor != b.thrust_factor ||
      a.drag_factor != b.drag_factor || a.payload_kg != b.payload_kg || a.gravity_mps2 != b.gravity_mps2 ||
      a.links.size() != b.links.size())
    return false;
  for (size_t i = 0; i < a.links.size(); ++i)
    if (a.links[i].length_m != b.links[i].length_m || a.links[i].mass_kg != b.links[i].mass_kg ||
        a.links[i].inertia_diag_kgm2 != b.links[i].inertia_diag_kgm2)
      return false;
  return true;  // the points follow from the parameters
}

}  // namespace sera::models
