#include "sera/tuning/disturbance.h"

#include <cmath>
#include <cstdio>
#include <numbers>
#include <stdexcept>

namespace sera::tuning {
namespace {

std::string DisturbanceNumber(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.10g", v);
  return b;
}

}  // namespace

const char* ToString(DisturbanceType type) {
  switch (type) {
    case DisturbanceType::kNone: return "none";
    case DisturbanceType::kStep: return "step";
    case DisturbanceType::kSinusoid: return "sinusoid";
    case DisturbanceType::kGust: return "gust";
  }
  return "unknown";
}

DisturbanceType ParseDisturbanceType(const std::string& name, const std::string& field) {
  if (name == "none") return DisturbanceType::kNone;
  if (name == "step") return DisturbanceType::kStep;
  if (name == "sinusoid") return DisturbanceType::kSinusoid;
  if (name == "gust") return DisturbanceType::kGust;
  throw std::invalid_argument(field + ": expected none, step, sinusoid or gust, got '" + name + "'");
}

void Disturbance::Validate(const std::string& path) const {
  auto fail = [&](const std::string& key, const std::string& expected, double got) {
    throw std::invalid_argument(path + "." + key + ": expected " + expected + ", got " + DisturbanceNumber(got));
  };
  for (int i = 0; i < 3; ++i) {
    if (!std::isfinite(force_n[i])) fail("force_n", "finite values (N)", force_n[i]);
    if (!std::isfinite(torque_nm[i])) fail("torque_nm", "finite values (N m)", torque_nm[i]);
    if (!(std::isfinite(gust_force_std_n[i]) && gust_force_std_n[i] >= 0.0))
      fail("gust_force_std_n", "finite values >= 0 (N)", gust_force_std_n[i]);
    if (!(std::isfinite(gust_torque_std_nm[i]) && gust_torque_std_nm[i] >= 0.0))
      fail("gust_torque_std_nm", "finite values >= 0 (N m)", gust_torque_std_nm[i]);
  }
  if (!(std::isfinite(start_s) && start_s >= 0.0)) fail("start_s", "a finite time >= 0 s", start_s);
  if (!(end_s > start_s)) fail("end_s", "a time after start_s (" + DisturbanceNumber(start_s) + " s)", end_s);
  if (!(std::isfinite(frequency_rad_s) && frequency_rad_s >= 0.0 && frequency_rad_s <= 1e4))
    fail("frequency_rad_s", "0..10000 rad/s", frequency_rad_s);
  if (!std::isfinite(phase_rad)) fail("phase_deg", "a finite angle", phase_rad);
  if (!(std::isfinite(gust_time_constant_s) && gust_time_constant_s > 0.0 && gust_time_constant_s <= 1e4))
    fail("gust_time_constant_s", "0 < value <= 10000 s", gust_time_constant_s);
}

double StandardNormal(solvers::RandomStream& rng) {
  // 1 - U lies in (0, 1], so the logarithm is finite.
  const double u1 = 1.0 - rng.Uniform01(), u2 = rng.Uniform01();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

DisturbanceGenerator::DisturbanceGenerator(const Disturbance& disturbance, double sample_time_s, std::uint64_t seed)
    : d_(disturbance), ts_(sample_time_s), seed_(seed), rng_(seed, kStream, 0) {}

void DisturbanceGenerator::Reset() {
  rng_ = solvers::RandomStream(seed_, kStream, 0);
  gust_started_ = false;
  for (double& g : gust_) g = 0.0;
}

void DisturbanceGenerator::Sample(int, double t, double* wrench) {
  for (int i = 0; i < 6; ++i) wrench[i] = 0.0;
  if (!d_.active() || t < d_.start_s || t >= d_.end_s) return;
  for (int i = 0; i < 3; ++i) wrench[i] = d_.force_n[i], wrench[3 + i] = d_.torque_nm[i];
  if (d_.type == DisturbanceType::kSinusoid) {
    const double s = std::sin(d_.frequency_rad_s * (t - d_.start_s) + d_.phase_rad);
    for (int i = 0; i < 6; ++i) wrench[i] *= s;
  } else if (d_.type == DisturbanceType::kGust) {
    double sigma[6];
    for (int i = 0; i < 3; ++i) sigma[i] = d_.gust_force_std_n[i], sigma[3 + i] = d_.gust_torque_std_nm[i];
    // The exact discretisation of the first-order Gauss-Markov process at T_s.
    const double a = std::exp(-ts_ / d_.gust_time_constant_s);
    const double b = std::sqrt(1.0 - a * a);
    for (int i = 0; i < 6; ++i) {
      const double n = StandardNormal(rng_);
      gust_[i] = gust_started_ ? a * gust_[i] + sigma[i] * b * n : sigma[i] * n;
      wrench[i] += gust_[i];
    }
    gust_started_ = true;
  }
}

}  // namespace sera::tuning
