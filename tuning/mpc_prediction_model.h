#pragma once
// The MPC's prediction model of the aerial manipulator: the controller's
// nominal model linearised exactly at a point (x_l, u_l) (LinearizedModel,
// forward-mode automatic differentiation) and held with a zero-order hold
// over one sample, with a constant generalised-acceleration disturbance d
// (6 + n values, one per q'' component) as an extra input:
//
//   x_k+1 = A x_k + B u_k + c(x_k, u_k-1) + B_d d,
//   A = e^(A_c T), B = Gamma B_c, B_d = Gamma E, Gamma = int_0^T e^(A_c s) ds,
//
// E = [0; I] putting d on the accelerations. All three come out of one
// matrix exponential of [[A_c B_c E]; 0] T. The affine term is the exact ZOH
// one of the first-order expansion about (x, u) with the Jacobians of the
// linearisation point,
//
//   c = B_d (f_acc(x, u) - A_acc x - B_acc u),
//
// (the position rows of f - A_c x - B_c u vanish because q' = q' exactly),
// so at the linearisation point itself it is LinearizedModel::Discretise's c,
// and away from it the Jacobians are reused while f(x, u) is evaluated anew.
//
//   MpcPredictionModel model(nominal);
//   MpcLinearisation lin = model.Linearise(x, u, 0.02);
//   Eigen::VectorXd c = model.Affine(lin, x_now, u_previous);

#include <Eigen/Core>

#include "sera/models/aerial_manipulator_parameters.h"
#include "sera/tuning/linearized_model.h"

namespace sera::tuning {

struct MpcLinearisation {
  Eigen::VectorXd x, u;   ///< the point: state (2 (6 + n)) and input (4 + n)
  Eigen::MatrixXd a, b;   ///< A (nx x nx), B (nx x nu)
  Eigen::MatrixXd b_d;    ///< B_d (nx x (6 + n)): a constant q'' offset over one sample
  Eigen::MatrixXd a_acc;  ///< the acceleration rows of A_c ((6 + n) x nx)
  Eigen::MatrixXd b_acc;  ///< the acceleration rows of B_c ((6 + n) x nu)
};

class MpcPredictionModel {
 public:
  explicit MpcPredictionModel(const models::AerialManipulatorParameters& nominal);

  /// x: 2 (6 + n); u: 4 + n; sample_time_s > 0.
  MpcLinearisation Linearise(const Eigen::VectorXd& x, const Eigen::VectorXd& u, double sample_time_s) const;
  /// The affine term c at (x, u) with lin's Jacobians (see the header).
  Eigen::VectorXd Affine(const MpcLinearisation& lin, const Eigen::VectorXd& x, const Eigen::VectorXd& u) const;
  const LinearizedModel& model() const { return model_; }

 private:
  LinearizedModel model_;
  int dofs_;
};

}  // namespace sera::tuning
