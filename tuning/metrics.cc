#include "tuning/metrics.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

namespace sera::tuning {
namespace {
constexpr double kRadToDeg = 180.0 / std::numbers::pi;

double AngleError(double reference, double actual) {
  return std::remainder(reference - actual, 2.0 * std::numbers::pi);
}
}  // namespace

bool MetricsOptions::IsValid(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (!(settling_fraction > 0.0 && settling_fraction < 1.0))
    return fail("metrics.settling_fraction: expected 0 < value < 1");
  if (!(settling_min_band_deg >= 0.0)) return fail("metrics.settling_min_band_deg: expected >= 0");
  if (!(tracking_threshold_m > 0.0)) return fail("metrics.tracking_threshold_m: expected > 0");
  return true;
}

double TrackingCost(const Eigen::VectorXd& q, const Eigen::VectorXd& reference) {
  double cost = 0.0;
  for (int i = 0; i < 3; ++i) cost += (reference[i] - q[i]) * (reference[i] - q[i]);
  for (int i = 3; i < q.size(); ++i) {
    const double e = AngleError(reference[i], q[i]) * kRadToDeg;
    cost += e * e;
  }
  return cost;
}

Metrics ComputeMetrics(const Trajectory& tr, const Eigen::VectorXd& initial_joints,
                       const MetricsOptions& options) {
  Metrics m;
  const int samples = tr.size();
  const int n = static_cast<int>(initial_joints.size());
  const int dofs = static_cast<int>(tr.q.cols());
  const int inputs = static_cast<int>(tr.w.cols());
  m.squared_error_sum.assign(dofs, 0.0);
  m.squared_rate_sum.assign(inputs, 0.0);
  for (int k = 1; k < samples; ++k) {
    m.g1 += TrackingCost(tr.q.row(k).transpose(), tr.reference.row(k).transpose());
    m.g2 += 0.5 * (tr.w.row(k) - tr.w.row(k - 1)).squaredNorm();
    for (int i = 0; i < dofs; ++i) {
      const double e = i < 3 ? tr.reference(k, i) - tr.q(k, i) : AngleError(tr.reference(k, i), tr.q(k, i));
      m.squared_error_sum[i] += e * e;
    }
    for (int j = 0; j < inputs; ++j) {
      const double dw = tr.w(k, j) - tr.w(k - 1, j);
      m.squared_rate_sum[j] += 0.5 * dw * dw;
    }
  }
  m.summed_samples = std::max(samples - 1, 0);
  for (int k = 0; k < samples; ++k) {
    m.max_tilt_rad = std::max({m.max_tilt_rad, std::abs(tr.q(k, 3)), std::abs(tr.q(k, 4))});
  }
  if (samples > 0 && tr.demanded_rotor_forces.rows() == samples) {
    m.min_demanded_rotor_force_n = tr.demanded_rotor_forces.minCoeff();
    m.max_demanded_rotor_force_n = tr.demanded_rotor_forces.maxCoeff();
  }
  for (int i = 0; i < n; ++i) {
    const int col = 6 + i;
    const double target = samples > 0 ? tr.reference(0, col) : 0.0;
    const double step = target - initial_joints[i];
    const bool moves = std::abs(step) > 1e-9;
    double overshoot = 0.0;
    for (int k = 0; k < samples; ++k) {
      const double deviation = tr.q(k, col) - tr.reference(k, col);
      overshoot = std::max(overshoot, moves ? (step > 0 ? deviation : -deviation) : std::abs(deviation));
    }
    m.overshoot_deg.push_back(overshoot * kRadToDeg);
    const double band = std::max(options.settling_fraction * std::abs(step) * kRadToDeg,
                                 options.settling_min_band_deg);
    std::optional<double> settled;
    for (int k = samples - 1; k >= 0; --k) {
      const double error_deg = std::abs(tr.q(k, col) - tr.reference(k, col)) * kRadToDeg;
      if (error_deg > band) break;
      settled = tr.t[k];
    }
    m.settling_time_s.push_back(settled);
  }
  int start = -1;
  for (int k = 0; k < samples; ++k) {
    if ((tr.reference.row(k).head<3>() - tr.q.row(k).head<3>()).norm() < options.tracking_threshold_m) {
      start = k;
      break;
    }
  }
  if (start >= 0) {
    m.tracking_starts_s = tr.t[start];
    double position = 0.0, attitude = 0.0;
    for (int k = start; k < samples; ++k) {
      position = std::max(position, (tr.reference.row(k).head<3>() - tr.q.row(k).head<3>()).norm());
      for (int a = 3; a < 6; ++a) {
        attitude = std::max(attitude, std::abs(AngleError(tr.reference(k, a), tr.q(k, a))) * kRadToDeg);
      }
    }
    m.max_position_deviation_m = position;
    m.max_attitude_deviation_deg = attitude;
  }
  return m;
}

}  // namespace sera::tuning
