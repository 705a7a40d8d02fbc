#pragma once
// A flight scenario: initial state, references and duration (seed §5.5 by
// default). Each quadrotor reference coordinate is a sinusoid
// offset + amplitude sin(frequency t + phase) with analytic rate and
// acceleration; the arm references are constant joint angles (a step from the
// initial configuration at t = 0).
//
// An approach (approach_s > 0) makes the start feasible: over [0, T_a] the
// position and yaw references blend from the initial state into the task
// path with the minimum-jerk weight s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5,
// tau = t / T_a: p_ref = (1 - s) p_0 + s P(t). Because s, s' and s'' are 0
// at tau = 0 and s = 1, s' = s'' = 0 at tau = 1, the reference starts at p_0
// at rest (zero rate and acceleration) and joins the path at T_a with the
// path's own position, rate and acceleration: C^2 continuous. The arm keeps
// its step (the seed's A -> B maneuver, which the joint goals measure).
//
// A scenario may also carry what perturbs the flight: an external force and
// torque on the body (disturbance.h), noise on what the controller measures
// (sensor_noise.h), both drawn from streams of `seed`, and payload events
// (the arm picks up or drops a mass at given times; ClosedLoopStepper applies
// them at their exact times). None of them by default.
//
//   Scenario s = Scenario::Seed(3);   // circle x = sin(0.2t), y = cos(0.2t), z = 1; arm A -> B
//   ReferenceSample r = s.Sample(1.0);

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "sera/tuning/disturbance.h"
#include "sera/tuning/sensor_noise.h"

namespace sera::tuning {

struct Sinusoid {
  double offset = 0.0;
  double amplitude = 0.0;
  double frequency_rad_s = 0.0;
  double phase_rad = 0.0;
  double Value(double t) const;
  double Rate(double t) const;
  double Acceleration(double t) const;
};

/// References at one instant; SI units, radians.
struct ReferenceSample {
  Eigen::Vector3d position, velocity, acceleration;
  double yaw = 0.0, yaw_rate = 0.0;
  Eigen::VectorXd joints;       ///< eta_ref (n)
  Eigen::VectorXd joint_rates;  ///< eta_ref' (n), zero for a step
};

/// The plant's payload becomes payload_kg (>= 0) at time_s (the arm picks a
/// mass up, or drops it with 0).
struct PayloadEvent {
  double time_s = 0.0;
  double payload_kg = 0.0;
};

struct Scenario {
  /// What the scenario is called in reports (tuning.scenarios[i].name).
  std::string name;
  double duration_s = 32.0;
  double sample_time_s = 0.02;
  Eigen::VectorXd initial_q;   ///< [p, Omega, eta] (m, rad), size 6 + n
  Eigen::VectorXd initial_qd;  ///< its rates, size 6 + n
  std::array<Sinusoid, 3> position_reference;
  Sinusoid yaw_reference;
  Eigen::VectorXd joint_reference_rad;  ///< size n
  /// T_a (s): the minimum-jerk approach from the initial state onto the
  /// path; 0: the reference is the path from t = 0 (the seed's step).
  double approach_s = 0.0;
  /// An external force and torque on the body; none by default.
  Disturbance disturbance;
  /// Noise on the controller's measurements; none by default.
  SensorNoise sensor_noise;
  /// The seed of this flight's gust and noise streams (a tuning derives one
  /// per noise realisation from tuning.noise_seed, never from a thread).
  std::uint64_t seed = 1;
  /// Payload changes at their times, in time order, each within (0, duration_s].
  std::vector<PayloadEvent> payload_events;
  /// Whether a disturbance, noise or payload events perturb the flight.
  bool perturbed() const { return disturbance.active() || sensor_noise.active() || !payload_events.empty(); }

  /// §5.5: start p = [0,0,3] m, Omega = 0, eta = A = [-45,45,45] deg, at rest;
  /// references x = sin(0.2t), y = cos(0.2t), z = 1, psi = 0, eta = B = [0,45,45] deg;
  /// 32 s at 0.02 s. For other arm lengths A and B continue with 45 deg.
  static Scenario Seed(int num_links);

  int num_links() const { return static_cast<int>(joint_reference_rad.size()); }
  /// The most samples K a scenario may have (Validate refuses more): the
  /// simulator keeps all of them (3600 s at 0.002 s fits).
  static constexpr int kMaxSamples = 2'000'000;
  /// K: samples after t = 0 (1600 for 32 s at 0.02 s).
  int num_samples() const;
  ReferenceSample Sample(double t) const;
  /// Same, into *sample, whose vectors keep their storage (no heap allocation
  /// once sized: the closed loop calls this every sample).
  void Sample(double t, ReferenceSample* sample) const;
  /// Throws std::invalid_argument naming the first bad field; a duration
  /// that is not a whole number of sample times is refused (with the two
  /// nearest valid durations), and so is K > kMaxSamples; approach_s must
  /// lie in [0, duration_s]; the disturbance, the noise and the payload
  /// events are checked too (`path` names the scenario in the messages:
  /// "scenario", or "tuning.scenarios[2]").
  void Validate(int num_links) const;
  void Validate(int num_links, const std::string& path) const;

 private:
  void BlendApproach(double t, ReferenceSample* sample) const;
};

}  // namespace sera::tuning
