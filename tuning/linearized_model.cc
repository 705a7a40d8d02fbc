#include "sera/tuning/linearized_model.h"

#include <cmath>

#include <ceres/jet.h>
#include <unsupported/Eigen/MatrixFunctions>

#include "sera/models/aerial_manipulator-inl.h"
#include "sera/models/rotor_mixing.h"

namespace sera::tuning {
namespace {

// Partials for x (at most 2 x 12) and u (at most 4 + 6).
constexpr int kMaxPartials = 2 * models::kMaxDofs + 4 + models::kMaxLinks;
using Jet = ceres::Jet<double, kMaxPartials>;

}  // namespace
}  // namespace sera::tuning

namespace sera::models {
template class AerialManipulator<tuning::Jet>;
}

namespace sera::tuning {

struct LinearizedModel::Impl {
  models::AerialManipulator<double> model;
  models::AerialManipulator<Jet> jet_model;
  models::RotorMixing mixing;
  explicit Impl(const models::AerialManipulatorParameters& p)
      : model(p), jet_model(p), mixing(p.rotor_arm_length_m, p.drag_thrust_ratio()) {}
};

LinearizedModel::LinearizedModel(const models::AerialManipulatorParameters& p)
    : impl_(std::make_unique<Impl>(p)), dofs_(p.dofs()), num_links_(p.num_links()) {}
LinearizedModel::~LinearizedModel() = default;
LinearizedModel::LinearizedModel(LinearizedModel&&) noexcept = default;

Eigen::VectorXd LinearizedModel::InputsToWrench(const Eigen::VectorXd& u) const {
  Eigen::VectorXd w(u.size());
  w.head<4>() = impl_->mixing.Wrench(u.head<4>());
  w.tail(num_links_) = u.tail(num_links_);
  return w;
}

Eigen::VectorXd LinearizedModel::WrenchToInputs(const Eigen::VectorXd& w) const {
  Eigen::VectorXd u(w.size());
  u.head<4>() = impl_->mixing.RotorForces(w.head<4>());
  u.tail(num_links_) = w.tail(num_links_);
  return u;
}

Eigen::VectorXd LinearizedModel::Derivative(const Eigen::VectorXd& x, const Eigen::VectorXd& u) const {
  const models::VectorQ<double> q = x.head(dofs_), qd = x.tail(dofs_);
  const models::VectorW<double> w = InputsToWrench(u);
  Eigen::VectorXd f(2 * dofs_);
  f.head(dofs_) = qd;
  f.tail(dofs_) = impl_->model.Acceleration(q, qd, w);
  return f;
}

ContinuousLinearization LinearizedModel::Linearize(const Eigen::VectorXd& x0, const Eigen::VectorXd& u0) const {
  const int nx = state_size(), nu = input_size();
  models::VectorQ<Jet> q(dofs_), qd(dofs_);
  for (int i = 0; i < dofs_; ++i) {
    q[i] = Jet(x0[i], i);
    qd[i] = Jet(x0[dofs_ + i], dofs_ + i);
  }
  Eigen::Matrix<Jet, Eigen::Dynamic, 1> u(nu);
  for (int i = 0; i < nu; ++i) u[i] = Jet(u0[i], nx + i);
  // w = Xi f for the rotors, tau for the joints (linear, so exact in Jets).
  const Eigen::Matrix4d& xi = impl_->mixing.matrix();
  models::VectorW<Jet> w(nu);
  for (int r = 0; r < 4; ++r) {
    w[r] = Jet(0.0);
    for (int c = 0; c < 4; ++c) w[r] += xi(r, c) * u[c];
  }
  for (int i = 0; i < num_links_; ++i) w[4 + i] = u[4 + i];
  const models::VectorQ<Jet> qdd = impl_->jet_model.Acceleration(q, qd, w);
  ContinuousLinearization lin;
  lin.a = Eigen::MatrixXd::Zero(nx, nx);
  lin.b = Eigen::MatrixXd::Zero(nx, nu);
  lin.f0.resize(nx);
  for (int i = 0; i < dofs_; ++i) {
    lin.a(i, dofs_ + i) = 1.0;
    lin.f0[i] = x0[dofs_ + i];
    lin.f0[dofs_ + i] = qdd[i].a;
    lin.a.row(dofs_ + i) = qdd[i].v.head(nx).transpose();
    lin.b.row(dofs_ + i) = qdd[i].v.segment(nx, nu).transpose();
  }
  return lin;
}

DiscreteAffineModel LinearizedModel::Discretise(const Eigen::VectorXd& x0, const Eigen::VectorXd& u0,
                                                double dt) const {
  const int nx = state_size(), nu = input_size();
  const ContinuousLinearization lin = Linearize(x0, u0);
  // x' = A x + B u + r with r = f0 - A x0 - B u0; exp([[A B r]; 0] dt) gives
  // the exact zero-order-hold map in one matrix exponential.
  const Eigen::VectorXd r = lin.f0 - lin.a * x0 - lin.b * u0;
  Eigen::MatrixXd augmented = Eigen::MatrixXd::Zero(nx + nu + 1, nx + nu + 1);
  augmented.topLeftCorner(nx, nx) = lin.a * dt;
  augmented.block(0, nx, nx, nu) = lin.b * dt;
  augmented.block(0, nx + nu, nx, 1) = r * dt;
  // Entries below 1e-150 (round-off of exact zeros, e.g. at rest) would square
  // into subnormal numbers inside the exponential and slow it a hundredfold.
  augmented = augmented.unaryExpr([](double v) { return std::abs(v) < 1e-150 ? 0.0 : v; });
  const Eigen::MatrixXd e = augmented.exp();
  DiscreteAffineModel d;
  d.a = e.topLeftCorner(nx, nx);
  d.b = e.block(0, nx, nx, nu);
  d.c = e.block(0, nx + nu, nx, 1);
  return d;
}

}  // namespace sera::tuning
