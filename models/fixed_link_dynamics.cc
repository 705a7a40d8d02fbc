#include "sera/models/fixed_link_dynamics.h"

#include <cmath>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace sera::models {

FixedLinkDynamics::FixedLinkDynamics(const AerialManipulatorParameters& parameters)
    : parameters_(parameters), num_links_(parameters.num_links()) {
  parameters_.Validate();
  for (int i = 0; i < num_links_; ++i) {
    Point& cog = points_[num_points_++];
    cog.last_link = i;
    for (int j = 0; j < i; ++j) cog.coefficients[j] = parameters_.links[j].length_m;
    cog.coefficients[i] = 0.5 * parameters_.links[i].length_m;
    cog.mass = parameters_.links[i].mass_kg;
  }
  if (parameters_.payload_kg > 0.0) {
    Point& payload = points_[num_points_++];
    payload.last_link = num_links_ - 1;
    for (int j = 0; j < num_links_; ++j) payload.coefficients[j] = parameters_.links[j].length_m;
    payload.mass = parameters_.payload_kg;
  }
}

void FixedLinkDynamics::Acceleration(const double* q, const double* qd, const double* w, double* qdd) const {
  switch (num_links_) {
    case 1: return AccelerationN<1>(q, qd, w, qdd);
    case 2: return AccelerationN<2>(q, qd, w, qdd);
    case 3: return AccelerationN<3>(q, qd, w, qdd);
    case 4: return AccelerationN<4>(q, qd, w, qdd);
    case 5: return AccelerationN<5>(q, qd, w, qdd);
    case 6: return AccelerationN<6>(q, qd, w, qdd);
  }
}

