#pragma once
// Reports of one closed-loop run: the metrics as JSON (metrics.json) and as a
// terminal table, and the trajectory as CSV (trajectory.csv, SI units and
// radians, one row per control sample from t = 0).

#include <ostream>
#include <string>

#include <nlohmann/json.hpp>

#include "sera/tuning/closed_loop_simulator.h"

namespace sera::toolbox {

/// status, diverged_at_s, overshoot_deg, settling_time_s, tracking_starts_s,
/// max_position_deviation_m, max_attitude_deviation_deg, g1, g2, wall_time_s, ...
/// Missing values are null, never NaN.
/// Includes FeasibilityJson's fields.
nlohmann::json MetricsJson(const tuning::SimulationResult& result);

/// Actuator feasibility of a run, the same fields everywhere (metrics.json,
/// front rows, select, compare, study results): min/max_demanded_rotor_force_n,
/// min/max_applied_rotor_force_n, saturation_time_s, within_rotor_limits,
/// peak_joint_torque_nm (per joint), min_altitude_m. Missing values are null.
nlohmann::json FeasibilityJson(const tuning::Metrics& metrics);

/// "demanded rotor forces -18.5 ... 33.5 N, outside the band [0, 22.6] N" when
/// the run's demand left the band, else empty.
std::string RotorBandViolation(const tuning::Metrics& metrics, double band_min_n, double band_max_n);

/// Header t, x,y,z,phi,theta,psi,eta1..etan (m, rad), x_dot..etan_dot (m/s,
/// rad/s), x_ref..etan_ref (references; phi_ref, theta_ref are the cascade's
/// commanded phi_d, theta_d), fz,mux,muy,muz, tau1..taun (applied inputs, N,
/// N m), f1..f4 (applied rotor forces, N); 17 significant digits.
void WriteTrajectoryCsv(const tuning::SimulationResult& result, int num_links, std::ostream& out);

/// A short human-readable table of the metrics.
void PrintMetricsTable(const tuning::SimulationResult& result, std::ostream& out);

}  // namespace sera::toolbox
