#pragma once
// The disturbance observer of the offset-free MPC (Pannocchia & Rawlings
// 2003, "Disturbance models for offset-free model-predictive control", AIChE
// J. 49(2); Maeder, Borrelli & Morari 2009, Automatica 45(10)): the
// prediction model is augmented with a constant disturbance d,
//   x_k+1 = A x_k + B u_k + c + B_d d_k,   d_k+1 = d_k,
// and, the state being measured, d is estimated from the one-step prediction
// error alone: e_k = x_k - x^_k (x^_k the prediction made at k - 1 with
// d_k-1), delta = argmin |B_d delta - e_k| (least squares), and
//   d_k = d_k-1 + alpha delta,   alpha = 1 - exp(-T_s / tau).
// For a constant mismatch the estimation error shrinks by (1 - alpha) per
// sample; tau trades that speed against the sensor noise let through.
// With d on every generalised acceleration (6 + n of them, at least the
// 4 + n tracked outputs: position, yaw, joints), a closed loop that comes
// to rest has a model that predicts that rest exactly, so the MPC's
// optimality condition there is the nominal one and leaves no offset in the
// tracked outputs (the argument of Pannocchia & Rawlings): an unknown
// payload, a wrong inertia or a frozen linearisation leave no steady error
// (tests/tuning/mpc_offset_free_test.cc measures it).
//
//   MpcDisturbanceObserver observer(0.2, 0.02);
//   observer.Correct(x_measured);                       // from sample 1 on
//   ... c_with_d = c + lin.b_d * observer.estimate();
//   observer.Predict(lin.a * x + lin.b * u + c_with_d, lin.b_d);

#include <Eigen/Core>
#include <Eigen/QR>

namespace sera::tuning {

class MpcDisturbanceObserver {
 public:
  /// time_constant_s >= 0 (0: the whole error at once), sample_time_s > 0.
  /// Throws std::invalid_argument otherwise.
  MpcDisturbanceObserver(double time_constant_s, double sample_time_s);

  /// Forgets the estimate and the pending prediction.
  void Reset();
  /// Compares the measured state with the prediction of the last Predict
  /// (nothing before the first) and updates the estimate; a non-finite
  /// measurement leaves it as it was.
  void Correct(const Eigen::VectorXd& x_measured);
  /// The prediction x^_k+1 the next Correct compares with, and the B_d it was made with.
  void Predict(const Eigen::VectorXd& x_next, const Eigen::MatrixXd& b_d);
  /// d (6 + n); empty until the first Predict.
  const Eigen::VectorXd& estimate() const { return estimate_; }
  /// The disturbance estimate of a model that has not been told b_d's size yet: zeros.
  Eigen::VectorXd EstimateOrZero(Eigen::Index size) const;
  double gain() const { return alpha_; }

 private:
  double alpha_;
  Eigen::VectorXd estimate_;
  Eigen::VectorXd predicted_;
  Eigen::MatrixXd b_d_;
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> b_d_qr_;
  bool pending_ = false;
};

}  // namespace sera::tuning
