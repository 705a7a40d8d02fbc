#pragma once
// Implementation of AerialManipulator<T>; include only to instantiate a new
// scalar type (e.g. ceres::Jet for exact linearisation).

#include <array>
#include <cmath>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <Eigen/LU>

#include "sera/models/aerial_manipulator.h"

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
  // Cumulative joint angles and rates, u(s_j) and du/ds at s_j. Fixed-size
  // arrays: this runs in every right-hand-side evaluation, so no heap.
  std::array<T, kMaxLinks> s, s_rate;
  std::array<Vector3<T>, kMaxLinks> u, du;
};

template <typename T>
Kinematics<T> ComputeKinematics(const VectorQ<T>& q, const VectorQ<T>& qd, int num_links) {
  using std::cos;
  using std::sin;
  Kinematics<T> k;
  // Each sine and cosine once: this runs in every right-hand-side evaluation.
  const T cf = cos(q[3]), sf = sin(q[3]), ct = cos(q[4]), st = sin(q[4]), cp = cos(q[5]), sp = sin(q[5]);
  k.rotation << cp * ct, cp * st * sf - sp * cf, cp * st * cf + sp * sf,  //
      sp * ct, sp * st * sf + cp * cf, sp * st * cf - cp * sf,            //
      -st, ct * sf, ct * cf;
  k.euler_to_body << T(1), T(0), -st,  //
      T(0), cf, sf * ct,               //
      T(0), -sf, cf * ct;
  const Vector3<T> euler_rate = qd.template segment<3>(3);
  k.body_rate = k.euler_to_body * euler_rate;
  const T& fd = euler_rate[0];
  const T& td = euler_rate[1];
  Matrix3<T> q_dot;  // dQ/dt
  q_dot << T(0), T(0), -ct * td,  //
      T(0), -sf * fd, cf * ct * fd - sf * st * td,  //
      T(0), -cf * fd, -sf * ct * fd - cf * st * td;
  k.body_rate_bias = q_dot * euler_rate;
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

// Solves A x = b for a small symmetric positive definite A by Cholesky,
// A = L L^T. Eigen's LLT calls GEMV kernels column by column, which costs more
// than the arithmetic at these sizes (at most 12 x 12).
template <typename T>
VectorQ<T> SolveSymmetricPositiveDefinite(MatrixQ<T> a, VectorQ<T> b) {
  using std::sqrt;
  const int n = static_cast<int>(a.rows());
  for (int j = 0; j < n; ++j) {
    T diagonal = a(j, j);
    for (int k = 0; k < j; ++k) diagonal -= a(j, k) * a(j, k);
    const T l_jj = sqrt(diagonal);
    a(j, j) = l_jj;
    for (int i = j + 1; i < n; ++i) {
      T sum = a(i, j);
      for (int k = 0; k < j; ++k) sum -= a(i, k) * a(j, k);
      a(i, j) = sum / l_jj;
    }
  }
  for (int i = 0; i < n; ++i) {  // L y = b
    for (int k = 0; k < i; ++k) b[i] -= a(i, k) * b[k];
    b[i] /= a(i, i);
  }
  for (int i = n - 1; i >= 0; --i) {  // L^T x = y
    for (int k = i + 1; k < n; ++k) b[i] -= a(k, i) * b[k];
    b[i] /= a(i, i);
  }
  return b;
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
  // Everything is first assembled in the quasi-velocities nu = [p', omega_b, eta']
  // = T q' with T = diag(I, Q, I), where each body's Jacobian is simple:
  // translation of an arm point J = [R^T | -r^ | D] (body coordinates), rotation
  // of link i J_w = [0 | I | e_y .. e_y 0 .. 0]. Then, exactly,
  //   M = T^T M_nu T,  C q' = T^T (M_nu T' q' + h_nu),  G = T^T G_nu,
  // where h_nu holds the velocity-product terms at T' q' = 0. The arm is planar
  // (r, dr/deta in the body x-z plane, joint axes along y), which makes most
  // cross terms one-dimensional and keeps this cheap: it runs in every
  // right-hand-side evaluation.
  const int n = num_links_;
  const int dof = dofs();
  const auto kin = internal::ComputeKinematics(q, qd, n);
  const Matrix3<T>& rot = kin.rotation;
  const Matrix3<T>& qm = kin.euler_to_body;
  const Vector3<T>& w = kin.body_rate;
  const T g(parameters_.gravity_mps2);
  const Vector3<T> gravity_body = rot.transpose() * Vector3<T>(T(0), T(0), g);

  // Blocks of M_nu and the pieces of h_nu and G_nu.
  T mass_total(parameters_.body_mass_kg);
  Vector3<T> first_moment = Vector3<T>::Zero();                 // sum m r
  Matrix3<T> rotational = parameters_.body_inertia_diag_kgm2.template cast<T>().asDiagonal();  // omega-omega
  Eigen::Matrix<T, 3, Eigen::Dynamic, 0, 3, kMaxLinks> v_eta(3, n), w_eta(3, n);  // body coords
  v_eta.setZero();
  w_eta.setZero();
  Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxLinks, kMaxLinks> eta_eta(n, n);
  eta_eta.setZero();
  Vector3<T> h_v = Vector3<T>::Zero();                          // body coords, rotated at the end
  Vector3<T> h_w = w.cross(rotational * w);
  Eigen::Matrix<T, Eigen::Dynamic, 1, 0, kMaxLinks, 1> h_eta = Eigen::Matrix<T, Eigen::Dynamic, 1, 0, kMaxLinks, 1>::Zero(n);
  Vector3<T> g_w = Vector3<T>::Zero();
  Eigen::Matrix<T, Eigen::Dynamic, 1, 0, kMaxLinks, 1> g_eta = Eigen::Matrix<T, Eigen::Dynamic, 1, 0, kMaxLinks, 1>::Zero(n);

  Eigen::Matrix<T, 3, Eigen::Dynamic, 0, 3, kMaxLinks> d(3, n);  // dr/deta
  for (const ArmPoint& point : points_) {
    const T m(point.mass);
    Vector3<T> r = Vector3<T>::Zero(), r_rate = Vector3<T>::Zero(), r_acc_bias = Vector3<T>::Zero();
    d.setZero();
    for (int j = 0; j <= point.last_link; ++j) {
      const T c(point.coefficients[j]);
      r += c * kin.u[j];
      r_rate += c * kin.s_rate[j] * kin.du[j];
      r_acc_bias -= c * kin.s_rate[j] * kin.s_rate[j] * kin.u[j];
      for (int k = 0; k <= j; ++k) d.col(k) += c * kin.du[j];
    }
    mass_total += m;
    first_moment += m * r;
    rotational += m * (r.squaredNorm() * Matrix3<T>::Identity() - r * r.transpose());  // m r^T r^
    const int used = point.last_link + 1;
    v_eta.leftCols(used) += m * d.leftCols(used);
    for (int k = 0; k < used; ++k) w_eta.col(k) += m * r.cross(Vector3<T>(d.col(k)));
    // lazyProduct: coefficient-wise; these are far too small for GEMV/GEMM kernels.
    eta_eta.topLeftCorner(used, used) += m * d.leftCols(used).transpose().lazyProduct(d.leftCols(used));
    const Vector3<T> bias = w.cross(w.cross(r)) + T(2) * w.cross(r_rate) + r_acc_bias;
    h_v += m * bias;
    h_w += m * r.cross(bias);
    h_eta.head(used) += m * d.leftCols(used).transpose().lazyProduct(bias);
    g_w += m * r.cross(gravity_body);
    g_eta.head(used) += m * d.leftCols(used).transpose().lazyProduct(gravity_body);
  }

  // Link rotations: omega_i = omega_b + e_y s_i'.
  const Vector3<T> ey(T(0), T(1), T(0));
  for (int i = 0; i < n; ++i) {
    using std::cos;
    using std::sin;
    const Vector3<T> diag = parameters_.links[i].inertia_diag_kgm2.template cast<T>();
    const T c = kin.u[i][0], sn = -kin.u[i][2];  // cos s_i, sin s_i
    Matrix3<T> ry;  // link frame to body frame: Ry(s_i)
    ry << c, T(0), sn, T(0), T(1), T(0), -sn, T(0), c;
    const Matrix3<T> inertia = ry * diag.asDiagonal() * ry.transpose();
    const T iy = diag[1];  // e_y^T I e_y: Ry keeps e_y
    rotational += inertia;
    for (int k = 0; k <= i; ++k) w_eta(1, k) += iy;
    eta_eta.topLeftCorner(i + 1, i + 1).array() += iy;
    const Vector3<T> omega = w + kin.s_rate[i] * ey;
    const Vector3<T> torque = inertia * (kin.s_rate[i] * w.cross(ey)) + omega.cross(inertia * omega);
    h_w += torque;
    h_eta.head(i + 1).array() += torque[1];
  }

  // Quasi-velocity inertia times T' q' = [0, Q' Omega', 0].
  const Vector3<T>& wb_bias = kin.body_rate_bias;
  const Vector3<T> v_w_bias = wb_bias.cross(first_moment);  // -c^ a, body coordinates
  h_v += v_w_bias;
  h_w += rotational * wb_bias;
  h_eta += w_eta.transpose().lazyProduct(wb_bias);

  MatrixQ<T>& mass = terms->mass;
  VectorQ<T>& coriolis = terms->coriolis;
  VectorQ<T>& gravity = terms->gravity;
  mass.resize(dof, dof);
  coriolis.resize(dof);
  gravity.resize(dof);
  // M = T^T M_nu T with the translational rows taken in world coordinates.
  const Matrix3<T> v_w = -rot * internal::Skew(first_moment);  // world p' x omega_b block
  mass.template block<3, 3>(0, 0) = mass_total * Matrix3<T>::Identity();
  mass.template block<3, 3>(0, 3) = v_w * qm;
  mass.template block<3, 3>(3, 0) = mass.template block<3, 3>(0, 3).transpose();
  mass.template block<3, 3>(3, 3) = qm.transpose() * rotational * qm;
  const Eigen::Matrix<T, 3, Eigen::Dynamic, 0, 3, kMaxLinks> p_eta = rot.lazyProduct(v_eta);
  const Eigen::Matrix<T, 3, Eigen::Dynamic, 0, 3, kMaxLinks> euler_eta = qm.transpose().lazyProduct(w_eta);
  mass.block(0, kBaseDofs, 3, n) = p_eta;
  mass.block(kBaseDofs, 0, n, 3) = p_eta.transpose();
  mass.block(3, kBaseDofs, 3, n) = euler_eta;
  mass.block(kBaseDofs, 3, n, 3) = euler_eta.transpose();
  mass.bottomRightCorner(n, n) = eta_eta;

  coriolis.template head<3>() = rot * h_v;
  coriolis.template segment<3>(3) = qm.transpose() * h_w;
  coriolis.tail(n) = h_eta;
  gravity.template head<3>() = Vector3<T>(T(0), T(0), mass_total * g);
  gravity.template segment<3>(3) = qm.transpose() * g_w;
  gravity.tail(n) = g_eta;
  terms->rotation = rot;
  terms->euler_to_body = qm;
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
VectorQ<T> AerialManipulator<T>::GeneralizedInputForce(const VectorQ<T>& q, const VectorW<T>& w) const {
  // B(q) w without forming B: R e_z f_z, Q^T mu, tau.
  using std::cos;
  using std::sin;
  const T cf = cos(q[3]), sf = sin(q[3]), ct = cos(q[4]), st = sin(q[4]), cp = cos(q[5]), sp = sin(q[5]);
  VectorQ<T> force(dofs());
  const T& fz = w[0];
  force[0] = (cp * st * cf + sp * sf) * fz;
  force[1] = (sp * st * cf - cp * sf) * fz;
  force[2] = ct * cf * fz;
  // Q = [1 0 -st; 0 cf sf ct; 0 -sf cf ct], so Q^T mu:
  force[3] = w[1];
  force[4] = cf * w[2] - sf * w[3];
  force[5] = -st * w[1] + sf * ct * w[2] + cf * ct * w[3];
  force.tail(num_links_) = w.tail(num_links_);
  return force;
}

template <typename T>
VectorQ<T> AerialManipulator<T>::Acceleration(const VectorQ<T>& q, const VectorQ<T>& qd,
                                              const VectorW<T>& w) const {
  DynamicsTerms<T> terms;
  ComputeTerms(q, qd, &terms);
  // B(q) w from the rotation and Q that ComputeTerms already formed.
  VectorQ<T> rhs(dofs());
  rhs.template head<3>() = terms.rotation.col(2) * w[0];
  rhs.template segment<3>(3) = terms.euler_to_body.transpose() * w.template segment<3>(1);
  rhs.tail(num_links_) = w.tail(num_links_);
  rhs -= terms.coriolis + terms.gravity;
  return internal::SolveSymmetricPositiveDefinite<T>(terms.mass, rhs);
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
