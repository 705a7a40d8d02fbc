#pragma once
// Implementation of AerialManipulator<T>; include only to instantiate a new
// scalar type (e.g. ceres::Jet for exact linearisation).

#include <cmath>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <Eigen/LU>

#include "models/aerial_manipulator.h"

namespace sera::models {

template <typename T>
Matrix3<T> EulerZyxRotation(const T& phi, const T& theta, const T& psi) {
  using std::cos;
  using std::sin;
  const T cf = cos(phi), sf = sin(phi), ct = cos(theta), st = sin(theta), cp = cos(psi),
          sp = sin(psi);
  Matrix3<T> r;
  r << cp * ct, cp * st * sf - sp * cf, cp * st * cf + sp * sf,  //
      sp * ct, sp * st * sf + cp * cf, sp * st * cf - cp * sf,   //
      -st, ct * sf, ct * cf;
  return r;
}

template <typename T>
Matrix3<T> EulerRateToBodyRate(const T& phi, const T& theta) {
  using std::cos;
  using std::sin;
  const T cf = cos(phi), sf = sin(phi), ct = cos(theta), st = sin(theta);
  Matrix3<T> q;
  q << T(1), T(0), -st,  //
      T(0), cf, sf * ct,  //
      T(0), -sf, cf * ct;
  return q;
}

namespace internal {

template <typename T>
Matrix3<T> Skew(const Vector3<T>& v) {
  Matrix3<T> s;
  s << T(0), -v[2], v[1], v[2], T(0), -v[0], -v[1], v[0], T(0);
  return s;
}

// Per-state kinematic quantities shared by every body.
template <typename T>
struct Kinematics {
  Matrix3<T> rotation;         // R
  Matrix3<T> euler_to_body;    // Q
  Vector3<T> body_rate;        // omega_b = Q Omega'
  Vector3<T> body_rate_bias;   // Q' Omega': omega_b' when Omega'' = 0
  std::vector<T> s, s_rate;    // cumulative joint angles and rates
  std::vector<Vector3<T>> u, du;  // u(s_j) and du/ds at s_j
};

template <typename T>
Kinematics<T> ComputeKinematics(const VectorQ<T>& q, const VectorQ<T>& qd, int num_links) {
  using std::cos;
  using std::sin;
  Kinematics<T> k;
  const T& phi = q[3];
  const T& theta = q[4];
  k.rotation = EulerZyxRotation(phi, theta, q[5]);
  k.euler_to_body = EulerRateToBodyRate(phi, theta);
  const Vector3<T> euler_rate = qd.template segment<3>(3);
  k.body_rate = k.euler_to_body * euler_rate;
  const T cf = cos(phi), sf = sin(phi), ct = cos(theta), st = sin(theta);
  const T& fd = euler_rate[0];
  const T& td = euler_rate[1];
  Matrix3<T> q_dot;  // dQ/dt
  q_dot << T(0), T(0), -ct * td,  //
      T(0), -sf * fd, cf * ct * fd - sf * st * td,  //
      T(0), -cf * fd, -sf * ct * fd - cf * st * td;
  k.body_rate_bias = q_dot * euler_rate;
  k.s.resize(num_links);
  k.s_rate.resize(num_links);
  k.u.resize(num_links);
  k.du.resize(num_links);
  T s(0), sd(0);
  for (int j = 0; j < num_links; ++j) {
    s += q[kBaseDofs + j];
    sd += qd[kBaseDofs + j];
    k.s[j] = s;
    k.s_rate[j] = sd;
    const T c = cos(s), sn = sin(s);
    k.u[j] = Vector3<T>(c, T(0), -sn);
    k.du[j] = Vector3<T>(-sn, T(0), -c);
  }
  return k;
}

}  // namespace internal

template <typename T>
AerialManipulator<T>::AerialManipulator(const AerialManipulatorParameters& parameters)
    : parameters_(parameters), num_links_(parameters.num_links()) {
  parameters_.Validate();
  for (int i = 0; i < num_links_; ++i) {
    ArmPoint cog{i, {}, parameters_.links[i].mass_kg};
    for (int j = 0; j < i; ++j) cog.coefficients.push_back(parameters_.links[j].length_m);
    cog.coefficients.push_back(0.5 * parameters_.links[i].length_m);
    points_.push_back(cog);
  }
  if (parameters_.payload_kg > 0.0) {
    ArmPoint payload{num_links_ - 1, {}, parameters_.payload_kg};
    for (int j = 0; j < num_links_; ++j) payload.coefficients.push_back(parameters_.links[j].length_m);
    points_.push_back(payload);
  }
}

template <typename T>
void AerialManipulator<T>::ComputeTerms(const VectorQ<T>& q, const VectorQ<T>& qd,
                                        DynamicsTerms<T>* terms) const {
  using internal::Skew;
  const int n = num_links_;
  const int dof = dofs();
  const auto kin = internal::ComputeKinematics(q, qd, n);
  const Matrix3<T>& rot = kin.rotation;
  const Matrix3<T>& qm = kin.euler_to_body;
  const Vector3<T>& wb = kin.body_rate;
  const Vector3<T>& wb_bias = kin.body_rate_bias;
  const T g(parameters_.gravity_mps2);
  const Vector3<T> gravity_body = rot.transpose() * Vector3<T>(T(0), T(0), g);

  MatrixQ<T>& mass = terms->mass;
  VectorQ<T>& coriolis = terms->coriolis;
  VectorQ<T>& gravity = terms->gravity;
  mass.setZero(dof, dof);
  coriolis.setZero(dof);
  gravity.setZero(dof);

  // Quadrotor body: translation, then rotation with J_w = [0 Q 0].
  const T mb(parameters_.body_mass_kg);
  mass.template block<3, 3>(0, 0).diagonal().array() += mb;
  gravity[2] += mb * g;
  const Vector3<T> ib = parameters_.body_inertia_diag_kgm2.template cast<T>();
  const Matrix3<T> ib_q = ib.asDiagonal() * qm;
  mass.template block<3, 3>(3, 3) += qm.transpose() * ib_q;
  coriolis.template segment<3>(3) +=
      qm.transpose() * (ib.cwiseProduct(wb_bias) + wb.cross(ib.cwiseProduct(wb)));

  // Translational Jacobian of an arm point in body coordinates,
  // J = [R^T | -r^ Q | D], and its bias acceleration J' q'.
  Eigen::Matrix<T, 3, Eigen::Dynamic, 0, 3, kMaxDofs> jac(3, dof);
  for (const ArmPoint& point : points_) {
    Vector3<T> r = Vector3<T>::Zero(), r_rate = Vector3<T>::Zero(), r_acc_bias = Vector3<T>::Zero();
    jac.setZero();
    for (int j = 0; j <= point.last_link; ++j) {
      const T c(point.coefficients[j]);
      r += c * kin.u[j];
      r_rate += c * kin.s_rate[j] * kin.du[j];
      r_acc_bias -= c * kin.s_rate[j] * kin.s_rate[j] * kin.u[j];
      // d r / d eta_m = sum_{j >= m} c_j du_j
      for (int m = 0; m <= j; ++m) jac.col(kBaseDofs + m) += c * kin.du[j];
    }
    jac.template block<3, 3>(0, 0) = rot.transpose();
    jac.template block<3, 3>(0, 3) = -Skew(r) * qm;
    const Vector3<T> bias =
        wb_bias.cross(r) + wb.cross(wb.cross(r)) + T(2) * wb.cross(r_rate) + r_acc_bias;
    const T m(point.mass);
    mass.noalias() += m * jac.transpose() * jac;
    coriolis.noalias() += m * jac.transpose() * bias;
    gravity.noalias() += m * jac.transpose() * gravity_body;
  }

  // Link rotations: omega_i = omega_b + e_y s_i', J_w = [0 | Q | e_y..e_y 0..0].
  for (int i = 0; i < n; ++i) {
    using std::cos;
    using std::sin;
    const Vector3<T> d = parameters_.links[i].inertia_diag_kgm2.template cast<T>();
    const T c = cos(kin.s[i]), sn = sin(kin.s[i]);
    Matrix3<T> ry;  // link frame to body frame: Ry(s_i)
    ry << c, T(0), sn, T(0), T(1), T(0), -sn, T(0), c;
    const Matrix3<T> inertia = ry * d.asDiagonal() * ry.transpose();
    const Vector3<T> ey(T(0), T(1), T(0));
    const Vector3<T> omega = wb + kin.s_rate[i] * ey;
    const Vector3<T> alpha_bias = wb_bias + kin.s_rate[i] * wb.cross(ey);
    jac.setZero();
    jac.template block<3, 3>(0, 3) = qm;
    for (int m = 0; m <= i; ++m) jac(1, kBaseDofs + m) = T(1);
    mass.noalias() += jac.transpose() * inertia * jac;
    coriolis.noalias() += jac.transpose() * (inertia * alpha_bias + omega.cross(inertia * omega));
  }
}

template <typename T>
MatrixQW<T> AerialManipulator<T>::InputMatrix(const VectorQ<T>& q) const {
  MatrixQW<T> b = MatrixQW<T>::Zero(dofs(), num_inputs());
  const Matrix3<T> rot = EulerZyxRotation(q[3], q[4], q[5]);
  b.template block<3, 1>(0, 0) = rot.col(2);
  b.template block<3, 3>(3, 1) = EulerRateToBodyRate(q[3], q[4]).transpose();
  for (int i = 0; i < num_links_; ++i) b(kBaseDofs + i, 4 + i) = T(1);
  return b;
}

template <typename T>
VectorQ<T> AerialManipulator<T>::Acceleration(const VectorQ<T>& q, const VectorQ<T>& qd,
                                              const VectorW<T>& w) const {
  DynamicsTerms<T> terms;
  ComputeTerms(q, qd, &terms);
  const VectorQ<T> rhs = InputMatrix(q) * w - terms.coriolis - terms.gravity;
  return terms.mass.llt().solve(rhs);
}

template <typename T>
VectorW<T> AerialManipulator<T>::HoverInput(const VectorQ<T>& q) const {
  // With q' = 0 and q'' = 0 the required generalized force is G(q); fit it with
  // B(q) w. Exactly solvable when the body is level (thrust along world z).
  DynamicsTerms<T> terms;
  const VectorQ<T> zero = VectorQ<T>::Zero(dofs());
  ComputeTerms(q, zero, &terms);
  const MatrixQW<T> b = InputMatrix(q);
  VectorW<T> w(num_inputs());
  w[0] = b.template block<3, 1>(0, 0).dot(terms.gravity.template head<3>());
  w.template segment<3>(1) =
      b.template block<3, 3>(3, 1).transpose().inverse() * terms.gravity.template segment<3>(3);
  w.tail(num_links_) = terms.gravity.tail(num_links_);
  return w;
}

template <typename T>
T AerialManipulator<T>::KineticEnergy(const VectorQ<T>& q, const VectorQ<T>& qd) const {
  const auto kin = internal::ComputeKinematics(q, qd, num_links_);
  const Vector3<T> p_rate = qd.template head<3>();
  const Vector3<T> ib = parameters_.body_inertia_diag_kgm2.template cast<T>();
  T energy = T(0.5 * parameters_.body_mass_kg) * p_rate.squaredNorm() +
             T(0.5) * kin.body_rate.dot(ib.cwiseProduct(kin.body_rate));
  for (const ArmPoint& point : points_) {
    Vector3<T> r = Vector3<T>::Zero(), r_rate = Vector3<T>::Zero();
    for (int j = 0; j <= point.last_link; ++j) {
      r += T(point.coefficients[j]) * kin.u[j];
      r_rate += T(point.coefficients[j]) * kin.s_rate[j] * kin.du[j];
    }
    const Vector3<T> v = p_rate + kin.rotation * (kin.body_rate.cross(r) + r_rate);
    energy += T(0.5 * point.mass) * v.squaredNorm();
  }
  for (int i = 0; i < num_links_; ++i) {
    // Angular velocity in link coordinates: R_i^T (omega_b + e_y s_i').
    using std::cos;
    using std::sin;
    const T c = cos(kin.s[i]), sn = sin(kin.s[i]);
    Matrix3<T> ry;
    ry << c, T(0), sn, T(0), T(1), T(0), -sn, T(0), c;
    const Vector3<T> omega_link =
        ry.transpose() * (kin.body_rate + Vector3<T>(T(0), kin.s_rate[i], T(0)));
    const Vector3<T> d = parameters_.links[i].inertia_diag_kgm2.template cast<T>();
    energy += T(0.5) * omega_link.dot(d.cwiseProduct(omega_link));
  }
  return energy;
}

template <typename T>
T AerialManipulator<T>::PotentialEnergy(const VectorQ<T>& q) const {
  const T g(parameters_.gravity_mps2);
  return T(parameters_.total_mass_kg()) * g * CentreOfMass(q)[2];
}

template <typename T>
Vector3<T> AerialManipulator<T>::EndEffectorPosition(const VectorQ<T>& q) const {
  const VectorQ<T> zero = VectorQ<T>::Zero(dofs());
  const auto kin = internal::ComputeKinematics(q, zero, num_links_);
  Vector3<T> r = Vector3<T>::Zero();
  for (int j = 0; j < num_links_; ++j) r += T(parameters_.links[j].length_m) * kin.u[j];
  return q.template head<3>() + kin.rotation * r;
}

template <typename T>
Vector3<T> AerialManipulator<T>::EndEffectorVelocity(const VectorQ<T>& q,
                                                     const VectorQ<T>& qd) const {
  const auto kin = internal::ComputeKinematics(q, qd, num_links_);
  Vector3<T> r = Vector3<T>::Zero(), r_rate = Vector3<T>::Zero();
  for (int j = 0; j < num_links_; ++j) {
    r += T(parameters_.links[j].length_m) * kin.u[j];
    r_rate += T(parameters_.links[j].length_m) * kin.s_rate[j] * kin.du[j];
  }
  return qd.template head<3>() + kin.rotation * (kin.body_rate.cross(r) + r_rate);
}

template <typename T>
std::vector<Vector3<T>> AerialManipulator<T>::LinkCogPositions(const VectorQ<T>& q) const {
  const VectorQ<T> zero = VectorQ<T>::Zero(dofs());
  const auto kin = internal::ComputeKinematics(q, zero, num_links_);
  std::vector<Vector3<T>> cogs;
  for (int i = 0; i < num_links_; ++i) {
    const ArmPoint& point = points_[i];
    Vector3<T> r = Vector3<T>::Zero();
    for (int j = 0; j <= point.last_link; ++j) r += T(point.coefficients[j]) * kin.u[j];
    cogs.push_back(q.template head<3>() + kin.rotation * r);
  }
  return cogs;
}

template <typename T>
Vector3<T> AerialManipulator<T>::CentreOfMass(const VectorQ<T>& q) const {
  Vector3<T> weighted = T(parameters_.body_mass_kg) * q.template head<3>();
  const auto cogs = LinkCogPositions(q);
  for (int i = 0; i < num_links_; ++i) weighted += T(parameters_.links[i].mass_kg) * cogs[i];
  if (parameters_.payload_kg > 0.0) weighted += T(parameters_.payload_kg) * EndEffectorPosition(q);
  return weighted / T(parameters_.total_mass_kg());
}

template <typename T>
Vector3<T> AerialManipulator<T>::LinearMomentum(const VectorQ<T>& q, const VectorQ<T>& qd) const {
  const auto kin = internal::ComputeKinematics(q, qd, num_links_);
  const Vector3<T> p_rate = qd.template head<3>();
  Vector3<T> momentum = T(parameters_.body_mass_kg) * p_rate;
  for (const ArmPoint& point : points_) {
    Vector3<T> r = Vector3<T>::Zero(), r_rate = Vector3<T>::Zero();
    for (int j = 0; j <= point.last_link; ++j) {
      r += T(point.coefficients[j]) * kin.u[j];
      r_rate += T(point.coefficients[j]) * kin.s_rate[j] * kin.du[j];
    }
    momentum += T(point.mass) * (p_rate + kin.rotation * (kin.body_rate.cross(r) + r_rate));
  }
  return momentum;
}

}  // namespace sera::models
