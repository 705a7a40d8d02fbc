#pragma once
// Tuning goals, after the "tuning goals" of MATLAB's Control System Tuner
// (systune): each requirement on a closed-loop run is one normalised scalar v
// computed from the run's Metrics alone, with v <= 1 meaning "met". A hard
// goal becomes an NSGA-II constraint g = v - 1 <= 0; a soft goal is one of
// the minimised objectives. Because a goal reads only Metrics, goals computed
// after a run and goals computed online from the same sums agree.
//
// The normalised objectives follow Bryson's rule (Bryson & Ho 1975, §5.4):
// every channel is divided by its largest acceptable size, so that the sum
// weighs a 0.1 m position error like a 2 deg joint error instead of adding
// metres to degrees as the seed's G1 does.
//   tracking   = (1/K) sum_k sum_i (e_i(k) / s_i)^2      (6 + n channels)
//   smoothness = (1/K) sum_k sum_j (dw_j(k) / (T_s r_j))^2 (4 + n inputs)
// tracking = 1: the RMS errors lie on the tolerance ellipsoid; smoothness = 1:
// the RMS input rates lie on theirs.
//
//   TuningGoal goal{GoalType::kOvershoot, /*hard=*/true, /*limit=*/10 * kDeg, /*link=*/1};
//   GoalContext context{NormalisationScales::Default(plant), /*sample_time_s=*/0.02};
//   double v = GoalValue(goal, metrics, context);   // <= 1: met

#include <string>
#include <vector>

#include <Eigen/Core>

#include "sera/models/aerial_manipulator_parameters.h"
#include "sera/tuning/metrics.h"
#include "sera/tuning/plant_dynamics.h"

namespace sera::tuning {

enum class GoalType {
  kTracking,              ///< normalised squared tracking error (dimensionless)
  kSmoothness,            ///< normalised squared input rate (dimensionless)
  kG1,                    ///< the seed's G1 (m^2 and deg^2 summed)
  kG2,                    ///< the seed's G2 (N^2 and (N m)^2 summed)
  kOvershoot,             ///< joint overshoot (rad) of one link or the worst link
  kSettlingTime,          ///< joint settling time (s) of one link or the worst link
  kMaxPositionDeviation,  ///< largest position error in the tracking phase (m)
  kTrackingStart,         ///< time the position error first enters the band (s)
  kMaxTilt,               ///< largest |phi|, |theta| of the run (rad)
  kRotorForces,           ///< demanded rotor forces within [min_n, max_n]
  kSaturationTime,        ///< share of the flight with the demand outside the rotor band
  kMinAltitude,           ///< lowest altitude z of the body (m), at least the limit
  /// Disk-based gain and phase margins of the linearised loop (tuning/loop_goals.h).
  kMargins,
  /// Spectral radius and damping of the linearised closed loop (tuning/loop_goals.h).
  kPoles,
};

/// Goals scored on the linearised closed loop of the gains, not on a flight:
/// margins and poles (tuning/loop_goals.h); GoalValue refuses them.
bool IsLoopGoal(GoalType type);

/// YAML names: tracking, smoothness, g1, g2, overshoot, settling_time,
/// max_position_deviation, tracking_start, max_tilt, rotor_forces,
/// saturation_time, min_altitude, margins, poles.
const char* ToString(GoalType type);
/// Throws std::invalid_argument naming `field` and the allowed names.
GoalType ParseGoalType(const std::string& name, const std::string& field);

/// Bryson tolerances of the normalised objectives.
struct NormalisationScales {
  /// Largest acceptable error per coordinate (dim 6 + n): x, y, z (m), roll,
  /// pitch against the commanded phi_d, theta_d, yaw, joints (rad).
  Eigen::VectorXd error;
  /// Largest acceptable rate per input (dim 4 + n): fz (N/s), mux, muy, muz,
  /// tau_1..tau_n (N m/s).
  Eigen::VectorXd rate;

  /// Defaults for a plant: positions 0.1 m (the tracking band of §5.5),
  /// roll/pitch/yaw 5 deg, joints 2 deg; rates: each input may sweep its
  /// natural size within one second: fz its hover value m g; mux, muy the
  /// largest moment the rotors give, l (f_max - f_min); muz likewise
  /// 2 (gamma_d / gamma_t) (f_max - f_min); tau_i the gravity torque of the
  /// links beyond joint i and the payload held horizontally. f_max, f_min:
  /// the plant's rotor limits (f_max by default the total weight, f_min 0).
  static NormalisationScales Default(const models::AerialManipulatorParameters& plant,
                                     const PlantOptions& plant_options = {});
  /// Every entry finite and > 0, sizes 6 + n and 4 + n.
  bool IsValid(int num_links, std::string* why) const;
};

struct TuningGoal {
  GoalType type = GoalType::kTracking;
  bool hard = false;
  /// The goal's bound in SI units (m, s, rad; dimensionless for tracking and
  /// smoothness; seed units for g1, g2); finite and > 0. Unused by rotor_forces.
  double limit = 1.0;
  /// Overshoot and settling time: link 1..n, or 0 for the worst link.
  int link = 0;
  /// Rotor forces: the allowed band [min_n, max_n] (N), min_n < max_n.
  double min_n = 0.0;
  double max_n = 0.0;
  /// Margins: the disk-based gain (dB) and phase (rad) margins every listed
  /// loop keeps at every operating point (0: no requirement of that kind),
  /// and the loops (LoopNames; empty: every loop).
  double gain_margin_db = 0.0;
  double phase_margin_rad = 0.0;
  std::vector<std::string> loops{};
  /// Poles: the closed loop's spectral radius at most this (0: none) and
  /// every mode's damping ratio at least min_damping (0: none).
  double max_spectral_radius = 0.0;
  double min_damping = 0.0;

