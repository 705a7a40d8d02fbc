#include "sera/models/fixed_link_dynamics.h"

#include <algorithm>

#include "sera/models/fixed_link_lanes.h"
#include "sera/models/fixed_link_terms-inl.h"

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
  ForLinkCount(num_links_, [&](auto n) {
    Accelerate<double, decltype(n)::value>(parameters_, points_.data(), num_points_, q, qd, w, qdd, external);
  });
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
  ForLinkCount(num_links_, [&](auto n) { InverseDynamicsN<decltype(n)::value>(q, qd, qdd, force, euler); });
}

// force = M q'' + C q' + G, with M's blocks as in AccelerationN.
template <int N>
void FixedLinkDynamics::InverseDynamicsN(const double* q, const double* qd, const double* qdd, double* force,
                                         EulerSinCos* euler) const {
  constexpr int D = 3 + N;
  Blocks<double, N> blocks;
  ComputeBlocks<double, N>(parameters_, q, qd, points_.data(), num_points_, blocks);
  const Terms<double, N>& t = blocks.t;
  const auto& cm = blocks.cm;
  const auto& b = blocks.b;
  // Body-frame translational acceleration R^T p'' and the rest x.
  const Vec3T<double> p_body{t.rot[0][0] * qdd[0] + t.rot[1][0] * qdd[1] + t.rot[2][0] * qdd[2],
                    t.rot[0][1] * qdd[0] + t.rot[1][1] * qdd[1] + t.rot[2][1] * qdd[2],
                    t.rot[0][2] * qdd[0] + t.rot[1][2] * qdd[1] + t.rot[2][2] * qdd[2]};
  const double* x = qdd + 3;
  Vec3T<double> translational = t.mass_total * p_body + t.h_v;  // body frame, then R
  for (int i = 0; i < D; ++i) translational = translational + x[i] * Vec3T<double>{cm[0][i], cm[1][i], cm[2][i]};
  for (int i = 0; i < 3; ++i)
    force[i] = t.rot[i][0] * translational.x + t.rot[i][1] * translational.y + t.rot[i][2] * translational.z;
  force[2] += t.mass_total * parameters_.gravity_mps2;
  if (euler) {
    for (int i = 0; i < 3; ++i) euler->sin[i] = t.euler_sin[i], euler->cos[i] = t.euler_cos[i];
  }
  const Vec3T<double> angular = t.h_w + t.g_w;
  double rest[D];
  for (int j = 0; j < 3; ++j) rest[j] = t.qm[0][j] * angular.x + t.qm[1][j] * angular.y + t.qm[2][j] * angular.z;
  for (int k = 0; k < N; ++k) rest[3 + k] = t.h_eta[k] + t.g_eta[k];
  for (int i = 0; i < D; ++i) {
    double sum = rest[i] + cm[0][i] * p_body.x + cm[1][i] * p_body.y + cm[2][i] * p_body.z;
    for (int j = 0; j < D; ++j) sum += b[i][j] * x[j];
    force[3 + i] = sum;
  }
}

}  // namespace sera::models
