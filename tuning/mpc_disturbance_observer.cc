#include "sera/tuning/mpc_disturbance_observer.h"

#include <cmath>
#include <stdexcept>

namespace sera::tuning {

MpcDisturbanceObserver::MpcDisturbanceObserver(double time_constant_s, double sample_time_s) {
  if (!(time_constant_s >= 0.0) || !std::isfinite(time_constant_s))
    throw std::invalid_argument("mpc.disturbance_time_constant_s: expected >= 0 (s)");
  if (!(sample_time_s > 0.0)) throw std::invalid_argument("MPC disturbance observer: expected a sample time > 0");
  alpha_ = time_constant_s == 0.0 ? 1.0 : 1.0 - std::exp(-sample_time_s / time_constant_s);
}

void MpcDisturbanceObserver::Reset() {
  estimate_.resize(0);
  predicted_.resize(0);
  pending_ = false;
}

Eigen::VectorXd MpcDisturbanceObserver::EstimateOrZero(Eigen::Index size) const {
  return estimate_.size() == size ? estimate_ : Eigen::VectorXd::Zero(size);
}

void MpcDisturbanceObserver::Correct(const Eigen::VectorXd& x_measured) {
  if (!pending_ || x_measured.size() != predicted_.size() || !x_measured.allFinite()) return;
  pending_ = false;
  const Eigen::VectorXd delta = b_d_qr_.solve(x_measured - predicted_);
  if (delta.allFinite()) estimate_ += alpha_ * delta;
}

void MpcDisturbanceObserver::Predict(const Eigen::VectorXd& x_next, const Eigen::MatrixXd& b_d) {
  if (!x_next.allFinite() || !b_d.allFinite()) return;
  if (estimate_.size() != b_d.cols()) estimate_ = Eigen::VectorXd::Zero(b_d.cols());
  // B_d changes only when the model is linearised anew: factor it then.
  if (b_d_.rows() != b_d.rows() || b_d_.cols() != b_d.cols() || b_d_ != b_d) {
    b_d_ = b_d;
    b_d_qr_.compute(b_d_);
  }
  predicted_ = x_next;
  pending_ = true;
}

}  // namespace sera::tuning