template <int N>
void FixedLinkDynamics::AccelerationN(const double* q_ptr, const double* qd_ptr, const double* w_ptr,
                                      double* qdd_ptr) const {
  constexpr int D = kBaseDofs + N;
  using V3 = Eigen::Vector3d;
  using M3 = Eigen::Matrix3d;
  const Eigen::Map<const Eigen::Matrix<double, D, 1>> q(q_ptr), qd(qd_ptr);
  const Eigen::Map<const Eigen::Matrix<double, 4 + N, 1>> input(w_ptr);

  // Kinematics (internal::ComputeKinematics).
  const double cf = std::cos(q[3]), sf = std::sin(q[3]), ct = std::cos(q[4]), st = std::sin(q[4]);
  const double cp = std::cos(q[5]), sp = std::sin(q[5]);
  M3 rot, qm, q_dot;
  rot << cp * ct, cp * st * sf - sp * cf, cp * st * cf + sp * sf,  //
      sp * ct, sp * st * sf + cp * cf, sp * st * cf - cp * sf,     //
      -st, ct * sf, ct * cf;
  qm << 1.0, 0.0, -st,  //
      0.0, cf, sf * ct,  //
      0.0, -sf, cf * ct;
  const V3 euler_rate = qd.template segment<3>(3);
  const V3 w = qm * euler_rate;
  const double fd = euler_rate[0], td = euler_rate[1];
  q_dot << 0.0, 0.0, -ct * td,  //
      0.0, -sf * fd, cf * ct * fd - sf * st * td,  //
      0.0, -cf * fd, -sf * ct * fd - cf * st * td;
  const V3 wb_bias = q_dot * euler_rate;
  std::array<double, N> s_rate;
  std::array<V3, N> u, du;
  double s = 0.0, sd = 0.0;
  for (int j = 0; j < N; ++j) {
    s += q[kBaseDofs + j];
    sd += qd[kBaseDofs + j];
    s_rate[j] = sd;
    const double c = std::cos(s), sn = std::sin(s);
    u[j] = V3(c, 0.0, -sn);
    du[j] = V3(-sn, 0.0, -c);
  }
  const double g = parameters_.gravity_mps2;
  const V3 gravity_body = rot.transpose() * V3(0.0, 0.0, g);

  // Blocks of M_nu and the pieces of h_nu and G_nu (AerialManipulator::ComputeTerms).
  double mass_total = parameters_.body_mass_kg;
  V3 first_moment = V3::Zero();
  M3 rotational = parameters_.body_inertia_diag_kgm2.asDiagonal();
  Eigen::Matrix<double, 3, N> v_eta = Eigen::Matrix<double, 3, N>::Zero(), w_eta = v_eta;
  Eigen::Matrix<double, N, N> eta_eta = Eigen::Matrix<double, N, N>::Zero();
  V3 h_v = V3::Zero();
  V3 h_w = w.cross(rotational * w);
  Eigen::Matrix<double, N, 1> h_eta = Eigen::Matrix<double, N, 1>::Zero(), g_eta = h_eta;
  V3 g_w = V3::Zero();
  Eigen::Matrix<double, 3, N> d;
  for (int p = 0; p < num_points_; ++p) {
    const Point& point = points_[p];
    const double m = point.mass;
    V3 r = V3::Zero(), r_rate = V3::Zero(), r_acc_bias = V3::Zero();
    d.setZero();
    for (int j = 0; j <= point.last_link; ++j) {
      const double c = point.coefficients[j];
      r += c * u[j];
      r_rate += (c * s_rate[j]) * du[j];
      r_acc_bias -= (c * s_rate[j] * s_rate[j]) * u[j];
      for (int k = 0; k <= j; ++k) d.col(k) += c * du[j];
    }
    mass_total += m;
    first_moment += m * r;
    rotational += m * (r.squaredNorm() * M3::Identity() - r * r.transpose());
    v_eta += m * d;
    for (int k = 0; k <= point.last_link; ++k) w_eta.col(k) += m * r.cross(V3(d.col(k)));
    eta_eta += m * d.transpose() * d;
    const V3 bias = w.cross(w.cross(r)) + 2.0 * w.cross(r_rate) + r_acc_bias;
    h_v += m * bias;
    h_w += m * r.cross(bias);
    h_eta += m * d.transpose() * bias;
    g_w += m * r.cross(gravity_body);
    g_eta += m * d.transpose() * gravity_body;
  }
  const V3 ey(0.0, 1.0, 0.0);
  for (int i = 0; i < N; ++i) {
    const V3& diag = parameters_.links[i].inertia_diag_kgm2;
    const double c = u[i][0], sn = -u[i][2];
    M3 ry;
    ry << c, 0.0, sn, 0.0, 1.0, 0.0, -sn, 0.0, c;
    const M3 inertia = ry * diag.asDiagonal() * ry.transpose();
    const double iy = diag[1];
    rotational += inertia;
    for (int k = 0; k <= i; ++k) w_eta(1, k) += iy;
    eta_eta.topLeftCorner(i + 1, i + 1).array() += iy;
    const V3 omega = w + s_rate[i] * ey;
    const V3 torque = inertia * (s_rate[i] * w.cross(ey)) + omega.cross(inertia * omega);
    h_w += torque;
    h_eta.head(i + 1).array() += torque[1];
  }
  h_v += wb_bias.cross(first_moment);
  h_w += rotational * wb_bias;
  h_eta += w_eta.transpose() * wb_bias;

  // M = T^T M_nu T, the right-hand side B w - C q' - G.
  Eigen::Matrix<double, D, D> mass;
  M3 skew;
  skew << 0.0, -first_moment[2], first_moment[1], first_moment[2], 0.0, -first_moment[0], -first_moment[1],
      first_moment[0], 0.0;
  const M3 v_w = -rot * skew;
  mass.template block<3, 3>(0, 0) = mass_total * M3::Identity();
  mass.template block<3, 3>(0, 3) = v_w * qm;
  mass.template block<3, 3>(3, 0) = mass.template block<3, 3>(0, 3).transpose();
  mass.template block<3, 3>(3, 3) = qm.transpose() * rotational * qm;
  const Eigen::Matrix<double, 3, N> p_eta = rot * v_eta, euler_eta = qm.transpose() * w_eta;
  mass.template block<3, N>(0, kBaseDofs) = p_eta;
  mass.template block<N, 3>(kBaseDofs, 0) = p_eta.transpose();
  mass.template block<3, N>(3, kBaseDofs) = euler_eta;
  mass.template block<N, 3>(kBaseDofs, 3) = euler_eta.transpose();
  mass.template bottomRightCorner<N, N>() = eta_eta;

  Eigen::Matrix<double, D, 1> b;
  b.template head<3>() = rot.col(2) * input[0] - rot * h_v - V3(0.0, 0.0, mass_total * g);
  b.template segment<3>(3) = qm.transpose() * (input.template segment<3>(1) - h_w - g_w);
  b.template tail<N>() = input.template tail<N>() - h_eta - g_eta;

  // Cholesky M = L L^T in place, then the two triangular solves.
  for (int j = 0; j < D; ++j) {
    double diagonal = mass(j, j);
    for (int k = 0; k < j; ++k) diagonal -= mass(j, k) * mass(j, k);
    const double l_jj = std::sqrt(diagonal);
    mass(j, j) = l_jj;
    for (int i = j + 1; i < D; ++i) {
      double sum = mass(i, j);
      for (int k = 0; k < j; ++k) sum -= mass(i, k) * mass(j, k);
      mass(i, j) = sum / l_jj;
    }
  }
  for (int i = 0; i < D; ++i) {
    for (int k = 0; k < i; ++k) b[i] -= mass(i, k) * b[k];
    b[i] /= mass(i, i);
  }
  for (int i = D - 1; i >= 0; --i) {
    for (int k = i + 1; k < D; ++k) b[i] -= mass(k, i) * b[k];
    b[i] /= mass(i, i);
  }
  Eigen::Map<Eigen::Matrix<double, D, 1>> qdd(qdd_ptr);
  qdd = b;
}

}  // namespace sera::models
