#include "sera/tuning/metrics.h"

#include "sera/models/angles.h"
#include "sera/tuning/online_metrics.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

namespace sera::tuning {
namespace {
using models::kRadToDeg;
using models::AngleError;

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
  // The same accumulator the closed loop runs online, fed row by row.
  OnlineMetrics metrics(initial_joints, options);
  const bool demanded = tr.demanded_rotor_forces.rows() == tr.size();
  const bool applied = tr.rotor_forces.rows() == tr.size();
  for (int k = 0; k < tr.size(); ++k) {
    const Eigen::VectorXd q = tr.q.row(k).transpose(), reference = tr.reference.row(k).transpose();
    const Eigen::VectorXd w = tr.w.row(k).transpose();
    const Eigen::Vector4d forces = demanded ? Eigen::Vector4d(tr.demanded_rotor_forces.row(k).transpose())
                                            : Eigen::Vector4d::Zero();
    const Eigen::Vector4d applied_forces =
        applied ? Eigen::Vector4d(tr.rotor_forces.row(k).transpose()) : Eigen::Vector4d::Zero();
    metrics.Add(tr.t[k], q, reference, w, demanded ? &forces : nullptr, applied ? &applied_forces : nullptr);
  }
  return metrics.Result();
}

}  // namespace sera::tuning
