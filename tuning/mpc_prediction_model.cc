#include "sera/tuning/mpc_prediction_model.h"

#include <cmath>
#include <stdexcept>

#include <unsupported/Eigen/MatrixFunctions>

namespace sera::tuning {

MpcPredictionModel::MpcPredictionModel(const models::AerialManipulatorParameters& nominal)
    : model_(nominal), dofs_(nominal.dofs()) {}

MpcLinearisation MpcPredictionModel::Linearise(const Eigen::VectorXd& x, const Eigen::VectorXd& u,
                                               double dt) const {
  const int nx = model_.state_size(), nu = model_.input_size();
  if (x.size() != nx || u.size() != nu || !(dt > 0.0))
    throw std::invalid_argument("MPC prediction model: expected x of size " + std::to_string(nx) + ", u of size " +
                                std::to_string(nu) + " and a sample time > 0");
  const ContinuousLinearization c = model_.Linearize(x, u);
  const int n = nx + nu + dofs_;
  Eigen::MatrixXd augmented = Eigen::MatrixXd::Zero(n, n);
  augmented.topLeftCorner(nx, nx) = c.a * dt;
  augmented.block(0, nx, nx, nu) = c.b * dt;
  augmented.block(dofs_, nx + nu, dofs_, dofs_) = Eigen::MatrixXd::Identity(dofs_, dofs_) * dt;
  // Entries below 1e-150 (round-off of exact zeros) would square into
  // subnormal numbers inside the exponential and slow it a hundredfold.
  augmented = augmented.unaryExpr([](double v) { return std::abs(v) < 1e-150 ? 0.0 : v; });
  const Eigen::MatrixXd e = augmented.exp();
  MpcLinearisation lin;
  lin.x = x;
  lin.u = u;
  lin.a = e.topLeftCorner(nx, nx);
  lin.b = e.block(0, nx, nx, nu);
  lin.b_d = e.block(0, nx + nu, nx, dofs_);
  lin.a_acc = c.a.bottomRows(dofs_);
  lin.b_acc = c.b.bottomRows(dofs_);
  return lin;
}

Eigen::VectorXd MpcPredictionModel::Affine(const MpcLinearisation& lin, const Eigen::VectorXd& x,
                                           const Eigen::VectorXd& u) const {
  const Eigen::VectorXd f = model_.Derivative(x, u);
  return lin.b_d * (f.tail(dofs_) - lin.a_acc * x - lin.b_acc * u);
}

}  // namespace sera::tuning
