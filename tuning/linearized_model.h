#pragma once
// Exact linearisation of the aerial manipulator, x' = f(x, u), by forward-mode
// automatic differentiation (ceres::Jet through the templated model): the
// state is x = [q, q'] (2 (6 + n)), the input u = [f_1..f_4, tau_1..tau_n]
// (rotor forces and joint torques, so that rotor limits are box bounds).
// Discretise() turns the affine model around (x0, u0) into the exact
// zero-order-hold map x_k+1 = A x_k + B u_k + c over one sample.
//
//   LinearizedModel model(AerialManipulatorParameters::Seed());
//   auto d = model.Discretise(x0, u0, 0.02);   // d.a, d.b, d.c

#include <memory>

#include <Eigen/Core>

#include "sera/models/aerial_manipulator_parameters.h"

namespace sera::tuning {

struct ContinuousLinearization {
  Eigen::MatrixXd a;   ///< df/dx (nx x nx)
  Eigen::MatrixXd b;   ///< df/du (nx x nu)
  Eigen::VectorXd f0;  ///< f(x0, u0)
};

struct DiscreteAffineModel {
  Eigen::MatrixXd a, b;
  Eigen::VectorXd c;  ///< x_k+1 = a x_k + b u_k + c
};

class LinearizedModel {
 public:
  explicit LinearizedModel(const models::AerialManipulatorParameters& parameters);
  ~LinearizedModel();
  LinearizedModel(LinearizedModel&&) noexcept;
  int state_size() const { return 2 * dofs_; }
  int input_size() const { return 4 + num_links_; }

  /// f(x, u) in double.
  Eigen::VectorXd Derivative(const Eigen::VectorXd& x, const Eigen::VectorXd& u) const;
  ContinuousLinearization Linearize(const Eigen::VectorXd& x0, const Eigen::VectorXd& u0) const;
  /// Exact ZOH discretisation of the affine model over dt (matrix exponential
  /// of the augmented system).
  DiscreteAffineModel Discretise(const Eigen::VectorXd& x0, const Eigen::VectorXd& u0, double dt) const;
  /// w = [f_z, mu, tau] of rotor forces and joint torques (5.18).
  Eigen::VectorXd InputsToWrench(const Eigen::VectorXd& u) const;
  /// Rotor forces and joint torques that produce w exactly.
  Eigen::VectorXd WrenchToInputs(const Eigen::VectorXd& w) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  int dofs_, num_links_;
};

}  // namespace sera::tuning
