#include "sera/tuning/online_metrics.h"

#include "sera/models/angles.h"
#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace sera::tuning {
namespace {
using models::kRadToDeg;
using models::AngleError;

}  // namespace

OnlineMetrics::OnlineMetrics(const Eigen::VectorXd& initial_joints, const MetricsOptions& options)
    : initial_joints_(initial_joints),
      options_(options),
      num_links_(static_cast<int>(initial_joints.size())),
      dofs_(6 + num_links_),
      inputs_(4 + num_links_) {
  if (num_links_ > models::kMaxLinks)
    throw std::invalid_argument("metrics: expected at most " + std::to_string(models::kMaxLinks) +
                                " links, got " + std::to_string(num_links_));
}

void OnlineMetrics::Reset() { *this = OnlineMetrics(initial_joints_, options_); }

void OnlineMetrics::Add(double t, const Eigen::Ref<const Eigen::VectorXd>& q,
                        const Eigen::Ref<const Eigen::VectorXd>& reference,
                        const Eigen::Ref<const Eigen::VectorXd>& w, const Eigen::Vector4d* demanded,
                        const Eigen::Vector4d* applied) {
  const int n = num_links_;
  if (q.size() != dofs_ || reference.size() != dofs_ || w.size() != inputs_)
    throw std::invalid_argument("metrics sample: expected q, reference of size " + std::to_string(dofs_) +
                                " and w of size " + std::to_string(inputs_));
  if (samples_ == 0) {
    for (int i = 0; i < n; ++i) {
      // The target is the first sample's reference; a joint "moves" when it
      // differs from the initial configuration.
      target_[i] = reference[6 + i];
      step_[i] = target_[i] - initial_joints_[i];
      band_deg_[i] = std::max(options_.settling_fraction * std::abs(step_[i]) * kRadToDeg,
                              options_.settling_min_band_deg);
    }
  } else {
    // Sums over k = 1..K: the first sample only anchors the input rates.
    double tracking = 0.0;
    for (int i = 0; i < 3; ++i) {
      const double e = reference[i] - q[i];
      tracking += e * e;
      squared_error_sum_[i] += e * e;
    }
    for (int i = 3; i < dofs_; ++i) {
      const double e = AngleError(reference[i], q[i]);
      const double e_deg = e * kRadToDeg;
      tracking += e_deg * e_deg;
      squared_error_sum_[i] += e * e;
    }
    g1_ += tracking;
    double rate = 0.0;
    for (int j = 0; j < inputs_; ++j) {
      const double dw = w[j] - previous_w_[j];
      rate += dw * dw;
      squared_rate_sum_[j] += 0.5 * dw * dw;
    }
    g2_ += 0.5 * rate;
  }
  for (int j = 0; j < inputs_; ++j) previous_w_[j] = w[j];
  max_tilt_rad_ = std::max({max_tilt_rad_, std::abs(q[3]), std::abs(q[4])});
  AddActuators(t, q, w, demanded, applied);
  for (int i = 0; i < n; ++i) {
    const int col = 6 + i;
    const double deviation = q[col] - reference[col];
    const bool moves = std::abs(step_[i]) > 1e-9;
    overshoot_[i] = std::max(overshoot_[i], moves ? (step_[i] > 0 ? deviation : -deviation) : std::abs(deviation));
    // Settled from the first sample after the last one outside the band.
    residual_[i] = std::abs(deviation) * kRadToDeg / band_deg_[i];
    if (std::abs(deviation) * kRadToDeg > band_deg_[i]) {
      settled_[i] = false;
    } else if (!settled_[i]) {
      settled_[i] = true;
      settled_at_[i] = t;
    }
  }
  const double position_error = (reference.head<3>() - q.head<3>()).norm();
  min_position_error_m_ = samples_ == 0 ? position_error : std::min(min_position_error_m_, position_error);
  if (!tracking_ && t >= options_.tracking_from_s && position_error < options_.tracking_threshold_m) {
    tracking_ = true;
    tracking_starts_s_ = t;
  }
  if (tracking_) {
    max_position_deviation_m_ = std::max(max_position_deviation_m_, position_error);
    for (int a = 3; a < 6; ++a) {
      max_attitude_deviation_deg_ =
          std::max(max_attitude_deviation_deg_, std::abs(AngleError(reference[a], q[a])) * kRadToDeg);
    }
  }
  ++samples_;
}

