#pragma once
// An external force and torque on the vehicle's body during a flight (a
// push, wind, a gust): a world-frame force F (N) on the position coordinates
// and a body-frame torque tau (N m), which the plant maps to the Euler-angle
// coordinates by Q^T (models::FixedLinkDynamics::Acceleration with external).
//
// Three shapes, each zero before start_s and from end_s on:
//   step      F(t) = force_n, tau(t) = torque_nm;
//   sinusoid  F(t) = force_n sin(frequency (t - start_s) + phase), tau alike;
//   gust      F(t) = force_n + g_F(t), tau(t) = torque_nm + g_tau(t): a mean
//             plus a seeded first-order (Dryden-like) gust, each component a
//             Gauss-Markov process g' = -g / T_c + white noise, whose
//             stationary standard deviation is gust_force_std_n (N) and
//             gust_torque_std_nm (N m) and correlation time T_c =
//             gust_time_constant_s; its power spectrum is the first-order
//             (one-pole) form of the Dryden turbulence model,
//             sigma^2 2 T_c / (1 + (T_c w)^2). It is sampled exactly at the
//             control samples: g_k+1 = a g_k + sigma sqrt(1 - a^2) n_k,
//             a = exp(-T_s / T_c), n_k standard normal, g_0 drawn from the
//             stationary law, so the gust is stationary from its start.
//
// The disturbance is held over each sample interval [t_k, t_k+1) at its value
// at t_k (zero-order hold, like the control input): a step at a time inside
// an interval acts from the next sample on. That keeps the lane flights
// (several flights side by side) bit-identical to one at a time.
//
//   Disturbance d;                    // a 0.5 N push in x from t = 5 s on
//   d.type = DisturbanceType::kStep;
//   d.force_n = {0.5, 0.0, 0.0};
//   d.start_s = 5.0;
//   DisturbanceGenerator gen(d, 0.02, seed);   // gen.Sample(k, t, &wrench) per sample

#include <cstdint>
#include <limits>
#include <string>

#include <Eigen/Core>

#include "sera/solvers/random_stream.h"

namespace sera::tuning {

enum class DisturbanceType { kNone, kStep, kSinusoid, kGust };
/// "none", "step", "sinusoid", "gust".
const char* ToString(DisturbanceType type);
/// Throws std::invalid_argument naming `field` otherwise.
DisturbanceType ParseDisturbanceType(const std::string& name, const std::string& field);

struct Disturbance {
  DisturbanceType type = DisturbanceType::kNone;
  Eigen::Vector3d force_n = Eigen::Vector3d::Zero();    ///< world frame (N): step value, amplitude or gust mean
  Eigen::Vector3d torque_nm = Eigen::Vector3d::Zero();  ///< body frame (N m): likewise
  double start_s = 0.0;                                 ///< acts from here (s)
  double end_s = std::numeric_limits<double>::infinity();  ///< and up to here (s); inf: to the end
  double frequency_rad_s = 0.0;                         ///< sinusoid
  double phase_rad = 0.0;                               ///< sinusoid
  Eigen::Vector3d gust_force_std_n = Eigen::Vector3d::Zero();    ///< gust: stationary std per axis (N)
  Eigen::Vector3d gust_torque_std_nm = Eigen::Vector3d::Zero();  ///< gust: stationary std per axis (N m)
  double gust_time_constant_s = 1.0;                    ///< gust: correlation time T_c (s)

  bool active() const { return type != DisturbanceType::kNone; }
  /// Throws std::invalid_argument naming the field (`path`.key): finite
  /// values, 0 <= start_s < end_s, frequency >= 0, stds >= 0, 0 < T_c <= 1e4 s.
  void Validate(const std::string& path) const;
};

/// The disturbance of one flight sample by sample; deterministic in (the
/// disturbance, the sample time, the seed): the gust draws from its own
/// RandomStream(seed, kStream, 0).
class DisturbanceGenerator {
 public:
  static constexpr std::uint64_t kStream = 1;
  DisturbanceGenerator(const Disturbance& disturbance, double sample_time_s, std::uint64_t seed);
  /// Back to the start of the flight (the gust's first draw again).
  void Reset();
  /// The held wrench [F (world, N); tau (body, N m)] for sample k at t = k T_s.
  /// Samples must be asked in order k = 0, 1, 2, ... after Reset.
  void Sample(int k, double t, double* wrench);

 private:
  Disturbance d_;
  double ts_;
  std::uint64_t seed_;
  solvers::RandomStream rng_;
  double gust_[6] = {};
  bool gust_started_ = false;
};

/// A standard normal draw (Box-Muller on two Uniform01 draws, computed here so
/// that a stream gives the same numbers on every platform with the same libm).
double StandardNormal(solvers::RandomStream& rng);

}  // namespace sera::tuning
