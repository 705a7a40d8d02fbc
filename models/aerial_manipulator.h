#pragma once
// Euler–Lagrange dynamics of a quadrotor carrying a planar n-link arm (seed §5.3).
//
// AerialManipulator<T> maps generalized coordinates
//   q = [x y z phi theta psi eta_1 ... eta_n]   (m, rad; ZYX Euler angles, z up)
// and their rates to the terms of (5.17)
//   M(q) q'' + C(q, q') q' + G(q) = B(q) w,
// with the inputs w = [f_z, mu_phi, mu_theta, mu_psi, tau_1 ... tau_n] (N, N m).
// Every term is exact: M by (5.19) written body by body as sum J^T I J, the
// Coriolis/centrifugal vector C q' as sum J^T I (J' q') + omega x I omega,
// which equals the Christoffel form (5.20) applied to q' (C itself is not
// unique, C q' is), and G as the gradient of (5.16). No finite differences.
//
// Arm geometry: the arm base sits at the quadrotor CoG, every joint turns about
// body +y, link i points along (cos s_i, 0, -sin s_i) in the body frame with
// s_i = eta_1 + ... + eta_i, its CoG at mid-link and its own x axis along it.
//
// The class is templated on the scalar so that the same code runs with double
// and with automatic-differentiation types (ceres::Jet): include
// "models/aerial_manipulator-inl.h" to instantiate another scalar. `double` is
// instantiated in aerial_manipulator.cc.
//
//   AerialManipulator<double> plant(AerialManipulatorParameters::Seed());
//   VectorQ<double> q = VectorQ<double>::Zero(plant.dofs()), qd = q;
//   VectorW<double> w = plant.HoverInput(q);
//   VectorQ<double> qdd = plant.Acceleration(q, qd, w);   // ~0: hover

#include <vector>

#include <Eigen/Core>

#include "sera/models/aerial_manipulator_parameters.h"

namespace sera::models {

template <typename T>
using VectorQ = Eigen::Matrix<T, Eigen::Dynamic, 1, 0, kMaxDofs, 1>;
template <typename T>
using MatrixQ = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxDofs, kMaxDofs>;
template <typename T>
using VectorW = Eigen::Matrix<T, Eigen::Dynamic, 1, 0, 4 + kMaxLinks, 1>;
template <typename T>
using MatrixQW = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxDofs, 4 + kMaxLinks>;
template <typename T>
using Vector3 = Eigen::Matrix<T, 3, 1>;
template <typename T>
using Matrix3 = Eigen::Matrix<T, 3, 3>;

/// The three terms of (5.17) at one state; sizes dofs() (x dofs()).
template <typename T>
struct DynamicsTerms {
  MatrixQ<T> mass;      ///< M(q), symmetric positive definite
  VectorQ<T> coriolis;  ///< C(q, q') q'
  VectorQ<T> gravity;   ///< G(q) = dU/dq
  Matrix3<T> rotation;       ///< R(q), body to world (formed on the way)
  Matrix3<T> euler_to_body;  ///< Q(Omega), omega_body = Q Omega'
};

/// R = Rz(psi) Ry(theta) Rx(phi): body to world.
template <typename T>
Matrix3<T> EulerZyxRotation(const T& phi, const T& theta, const T& psi);

/// Q(Omega) with omega_body = Q(Omega) Omega' for ZYX Euler angles.
template <typename T>
Matrix3<T> EulerRateToBodyRate(const T& phi, const T& theta);

template <typename T>
class AerialManipulator {
 public:
  /// Validates the parameters (throws std::invalid_argument naming the field).
  explicit AerialManipulator(const AerialManipulatorParameters& parameters);

  const AerialManipulatorParameters& parameters() const { return parameters_; }
  int num_links() const { return num_links_; }
  int dofs() const { return kBaseDofs + num_links_; }
  int num_inputs() const { return 4 + num_links_; }

  /// M(q), C(q,q')q' and G(q). q, qd: size dofs().
  void ComputeTerms(const VectorQ<T>& q, const VectorQ<T>& qd, DynamicsTerms<T>* terms) const;

  /// B(q) (dofs x num_inputs): R e_z on the position rows for f_z, Q^T on the
  /// Euler rows for mu, identity on the joint rows for tau.
  MatrixQW<T> InputMatrix(const VectorQ<T>& q) const;

  /// B(q) w (size dofs()) without forming B.
  VectorQ<T> GeneralizedInputForce(const VectorQ<T>& q, const VectorW<T>& w) const;

  /// q'' = M^-1 (B w - C q' - G). w: size num_inputs().
  VectorQ<T> Acceleration(const VectorQ<T>& q, const VectorQ<T>& qd, const VectorW<T>& w) const;

  /// The input that holds the system still at q (q' = 0): thrust against the
  /// weight projected on body z, torques against gravity's moments.
  VectorW<T> HoverInput(const VectorQ<T>& q) const;

  /// Kinetic energy summed body by body from the bodies' velocities (J).
  T KineticEnergy(const VectorQ<T>& q, const VectorQ<T>& qd) const;
  /// Potential energy (5.16) (J).
  T PotentialEnergy(const VectorQ<T>& q) const;

  /// End-effector position in the world frame (m).
  Vector3<T> EndEffectorPosition(const VectorQ<T>& q) const;
  /// End-effector velocity in the world frame (m/s).
  Vector3<T> EndEffectorVelocity(const VectorQ<T>& q, const VectorQ<T>& qd) const;
  /// CoG of each link in the world frame (m); num_links() entries.
  std::vector<Vector3<T>> LinkCogPositions(const VectorQ<T>& q) const;
  /// Centre of mass of the whole system, payload included (m).
  Vector3<T> CentreOfMass(const VectorQ<T>& q) const;
  /// Total linear momentum in the world frame (kg m/s).
  Vector3<T> LinearMomentum(const VectorQ<T>& q, const VectorQ<T>& qd) const;

 private:
  // A point of the arm at r = sum_j coefficient_j u(s_j), j = 0..last.
  struct ArmPoint {
    int last_link;
    std::vector<double> coefficients;  // size last_link + 1
    double mass;
  };

  AerialManipulatorParameters parameters_;
  int num_links_;
  std::vector<ArmPoint> points_;  // link CoGs, then the payload if any
};

extern template class AerialManipulator<double>;
extern template Matrix3<double> EulerZyxRotation<double>(const double&, const double&, const double&);
extern template Matrix3<double> EulerRateToBodyRate<double>(const double&, const double&);

}  // namespace sera::models
