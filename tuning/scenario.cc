#include "sera/tuning/scenario.h"

#include "sera/models/angles.h"
#include <algorithm>
#include <cstdio>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace sera::tuning {
namespace {
using models::kDeg;
}

double Sinusoid::Value(double t) const {
  return offset + amplitude * std::sin(frequency_rad_s * t + phase_rad);
}
double Sinusoid::Rate(double t) const {
  return amplitude * frequency_rad_s * std::cos(frequency_rad_s * t + phase_rad);
}
double Sinusoid::Acceleration(double t) const {
  return -amplitude * frequency_rad_s * frequency_rad_s * std::sin(frequency_rad_s * t + phase_rad);
}

Scenario Scenario::Seed(int num_links) {
  Scenario s;
  const int dofs = 6 + num_links;
  s.initial_q = Eigen::VectorXd::Zero(dofs);
  s.initial_qd = Eigen::VectorXd::Zero(dofs);
  s.initial_q[2] = 3.0;
  s.joint_reference_rad = Eigen::VectorXd::Constant(num_links, 45.0 * kDeg);
  for (int i = 0; i < num_links; ++i) s.initial_q[6 + i] = 45.0 * kDeg;
  s.initial_q[6] = -45.0 * kDeg;
  s.joint_reference_rad[0] = 0.0;
  s.position_reference[0] = {0.0, 1.0, 0.2, 0.0};
  s.position_reference[1] = {0.0, 1.0, 0.2, std::numbers::pi / 2};  // cos(0.2 t)
  s.position_reference[2] = {1.0, 0.0, 0.0, 0.0};
  return s;
}

int Scenario::num_samples() const {
  return static_cast<int>(std::llround(duration_s / sample_time_s));
}

ReferenceSample Scenario::Sample(double t) const {
  ReferenceSample r;
  Sample(t, &r);
  return r;
}

void Scenario::Sample(double t, ReferenceSample* sample) const {
  ReferenceSample& r = *sample;
  for (int a = 0; a < 3; ++a) {
    r.position[a] = position_reference[a].Value(t);
    r.velocity[a] = position_reference[a].Rate(t);
    r.acceleration[a] = position_reference[a].Acceleration(t);
  }
  r.yaw = yaw_reference.Value(t);
  r.yaw_rate = yaw_reference.Rate(t);
  r.joints = joint_reference_rad;
  r.joint_rates.setZero(joint_reference_rad.size());
  if (t < approach_s) BlendApproach(t, &r);
}

void Scenario::BlendApproach(double t, ReferenceSample* sample) const {
  ReferenceSample& r = *sample;
  const double T = approach_s, tau = t / T;
  const double s = tau * tau * tau * (10.0 + tau * (-15.0 + 6.0 * tau));
  const double ds = 30.0 * tau * tau * (1.0 - tau) * (1.0 - tau) / T;
  const double dds = 60.0 * tau * (1.0 - tau) * (1.0 - 2.0 * tau) / (T * T);
  // p = (1 - s) p0 + s P: p' = s' (P - p0) + s P', p'' = s'' (P - p0) + 2 s' P' + s P''.
  for (int a = 0; a < 3; ++a) {
    const double gap = r.position[a] - initial_q[a];
    r.acceleration[a] = dds * gap + 2.0 * ds * r.velocity[a] + s * r.acceleration[a];
    r.velocity[a] = ds * gap + s * r.velocity[a];
    r.position[a] = initial_q[a] + s * gap;
  }
  const double yaw_gap = r.yaw - initial_q[5];
  r.yaw_rate = ds * yaw_gap + s * r.yaw_rate;
  r.yaw = initial_q[5] + s * yaw_gap;
}

void Scenario::Validate(int n) const { Validate(n, "scenario"); }

void Scenario::Validate(int n, const std::string& path) const {
  // The messages below were written for the base scenario; another path
  // (a tuning.scenarios entry) replaces their leading "scenario".
  auto fail = [&](const std::string& m) {
    if (path != "scenario" && m.rfind("scenario", 0) == 0) throw std::invalid_argument(path + m.substr(8));
    throw std::invalid_argument(m);
  };
  if (!(std::isfinite(sample_time_s) && sample_time_s > 0.0 && sample_time_s <= 1.0))
    fail("scenario.sample_time_s: expected 0 < value <= 1, got " + std::to_string(sample_time_s));
  if (!(std::isfinite(duration_s) && duration_s >= sample_time_s && duration_s <= 3600.0))
    fail("scenario.duration_s: expected sample_time_s <= value <= 3600, got " +
         std::to_string(duration_s));
  // K = duration / sample time must be a whole number of samples (else the
  // run would silently be longer or shorter than asked) and bounded (the
  // trajectory holds every sample).
  const double samples = duration_s / sample_time_s;
  auto g = [](double v) {
    char buffer[40];
    std::snprintf(buffer, sizeof buffer, "%.10g", v);
    return std::string(buffer);
  };
  if (samples > kMaxSamples)
    fail("scenario: duration_s / sample_time_s = " + g(samples) + " samples, expected at most " +
         std::to_string(kMaxSamples) + " (raise sample_time_s or shorten duration_s)");
  if (std::abs(samples - std::round(samples)) > 1e-9 * std::max(1.0, samples))
    fail("scenario.duration_s: " + g(duration_s) + " s is not a whole number of samples of " + g(sample_time_s) +
         " s (" + g(samples) + "); use " + g(std::floor(samples) * sample_time_s) + " or " +
         g(std::ceil(samples) * sample_time_s));
  if (!(std::isfinite(approach_s) && approach_s >= 0.0 && approach_s <= duration_s))
    fail("scenario.reference.approach_s: expected 0 <= value <= scenario.duration_s (" + g(duration_s) + " s), got " +
         g(approach_s));
  if (initial_q.size() != 6 + n || initial_qd.size() != 6 + n)
    fail("scenario.initial: expected a state for 6 + " + std::to_string(n) + " coordinates");
  if (joint_reference_rad.size() != n)
    fail("scenario.reference.joints_deg: expected " + std::to_string(n) + " values, got " +
         std::to_string(joint_reference_rad.size()));
  if (!initial_q.allFinite() || !initial_qd.allFinite() || !joint_reference_rad.allFinite())
    fail("scenario: initial state and references must be finite");
  for (double angle : {initial_q[3], initial_q[4]}) {
    if (std::abs(angle) >= 80.0 * kDeg)
      fail("scenario.initial.attitude_deg: roll and pitch must lie within (-80, 80) deg");
  }
  disturbance.Validate(path + ".disturbance");
  sensor_noise.Validate(path + ".sensor_noise");
  double previous = 0.0;
  for (size_t i = 0; i < payload_events.size(); ++i) {
    const PayloadEvent& e = payload_events[i];
    const std::string at = path + ".payload_events[" + std::to_string(i) + "]";
    if (!(std::isfinite(e.time_s) && e.time_s > previous && e.time_s <= duration_s))
      throw std::invalid_argument(at + ".time_s: expected a time after " +
                                  (i ? "the previous event's (" + g(previous) + " s)" : std::string("0 s")) +
                                  " and at most duration_s (" + g(duration_s) + " s), got " + g(e.time_s));
    if (!(std::isfinite(e.payload_kg) && e.payload_kg >= 0.0 && e.payload_kg <= 100.0))
      throw std::invalid_argument(at + ".payload_kg: expected 0..100 kg, got " + g(e.payload_kg));
    previous = e.time_s;
  }
}

}  // namespace sera::tuning