  /// Column name: tracking, smoothness, g1, g2 (with _limit when hard, so a
  /// hard bound can sit beside the objective), overshoot1 (or overshoot for
  /// the worst link), settling1, max_position_deviation, tracking_start,
  /// max_tilt, rotor_forces, margins, poles.
  std::string Name() const;
  /// Throws std::invalid_argument naming `field` when the limit or link is out of range.
  void Validate(int num_links, const std::string& field) const;
};

struct GoalContext {
  NormalisationScales scales;
  double sample_time_s = 0.02;
  double tracking_threshold_m = 0.1;  ///< the band tracking_start waits for (m)
};

/// A goal that cannot be measured at all (no samples) scores this value.
/// Goals that can be graded are: a link that never settles scores
/// max(1, T_end / limit) (1 + r), r its final error over its settling band
/// (r > 1 when it ends outside); a tracking band never entered scores
/// max(1, T_end / limit) (1 + e_min / threshold) for tracking_start and
/// 1 + e_min / limit for max_position_deviation, e_min the closest approach.
/// Each is above 1 (failed) and falls as the run gets closer, so the search
/// sees a slope instead of a plateau.
inline constexpr double kUnmeasuredGoalValue = 1000.0;

/// Default bounds: saturation at most 2 % of the flight, the body at least
/// 0.3 m above the ground.
inline constexpr double kDefaultSaturationShare = 0.02;
inline constexpr double kDefaultMinAltitudeM = 0.3;

/// Raw measures behind the goals (unnormalised by any limit).
double TrackingValue(const Metrics& metrics, const NormalisationScales& scales);
double SmoothnessValue(const Metrics& metrics, const NormalisationScales& scales, double sample_time_s);

/// The normalised value v of a goal on one run (v <= 1: met). Runs that
/// diverged must be handled by the caller (their metrics cover part of the run).
double GoalValue(const TuningGoal& goal, const Metrics& metrics, const GoalContext& context);

/// Whether a run whose first samples gave so_far misses the goal (GoalValue
/// > 1) whatever its later samples do, when it runs to its end (samples
/// intervals K: its sums then have K terms, its last sample is at K
/// sample_time_s). True only where the rest cannot bring the value back:
/// largest and smallest values over the samples (tilt, rotor forces,
/// altitude, overshoot, position deviation once tracking), sums over them
/// (g1, g2, and tracking and smoothness over all K terms), the time
/// saturated over the whole run, and a settling or tracking time already
/// past its limit (or a link still outside its band, or tracking not yet
/// begun, past it). Before the first sample, and for loop goals: false. A
/// run that ends early (diverged) is a miss anyway.
bool MissedForCertain(const TuningGoal& goal, const Metrics& so_far, int samples, const GoalContext& context);

/// A hard goal's miss in words with its measured value and bound, e.g.
/// "max_position_deviation 0.231 m > 0.1 m"; empty when met (v <= 1).
std::string DescribeMiss(const TuningGoal& goal, const Metrics& metrics, const GoalContext& context);

/// The default hard bound on smoothness: the RMS input rates within 10
/// times their tolerance ellipsoid. An input chattering by +-A every sample
/// alone passes only while A <= 5 T_s r_j (10 % of its natural size r_j at
/// the seed's T_s = 0.02 s). The seed's hand-tuned set 4 scores 21 on the
/// seed case; the chattering knee of a run without the bound scored 7.2e6.
inline constexpr double kDefaultSmoothnessLimit = 100.0;

/// The default poles goal's bound on the linearised closed loop's spectral
/// radius: every mode decays, the slowest within 20,000 s at the seed's
/// T_s = 0.02 s (-T_s / ln rho). Without it, the front keeps rows that meet
/// every goal on the 32 s task but grow in a longer flight.
inline constexpr double kDefaultMaxSpectralRadius = 0.999999;

/// The default goals of `sera tune`: soft tracking and smoothness; hard:
/// smoothness <= kDefaultSmoothnessLimit (no chatter), a
/// position error of at most 0.1 m once the band is entered, entered by
/// 10 s, every joint's overshoot <= 10 deg and settling <= 10 s, tilt <= 45
/// deg; demanded rotor forces within the airframe's band [f_min, f_max]
/// (also when the plant does not clip: f_max defaults to the weight), the
/// demand outside that band for at most kDefaultSaturationShare of the
/// flight, the body at least kDefaultMinAltitudeM above the ground, and the
/// linearised closed loop stable (spectral radius <= kDefaultMaxSpectralRadius).
std::vector<TuningGoal> DefaultGoals(const models::AerialManipulatorParameters& plant,
                                     const PlantOptions& plant_options);
/// The seed's objectives as soft goals: "g1,g2" or "g1,g2,overshoot1".
std::vector<TuningGoal> SeedGoals(bool with_overshoot);

}  // namespace sera::tuning
