#pragma once
// The arithmetic of FixedLinkDynamics (private to models/, not installed):
// templated on T, which is double or an xsimd batch of doubles (several states
// side by side, "lanes"). Included by fixed_link_dynamics.cc (the scalar path)
// and by one fixed_link_lanes_<isa>.cc per instruction set, each compiled with
// its own -m flags. Everything here has internal linkage (anonymous
// namespace) on purpose: each translation unit keeps its own copy, so the
// linker never merges an AVX-512 instantiation into the baseline path.
//
// Lanes are bit-identical to the scalar path: the same operations in the same
// order, no contraction into FMA (-ffp-contract=off on these files), IEEE
// add, multiply, divide and square root in both, and sines and cosines from
// the same xsimd batch function (SinCos below).

#include <cmath>
#include <cstring>
#include <type_traits>

#include <xsimd/xsimd.hpp>

#include "sera/models/fixed_link_dynamics.h"
#include "sera/models/fixed_link_lanes.h"

// GCC 12 cannot see that the arm's angle arrays are written for every link
// before they are read (a point's last_link < N) once the batch code is
// inlined, and warns about them and inside the AVX-512 intrinsics.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

namespace sera::models {
namespace {

using std::sqrt;
using xsimd::sqrt;

// Sines and cosines come from xsimd's batch functions, for the lanes and for
// the scalar path alike (which packs its 3 + N angles into batches of the
// widest instruction set, lanes::Widest().sincos), so that both round alike.
// The angle is first wrapped to [-pi, pi] elementwise: xsimd picks its range
// reduction by the largest value in a batch, and a wrapped angle keeps every
// batch on reductions that agree element by element, so a value's sine never
// depends on its batch neighbours. Exact for |x| < pi (x - 0). Always
// inlined: called out of line, the bare right-hand side took 45.7 ns a
// state against 44.0 (docs/speed.md, eighth round).
template <class A>
inline __attribute__((always_inline)) void SinCos(const xsimd::batch<double, A>& x, xsimd::batch<double, A>& s,
                                                  xsimd::batch<double, A>& c) {
  using B = xsimd::batch<double, A>;
  const B turns = xsimd::nearbyint(x * B(0.15915494309189535));  // 1 / (2 pi)
  const auto sc = xsimd::sincos(x - turns * B(6.283185307179586));
  s = sc.first;
  c = sc.second;
}

// This translation unit's batch sine and cosine of n values (lanes::InstructionSet::sincos).
inline void SinCosValues(const double* x, double* s, double* c, int n) {
  using B = xsimd::batch<double>;
  constexpr int kWidth = static_cast<int>(B::size);
  for (int i = 0; i < n; i += kWidth) {
    alignas(64) double in[kWidth] = {}, out_s[kWidth], out_c[kWidth];
    for (int l = 0; l < kWidth && i + l < n; ++l) in[l] = x[i + l];
    B bs, bc;
    SinCos(B::load_aligned(in), bs, bc);
    bs.store_aligned(out_s);
    bc.store_aligned(out_c);
    for (int l = 0; l < kWidth && i + l < n; ++l) s[i + l] = out_s[l], c[i + l] = out_c[l];
  }
}

// The 3 + N sines and cosines of a state: Euler angles phi, theta, psi, then
// the arm's s_j = eta_1 + ... + eta_j.
template <typename T, int M>
inline void SinCosAll(const T* angles, T* s, T* c) {
  if constexpr (std::is_same_v<T, double>) {
    lanes::Widest().sincos(angles, s, c, M);
  } else {
    for (int i = 0; i < M; ++i) SinCos(angles[i], s[i], c[i]);
  }
}

// The arm moves in the body's x-z plane (every joint turns about body y), so
// its points, their rates and their Jacobian columns have no y component, and
// r x d (the angular part of a Jacobian column) has only a y component. The
// terms below are the blocks of M_nu, h_nu and G_nu of
// AerialManipulator::ComputeTerms (aerial_manipulator-inl.h) written with
// that structure, in the body frame.
// T is double, or an xsimd batch of doubles for several states at once (lanes).
template <typename T>
struct Vec3T {
  T x, y, z;
};
template <typename T>
inline Vec3T<T> operator+(const Vec3T<T>& a, const Vec3T<T>& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
template <typename T>
inline Vec3T<T> operator-(const Vec3T<T>& a, const Vec3T<T>& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
template <typename T, typename S>
inline Vec3T<T> operator*(const S& s, const Vec3T<T>& a) { return {s * a.x, s * a.y, s * a.z}; }
template <typename T>
inline Vec3T<T> Cross(const Vec3T<T>& a, const Vec3T<T>& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}

// A symmetric inertia with the arm's structure [[xx 0 xz] [0 yy 0] [xz 0 zz]].
template <typename T>
struct PlaneInertiaT {
  T xx = 0.0, yy = 0.0, zz = 0.0, xz = 0.0;
  Vec3T<T> operator*(const Vec3T<T>& v) const { return {xx * v.x + xz * v.z, yy * v.y, xz * v.x + zz * v.z}; }
};

template <typename T, int N>
struct Terms {
  T euler_sin[3], euler_cos[3];  // of phi, theta, psi
  T rot[3][3];   // R, body to world
  T qm[3][3];    // Q, omega_body = Q Omega'
  T mass_total;
  Vec3T<T> first_moment;  // sum m r (y = 0)
  PlaneInertiaT<T> rotational;
  T v_eta_x[N], v_eta_z[N];  // sum m d_k
  T w_eta_y[N];              // sum m (r x d_k)_y + link inertias
  T eta_eta[N][N];
  Vec3T<T> h_v, h_w;  // velocity-product terms (C q')
  T h_eta[N];
  Vec3T<T> g_w;  // gravity, angular part (the linear part is m_total g e_z in the world)
  T g_eta[N];
};

// The arm's joint angles s_j = eta_1 + ... + eta_j: cosines, sines, rates.
template <typename T, int N>
struct ArmAngles {
  T c[N], s[N], s_rate[N];
};

// Adds a point mass m at r = sum_j a_j u_j, u_j = (c_j, 0, -s_j), to the terms;
// d_k = dr/d eta_k, w the body's angular velocity.
template <typename T, int N>
void AddPointMass(const ArmPoint& point, const ArmAngles<T, N>& arm, Vec3T<T> w, Terms<T, N>& t) {
  const T* c = arm.c;
  const T* s = arm.s;
  const T* s_rate = arm.s_rate;
  const double m = point.mass;
  const int last = point.last_link;
  T rx = 0, rz = 0, vx = 0, vz = 0, ax = 0, az = 0;
  T dx[N], dz[N];
  T suffix_x = 0, suffix_z = 0;
  for (int j = last; j >= 0; --j) {
    const double a = point.coefficients[j];
    rx += a * c[j];
    rz -= a * s[j];
    vx -= a * s_rate[j] * s[j];
    vz -= a * s_rate[j] * c[j];
    ax -= a * s_rate[j] * s_rate[j] * c[j];
    az += a * s_rate[j] * s_rate[j] * s[j];
    suffix_x -= a * s[j];
    suffix_z -= a * c[j];
    dx[j] = suffix_x;
    dz[j] = suffix_z;
  }
  const Vec3T<T> r{rx, 0.0, rz}, r_rate{vx, 0.0, vz};
  t.mass_total += m;
  t.first_moment = t.first_moment + m * r;
  t.rotational.xx += m * rz * rz;
  t.rotational.yy += m * (rx * rx + rz * rz);
  t.rotational.zz += m * rx * rx;
  t.rotational.xz -= m * rx * rz;
  const Vec3T<T> bias = Cross(w, Cross(w, r)) + 2.0 * Cross(w, r_rate) + Vec3T<T>{ax, 0.0, az};
  t.h_v = t.h_v + m * bias;
  t.h_w = t.h_w + m * Cross(r, bias);
  for (int k = 0; k <= last; ++k) {
    t.v_eta_x[k] += m * dx[k];
    t.v_eta_z[k] += m * dz[k];
    t.w_eta_y[k] += m * (rz * dx[k] - rx * dz[k]);
    t.h_eta[k] += m * (dx[k] * bias.x + dz[k] * bias.z);
    for (int l = 0; l <= last; ++l) t.eta_eta[k][l] += m * (dx[k] * dx[l] + dz[k] * dz[l]);
  }
}

// Adds link i's own inertia (principal diagonal, rotated by Ry(s_i) about the
// joint axis) and its gyroscopic torque.
template <typename T, int N>
void AddLinkInertia(int i, Vec3T<T> diag, const ArmAngles<T, N>& arm, Vec3T<T> w, Terms<T, N>& t) {
  const T c = arm.c[i], s = arm.s[i], s_rate = arm.s_rate[i];
  PlaneInertiaT<T> inertia;
  inertia.xx = c * c * diag.x + s * s * diag.z;
  inertia.zz = s * s * diag.x + c * c * diag.z;
  inertia.xz = c * s * (diag.z - diag.x);
  inertia.yy = diag.y;
  t.rotational.xx += inertia.xx;
  t.rotational.yy += inertia.yy;
  t.rotational.zz += inertia.zz;
  t.rotational.xz += inertia.xz;
  const Vec3T<T> omega{w.x, w.y + s_rate, w.z};
  const Vec3T<T> torque = s_rate * (inertia * Vec3T<T>{-w.z, 0.0, w.x}) + Cross(omega, inertia * omega);
  t.h_w = t.h_w + torque;
  for (int k = 0; k <= i; ++k) {
    t.w_eta_y[k] += diag.y;
    t.h_eta[k] += torque.y;
    for (int l = 0; l <= i; ++l) t.eta_eta[k][l] += diag.y;
  }
}

template <typename T, int N>
void ComputeTerms(const AerialManipulatorParameters& par, const T* q, const T* qd, Terms<T, N>& t,
                  const ArmPoint* points, int num_points) {
  T angles[3 + N], sines[3 + N], cosines[3 + N];
  T angle = 0.0, angle_rate = 0.0;
  for (int i = 0; i < 3; ++i) angles[i] = q[3 + i];
  for (int j = 0; j < N; ++j) angles[3 + j] = angle += q[kBaseDofs + j];
  SinCosAll<T, 3 + N>(angles, sines, cosines);
  const T sf = sines[0], cf = cosines[0], st = sines[1], ct = cosines[1], sp = sines[2], cp = cosines[2];
  for (int i = 0; i < 3; ++i) t.euler_sin[i] = sines[i], t.euler_cos[i] = cosines[i];
  const T rot[3][3] = {{cp * ct, cp * st * sf - sp * cf, cp * st * cf + sp * sf},
                            {sp * ct, sp * st * sf + cp * cf, sp * st * cf - cp * sf},
                            {-st, ct * sf, ct * cf}};
  const T qm[3][3] = {{1.0, 0.0, -st}, {0.0, cf, sf * ct}, {0.0, -sf, cf * ct}};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) t.rot[i][j] = rot[i][j], t.qm[i][j] = qm[i][j];
  const T fd = qd[3], td = qd[4], pd = qd[5];
  const Vec3T<T> w{fd - st * pd, cf * td + sf * ct * pd, -sf * td + cf * ct * pd};
  // (dQ/dt) Omega': the part of the body's angular acceleration not in Q Omega''.
  const Vec3T<T> wb{-ct * td * pd, -sf * fd * td + (cf * ct * fd - sf * st * td) * pd,
                -cf * fd * td + (-sf * ct * fd - cf * st * td) * pd};
  ArmAngles<T, N> arm;
  for (int j = 0; j < N; ++j) {
    angle_rate += qd[kBaseDofs + j];
    arm.s[j] = sines[3 + j];
    arm.c[j] = cosines[3 + j];
    arm.s_rate[j] = angle_rate;
  }
  const double g = par.gravity_mps2;
  const Vec3T<T> gravity_body{-st * g, ct * sf * g, ct * cf * g};  // R^T g e_z

  const auto& body_inertia = par.body_inertia_diag_kgm2;
  t.mass_total = par.body_mass_kg;
  t.first_moment = {0, 0, 0};
  t.rotational = {body_inertia[0], body_inertia[1], body_inertia[2], 0.0};
  t.h_v = {0, 0, 0};
  t.h_w = Cross(w, t.rotational * w);
  for (int k = 0; k < N; ++k) {
    t.v_eta_x[k] = t.v_eta_z[k] = t.w_eta_y[k] = t.h_eta[k] = 0.0;
    for (int l = 0; l < N; ++l) t.eta_eta[k][l] = 0.0;
  }
  for (int p = 0; p < num_points; ++p) AddPointMass<T, N>(points[p], arm, w, t);
  for (int i = 0; i < N; ++i) {
    const auto& diag = par.links[i].inertia_diag_kgm2;
    AddLinkInertia<T, N>(i, Vec3T<T>{diag[0], diag[1], diag[2]}, arm, w, t);
  }
  t.h_v = t.h_v + Cross(wb, t.first_moment);
  t.h_w = t.h_w + t.rotational * wb;
  for (int k = 0; k < N; ++k) {
    t.h_eta[k] += t.w_eta_y[k] * wb.y;
    t.g_eta[k] = t.v_eta_x[k] * gravity_body.x + t.v_eta_z[k] * gravity_body.z;
  }
  t.g_w = Cross(t.first_moment, gravity_body);
}

// C = [-S(first moment) Q | v_eta]: M's translational rows are R C (body frame).
template <typename T, int N>
void CouplingRows(const Terms<T, N>& t, T cm[3][3 + N]) {
  const T fx = t.first_moment.x, fz = t.first_moment.z;
  for (int j = 0; j < 3; ++j) {
    // -S(f) Q column j with f = (fx, 0, fz): -(f x Q_j) = Q_j x f.
    const Vec3T<T> qj{t.qm[0][j], t.qm[1][j], t.qm[2][j]};
    const Vec3T<T> col = Cross(qj, Vec3T<T>{fx, 0.0, fz});
    cm[0][j] = col.x, cm[1][j] = col.y, cm[2][j] = col.z;
  }
  for (int k = 0; k < N; ++k) cm[0][3 + k] = t.v_eta_x[k], cm[1][3 + k] = 0.0, cm[2][3 + k] = t.v_eta_z[k];
}

// B, the lower-right (3 + N) block of M: [Q^T Rot Q, Q^T w_eta; ., eta_eta].
template <typename T, int N>
void RotationalBlock(const Terms<T, N>& t, T b[3 + N][3 + N]) {
  for (int j = 0; j < 3; ++j) {
    const Vec3T<T> qj{t.qm[0][j], t.qm[1][j], t.qm[2][j]};
    const Vec3T<T> iq = t.rotational * qj;
    for (int i = 0; i <= j; ++i) b[i][j] = b[j][i] = t.qm[0][i] * iq.x + t.qm[1][i] * iq.y + t.qm[2][i] * iq.z;
    for (int k = 0; k < N; ++k) b[j][3 + k] = b[3 + k][j] = t.qm[1][j] * t.w_eta_y[k];
  }
  for (int k = 0; k < N; ++k)
    for (int l = 0; l < N; ++l) b[3 + k][3 + l] = t.eta_eta[k][l];
}

// The Cholesky factor of the symmetric positive definite a, in its lower
// triangle, and the inverse of its diagonal; CholeskySubstitute then solves
// a x = b in place.
template <typename T, int D>
void CholeskyFactor(T a[D][D], T inverse_diagonal[D]) {
  for (int j = 0; j < D; ++j) {
    T diagonal = a[j][j];
    for (int k = 0; k < j; ++k) diagonal -= a[j][k] * a[j][k];
    inverse_diagonal[j] = 1.0 / sqrt(diagonal);
    for (int i = j + 1; i < D; ++i) {
      T sum = a[i][j];
      for (int k = 0; k < j; ++k) sum -= a[i][k] * a[j][k];
      a[i][j] = sum * inverse_diagonal[j];
    }
  }
}
template <typename T, int D>
void CholeskySubstitute(const T a[D][D], const T inverse_diagonal[D], T b[D]) {
  for (int i = 0; i < D; ++i) {
    for (int k = 0; k < i; ++k) b[i] -= a[i][k] * b[k];
    b[i] *= inverse_diagonal[i];
  }
  for (int i = D - 1; i >= 0; --i) {
    for (int k = i + 1; k < D; ++k) b[i] -= a[k][i] * b[k];
    b[i] *= inverse_diagonal[i];
  }
}

// M's blocks at (q, q'): the terms, C (M's translational rows are R C) and B.
template <typename T, int N>
struct Blocks {
  Terms<T, N> t;
  T cm[3][3 + N];
  T b[3 + N][3 + N];
};

template <typename T, int N>
void ComputeBlocks(const AerialManipulatorParameters& par, const T* q, const T* qd, const ArmPoint* points,
                   int num_points, Blocks<T, N>& blocks) {
  ComputeTerms<T, N>(par, q, qd, blocks.t, points, num_points);
  CouplingRows<T, N>(blocks.t, blocks.cm);
  RotationalBlock<T, N>(blocks.t, blocks.b);
}

// M q'' = B w - C q' - G, solved by the Schur complement of M's m_total I
// block: with M = [m I, R C; (R C)^T, B], (B - C^T C / m) x_2 = b_2 - C^T R^T b_1 / m
// and x_1 = R (R^T b_1 - C x_2) / m, a (3 + N) Cholesky instead of (6 + N).
// external, when not null, is an external generalised force on the body
// (6 values): a world-frame force (N) on the position coordinates, which
// enters the body-frame translational row as R^T F, and a body-frame torque
// (N m), which enters beside the body moment mu and so reaches the Euler
// coordinates as Q^T tau (Q^T is the transpose of the angular-rate map
// omega_body = Q Omega'). Null adds nothing, not even a zero, so a flight
// without a disturbance rounds exactly as before.
//
// FactorBlocks forms everything of it that does not depend on the input (the
// Schur complement, factored), AccelerateFactored the rest: both for blocks
// formed once and kept (AccelerateKeptLanes).
template <typename T, int N>
struct FactoredBlocks {
  Blocks<T, N> blocks;  // b: the Schur complement's Cholesky factor (lower triangle)
  T inverse_diagonal[3 + N];
};

template <typename T, int N>
void FactorBlocks(FactoredBlocks<T, N>& f) {
  constexpr int D = 3 + N;
  const auto& cm = f.blocks.cm;
  auto& schur = f.blocks.b;
  const T inverse_mass = 1.0 / f.blocks.t.mass_total;
  for (int i = 0; i < D; ++i)
    for (int j = 0; j <= i; ++j)
      schur[i][j] -= inverse_mass * (cm[0][i] * cm[0][j] + cm[1][i] * cm[1][j] + cm[2][i] * cm[2][j]);
  CholeskyFactor<T, D>(schur, f.inverse_diagonal);
}

template <typename T, int N>
void AccelerateFactored(const AerialManipulatorParameters& par, const FactoredBlocks<T, N>& f, const T* input, T* qdd,
                        const T* external) {
  constexpr int D = 3 + N;
  const Terms<T, N>& t = f.blocks.t;
  const auto& cm = f.blocks.cm;
  const T inverse_mass = 1.0 / t.mass_total;
  // R^T b_1 = f e_z - h_v - m_total R^T g e_z (body frame).
  const double g = par.gravity_mps2;
  const Vec3T<T> gravity_body{t.rot[2][0] * g, t.rot[2][1] * g, t.rot[2][2] * g};
  Vec3T<T> b1 = Vec3T<T>{0.0, 0.0, input[0]} - t.h_v - t.mass_total * gravity_body;
  Vec3T<T> moment_input{input[1], input[2], input[3]};
  if (external) {
    // R^T F: the world force in the body frame.
    b1 = b1 + Vec3T<T>{t.rot[0][0] * external[0] + t.rot[1][0] * external[1] + t.rot[2][0] * external[2],
                       t.rot[0][1] * external[0] + t.rot[1][1] * external[1] + t.rot[2][1] * external[2],
                       t.rot[0][2] * external[0] + t.rot[1][2] * external[1] + t.rot[2][2] * external[2]};
    moment_input = moment_input + Vec3T<T>{external[3], external[4], external[5]};
  }
  const Vec3T<T> moment = moment_input - t.h_w - t.g_w;
  T x[D];
  for (int j = 0; j < 3; ++j) x[j] = t.qm[0][j] * moment.x + t.qm[1][j] * moment.y + t.qm[2][j] * moment.z;
  for (int k = 0; k < N; ++k) x[3 + k] = input[4 + k] - t.h_eta[k] - t.g_eta[k];
  for (int i = 0; i < D; ++i) x[i] -= inverse_mass * (cm[0][i] * b1.x + cm[1][i] * b1.y + cm[2][i] * b1.z);
  CholeskySubstitute<T, D>(f.blocks.b, f.inverse_diagonal, x);
  Vec3T<T> body = b1;
  for (int i = 0; i < D; ++i) body = body - x[i] * Vec3T<T>{cm[0][i], cm[1][i], cm[2][i]};
  body = inverse_mass * body;
  for (int i = 0; i < 3; ++i) qdd[i] = t.rot[i][0] * body.x + t.rot[i][1] * body.y + t.rot[i][2] * body.z;
  for (int i = 0; i < D; ++i) qdd[3 + i] = x[i];
}

template <typename T, int N>
void Accelerate(const AerialManipulatorParameters& par, const ArmPoint* points, int num_points, const T* q, const T* qd,
                const T* input, T* qdd, const T* external = nullptr) {
  FactoredBlocks<T, N> f;
  ComputeBlocks<T, N>(par, q, qd, points, num_points, f.blocks);
  FactorBlocks<T, N>(f);
  AccelerateFactored<T, N>(par, f, input, qdd, external);
}

// Kept blocks: value m of lane l's FactoredBlocks<double, N> at kept[m *
// lanes + l], the lanes' own layout (a batch's struct is B lanes' structs
// in size, member by member), so that a batch of any width, or one lane,
// takes what a batch of any other width kept.
template <int N>
constexpr int kKeptPerLane = static_cast<int>(sizeof(FactoredBlocks<double, N>) / sizeof(double));

template <typename T, int N>
void KeepBlocks(const FactoredBlocks<T, N>& f, double* kept, int lanes, int l) {
  static_assert(std::is_trivially_copyable_v<FactoredBlocks<T, N>> &&
                sizeof(FactoredBlocks<T, N>) == sizeof(T) / sizeof(double) * sizeof(FactoredBlocks<double, N>));
  const char* bytes = reinterpret_cast<const char*>(&f);
  for (int m = 0; m < kKeptPerLane<N>; ++m) {
    T v;
    std::memcpy(static_cast<void*>(&v), bytes + m * sizeof(T), sizeof v);
    if constexpr (std::is_same_v<T, double>) kept[m * lanes + l] = v;
    else v.store_unaligned(kept + m * lanes + l);
  }
}
template <typename T, int N>
void TakeBlocks(const double* kept, int lanes, int l, FactoredBlocks<T, N>& f) {
  char* bytes = reinterpret_cast<char*>(&f);
  for (int m = 0; m < kKeptPerLane<N>; ++m) {
    T v;
    if constexpr (std::is_same_v<T, double>) v = kept[m * lanes + l];
    else v = T::load_unaligned(kept + m * lanes + l);
    std::memcpy(bytes + m * sizeof(T), static_cast<const void*>(&v), sizeof v);
  }
}

// Lanes: states side by side (lane l of value i at [i * lanes + l]), a batch
// of Batch::size lanes at a time through the same arithmetic, the rest one by
// one; only the batches that hold one of the first `count` lanes.
// external: null, or 6 values per lane in the same layout (Accelerate's).
template <typename Batch, int N>
void AccelerateLanes(const AerialManipulatorParameters& par, const ArmPoint* points, int num_points, const double* q,
                     const double* qd, const double* input, double* qdd, int lanes, int count,
                     const double* external) {
  constexpr int kBatch = static_cast<int>(Batch::size);
  constexpr int D = kBaseDofs + N, W = 4 + N;
  int l = 0;
  for (; l + kBatch <= lanes && l < count; l += kBatch) {
    Batch bq[D], bqd[D], bw[W], bqdd[D], bext[6];
    for (int i = 0; i < D; ++i)
      bq[i] = Batch::load_unaligned(q + i * lanes + l), bqd[i] = Batch::load_unaligned(qd + i * lanes + l);
    for (int i = 0; i < W; ++i) bw[i] = Batch::load_unaligned(input + i * lanes + l);
    if (external)
      for (int i = 0; i < 6; ++i) bext[i] = Batch::load_unaligned(external + i * lanes + l);
    Accelerate<Batch, N>(par, points, num_points, bq, bqd, bw, bqdd, external ? bext : nullptr);
    for (int i = 0; i < D; ++i) bqdd[i].store_unaligned(qdd + i * lanes + l);
  }
  for (; l < lanes && l < count; ++l) {
    double sq[D], sqd[D], sw[W], sqdd[D], sext[6];
    for (int i = 0; i < D; ++i) sq[i] = q[i * lanes + l], sqd[i] = qd[i * lanes + l];
    for (int i = 0; i < W; ++i) sw[i] = input[i * lanes + l];
    if (external)
      for (int i = 0; i < 6; ++i) sext[i] = external[i * lanes + l];
    Accelerate<double, N>(par, points, num_points, sq, sqd, sw, sqdd, external ? sext : nullptr);
    for (int i = 0; i < D; ++i) qdd[i * lanes + l] = sqdd[i];
  }
}

// Calls f(std::integral_constant<int, n>) for the run-time link count n (1..6).
template <typename F>
void ForLinkCount(int n, F&& f) {
  switch (n) {
    case 1: return f(std::integral_constant<int, 1>{});
    case 2: return f(std::integral_constant<int, 2>{});
    case 3: return f(std::integral_constant<int, 3>{});
    case 4: return f(std::integral_constant<int, 4>{});
    case 5: return f(std::integral_constant<int, 5>{});
    case 6: return f(std::integral_constant<int, 6>{});
  }
}

// force = M q'' + C q' + G, with M's blocks as in Accelerate (see
// FixedLinkDynamics::InverseDynamics); euler_sin, euler_cos: null, or where
// the Euler angles' sines and cosines the terms took go (3 values each).
template <typename T, int N>
void InverseDynamicsWith(const AerialManipulatorParameters& par, const Blocks<T, N>& blocks, const T* qdd, T* force,
                         T* euler_sin, T* euler_cos) {
  constexpr int D = 3 + N;
  const Terms<T, N>& t = blocks.t;
  const auto& cm = blocks.cm;
  const auto& b = blocks.b;
  // Body-frame translational acceleration R^T p'' and the rest x.
  const Vec3T<T> p_body{t.rot[0][0] * qdd[0] + t.rot[1][0] * qdd[1] + t.rot[2][0] * qdd[2],
                        t.rot[0][1] * qdd[0] + t.rot[1][1] * qdd[1] + t.rot[2][1] * qdd[2],
                        t.rot[0][2] * qdd[0] + t.rot[1][2] * qdd[1] + t.rot[2][2] * qdd[2]};
  const T* x = qdd + 3;
  Vec3T<T> translational = t.mass_total * p_body + t.h_v;  // body frame, then R
  for (int i = 0; i < D; ++i) translational = translational + x[i] * Vec3T<T>{cm[0][i], cm[1][i], cm[2][i]};
  for (int i = 0; i < 3; ++i)
    force[i] = t.rot[i][0] * translational.x + t.rot[i][1] * translational.y + t.rot[i][2] * translational.z;
  force[2] += t.mass_total * par.gravity_mps2;
  if (euler_sin) {
    for (int i = 0; i < 3; ++i) euler_sin[i] = t.euler_sin[i], euler_cos[i] = t.euler_cos[i];
  }
  const Vec3T<T> angular = t.h_w + t.g_w;
  T rest[D];
  for (int j = 0; j < 3; ++j) rest[j] = t.qm[0][j] * angular.x + t.qm[1][j] * angular.y + t.qm[2][j] * angular.z;
  for (int k = 0; k < N; ++k) rest[3 + k] = t.h_eta[k] + t.g_eta[k];
  for (int i = 0; i < D; ++i) {
    T sum = rest[i] + cm[0][i] * p_body.x + cm[1][i] * p_body.y + cm[2][i] * p_body.z;
    for (int j = 0; j < D; ++j) sum += b[i][j] * x[j];
    force[3 + i] = sum;
  }
}

template <typename T, int N>
void InverseDynamicsOf(const AerialManipulatorParameters& par, const ArmPoint* points, int num_points, const T* q,
                       const T* qd, const T* qdd, T* force, T* euler_sin, T* euler_cos) {
  Blocks<T, N> blocks;
  ComputeBlocks<T, N>(par, q, qd, points, num_points, blocks);
  InverseDynamicsWith<T, N>(par, blocks, qdd, force, euler_sin, euler_cos);
}

// InverseDynamicsOf for lanes [0, count) of `lanes` side by side (the layout
// of AccelerateLanes; euler_sin and euler_cos: 3 values per lane, or null),
// whole batches, then the rest one by one. kept: null, or where each lane's
// blocks go (KeepBlocks) for AccelerateKeptLanes.
template <typename Batch, int N>
void InverseDynamicsLanes(const AerialManipulatorParameters& par, const ArmPoint* points, int num_points,
                          const double* q, const double* qd, const double* qdd, double* force, double* euler_sin,
                          double* euler_cos, int lanes, int count, double* kept) {
  constexpr int kBatch = static_cast<int>(Batch::size);
  constexpr int D = kBaseDofs + N;
  int l = 0;
  for (; l + kBatch <= lanes && l < count; l += kBatch) {
    Batch bq[D], bqd[D], bqdd[D], bforce[D], bsin[3], bcos[3];
    for (int i = 0; i < D; ++i) {
      bq[i] = Batch::load_unaligned(q + i * lanes + l);
      bqd[i] = Batch::load_unaligned(qd + i * lanes + l);
      bqdd[i] = Batch::load_unaligned(qdd + i * lanes + l);
    }
    FactoredBlocks<Batch, N> f;
    ComputeBlocks<Batch, N>(par, bq, bqd, points, num_points, f.blocks);
    InverseDynamicsWith<Batch, N>(par, f.blocks, bqdd, bforce, bsin, bcos);
    if (kept) FactorBlocks<Batch, N>(f), KeepBlocks<Batch, N>(f, kept, lanes, l);
    for (int i = 0; i < D; ++i) bforce[i].store_unaligned(force + i * lanes + l);
    if (euler_sin)
      for (int i = 0; i < 3; ++i) {
        bsin[i].store_unaligned(euler_sin + i * lanes + l);
        bcos[i].store_unaligned(euler_cos + i * lanes + l);
      }
  }
  for (; l < lanes && l < count; ++l) {
    double sq[D], sqd[D], sqdd[D], sforce[D], ssin[3], scos[3];
    for (int i = 0; i < D; ++i) sq[i] = q[i * lanes + l], sqd[i] = qd[i * lanes + l], sqdd[i] = qdd[i * lanes + l];
    FactoredBlocks<double, N> f;
    ComputeBlocks<double, N>(par, sq, sqd, points, num_points, f.blocks);
    InverseDynamicsWith<double, N>(par, f.blocks, sqdd, sforce, ssin, scos);
    if (kept) FactorBlocks<double, N>(f), KeepBlocks<double, N>(f, kept, lanes, l);
    for (int i = 0; i < D; ++i) force[i * lanes + l] = sforce[i];
    if (euler_sin)
      for (int i = 0; i < 3; ++i) euler_sin[i * lanes + l] = ssin[i], euler_cos[i * lanes + l] = scos[i];
  }
}

// AccelerateLanes at the states whose blocks InverseDynamicsLanes kept, with
// inputs w (and external, or null) in the same layout: the same arithmetic
// after the blocks, so bit-identical lane by lane to AccelerateLanes there.
template <typename Batch, int N>
void AccelerateKeptLanes(const AerialManipulatorParameters& par, const double* kept, const double* input, double* qdd,
                         int lanes, int count, const double* external) {
  constexpr int kBatch = static_cast<int>(Batch::size);
  constexpr int D = kBaseDofs + N, W = 4 + N;
  int l = 0;
  for (; l + kBatch <= lanes && l < count; l += kBatch) {
    Batch bw[W], bqdd[D], bext[6];
    for (int i = 0; i < W; ++i) bw[i] = Batch::load_unaligned(input + i * lanes + l);
    if (external)
      for (int i = 0; i < 6; ++i) bext[i] = Batch::load_unaligned(external + i * lanes + l);
    FactoredBlocks<Batch, N> f;
    TakeBlocks<Batch, N>(kept, lanes, l, f);
    AccelerateFactored<Batch, N>(par, f, bw, bqdd, external ? bext : nullptr);
    for (int i = 0; i < D; ++i) bqdd[i].store_unaligned(qdd + i * lanes + l);
  }
  for (; l < lanes && l < count; ++l) {
    double sw[W], sqdd[D], sext[6];
    for (int i = 0; i < W; ++i) sw[i] = input[i * lanes + l];
    if (external)
      for (int i = 0; i < 6; ++i) sext[i] = external[i * lanes + l];
    FactoredBlocks<double, N> f;
    TakeBlocks<double, N>(kept, lanes, l, f);
    AccelerateFactored<double, N>(par, f, sw, sqdd, external ? sext : nullptr);
    for (int i = 0; i < D; ++i) qdd[i * lanes + l] = sqdd[i];
  }
}

// The scalar kernels of this translation unit's instruction set (one state;
// plain IEEE arithmetic, no contraction, so every set rounds alike).
inline void AccelerationKernel(const AerialManipulatorParameters& par, const ArmPoint* points, int num_points,
                               const double* q, const double* qd, const double* w, double* qdd,
                               const double* external) {
  ForLinkCount(par.num_links(), [&](auto n) {
    Accelerate<double, decltype(n)::value>(par, points, num_points, q, qd, w, qdd, external);
  });
}
inline void InverseDynamicsKernel(const AerialManipulatorParameters& par, const ArmPoint* points, int num_points,
                                  const double* q, const double* qd, const double* qdd, double* force,
                                  FixedLinkDynamics::EulerSinCos* euler) {
  ForLinkCount(par.num_links(),
               [&](auto n) {
                 InverseDynamicsOf<double, decltype(n)::value>(par, points, num_points, q, qd, qdd, force,
                                                               euler ? euler->sin : nullptr,
                                                               euler ? euler->cos : nullptr);
               });
}

// The lane kernel of this translation unit's instruction set.
inline void AccelerationLanesKernel(const AerialManipulatorParameters& par, const ArmPoint* points, int num_points,
                                    const double* q, const double* qd, const double* w, double* qdd, int lanes,
                                    int count, const double* external) {
  ForLinkCount(par.num_links(), [&](auto n) {
    AccelerateLanes<xsimd::batch<double>, decltype(n)::value>(par, points, num_points, q, qd, w, qdd, lanes, count,
                                                              external);
  });
}

inline void InverseDynamicsLanesKernel(const AerialManipulatorParameters& par, const ArmPoint* points,
                                       int num_points, const double* q, const double* qd, const double* qdd,
                                       double* force, double* euler_sin, double* euler_cos, int lanes, int count,
                                       double* kept) {
  ForLinkCount(par.num_links(), [&](auto n) {
    InverseDynamicsLanes<xsimd::batch<double>, decltype(n)::value>(par, points, num_points, q, qd, qdd, force,
                                                                   euler_sin, euler_cos, lanes, count, kept);
  });
}

inline void AccelerationKeptLanesKernel(const AerialManipulatorParameters& par, const double* kept, const double* w,
                                        double* qdd, int lanes, int count, const double* external) {
  ForLinkCount(par.num_links(), [&](auto n) {
    AccelerateKeptLanes<xsimd::batch<double>, decltype(n)::value>(par, kept, w, qdd, lanes, count, external);
  });
}

}  // namespace
}  // namespace sera::models

// One instruction set's InverseDynamicsLanes<Isa> and AccelerationKeptLanes<Isa>
// (declared in fixed_link_lanes.h), for its fixed_link_torque_lanes_<isa>.cc.
#define SERA_DEFINE_TORQUE_LANES(Isa)                                                                                  \
  namespace sera::models::lanes {                                                                                      \
  void InverseDynamicsLanes##Isa(const AerialManipulatorParameters& parameters, const ArmPoint* points,                \
                                 int num_points, const double* q, const double* qd, const double* qdd, double* force, \
                                 double* euler_sin, double* euler_cos, int lanes, int count, double* kept) {          \
    InverseDynamicsLanesKernel(parameters, points, num_points, q, qd, qdd, force, euler_sin, euler_cos, lanes, count,  \
                               kept);                                                                                  \
  }                                                                                                                    \
  void AccelerationKeptLanes##Isa(const AerialManipulatorParameters& parameters, const double* kept, const double* w, \
                                  double* qdd, int lanes, int count, const double* external) {                         \
    AccelerationKeptLanesKernel(parameters, kept, w, qdd, lanes, count, external);                                     \
  }                                                                                                                    \
  }

#pragma GCC diagnostic pop