void OnlineMetrics::AddActuators(double t, const Eigen::Ref<const Eigen::VectorXd>& q,
                                 const Eigen::Ref<const Eigen::VectorXd>& w, const Eigen::Vector4d* demanded,
                                 const Eigen::Vector4d* applied) {
  const bool first = samples_ == 0;
  if (previous_saturated_) saturation_time_s_ += t - previous_t_;
  previous_saturated_ = false;
  previous_t_ = t;
  if (demanded && demanded_all_) {
    const double lo = demanded->minCoeff(), hi = demanded->maxCoeff();
    min_demanded_ = first ? lo : std::min(min_demanded_, lo);
    max_demanded_ = first ? hi : std::max(max_demanded_, hi);
    if (options_.has_rotor_band()) {
      previous_saturated_ = lo < options_.rotor_band_min_n || hi > options_.rotor_band_max_n;
      within_band_ = within_band_ && !previous_saturated_;
    }
  } else {
    demanded_all_ = false;
  }
  if (applied && applied_all_) {
    min_applied_ = first ? applied->minCoeff() : std::min(min_applied_, applied->minCoeff());
    max_applied_ = first ? applied->maxCoeff() : std::max(max_applied_, applied->maxCoeff());
  } else {
    applied_all_ = false;
  }
  for (int i = 0; i < num_links_; ++i) peak_torque_[i] = std::max(peak_torque_[i], std::abs(w[4 + i]));
  min_altitude_m_ = first ? q[2] : std::min(min_altitude_m_, q[2]);
}

Metrics OnlineMetrics::Result() const {
  Metrics m;
  const int n = num_links_;
  m.g1 = g1_;
  m.g2 = g2_;
  m.squared_error_sum.assign(squared_error_sum_.begin(), squared_error_sum_.begin() + dofs_);
  m.squared_rate_sum.assign(squared_rate_sum_.begin(), squared_rate_sum_.begin() + inputs_);
  m.summed_samples = std::max(samples_ - 1, 0);
  m.max_tilt_rad = max_tilt_rad_;
  if (samples_ > 0 && demanded_all_) {
    m.min_demanded_rotor_force_n = min_demanded_;
    m.max_demanded_rotor_force_n = max_demanded_;
    if (options_.has_rotor_band()) m.within_rotor_limits = within_band_;
  }
  if (samples_ > 0 && applied_all_) {
    m.min_applied_rotor_force_n = min_applied_;
    m.max_applied_rotor_force_n = max_applied_;
  }
  m.saturation_time_s = saturation_time_s_;
  if (samples_ > 0) {
    m.min_altitude_m = min_altitude_m_;
    m.min_position_error_m = min_position_error_m_;
    m.last_time_s = previous_t_;
  }
  for (int i = 0; i < n; ++i) {
    m.overshoot_deg.push_back(overshoot_[i] * kRadToDeg);
    m.peak_joint_torque_nm.push_back(peak_torque_[i]);
    m.settling_residual.push_back(residual_[i]);
    m.settling_time_s.push_back(samples_ > 0 && settled_[i] ? std::optional<double>(settled_at_[i])
                                                             : std::nullopt);
  }
  if (tracking_) {
    m.tracking_starts_s = tracking_starts_s_;
    m.max_position_deviation_m = max_position_deviation_m_;
    m.max_attitude_deviation_deg = max_attitude_deviation_deg_;
  }
  return m;
}

}  // namespace sera::tuning
