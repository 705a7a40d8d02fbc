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
nlohmann::json MetricsJson(const tuning::SimulationResult& result);

/// Header t, x,y,z,phi,theta,psi,eta1..etan (m, rad), x_dot..etan_dot (m/s,
/// rad/s), x_ref..etan_ref (references; phi_ref, theta_ref are the cascade's
/// commanded phi_d, theta_d), fz,mux,muy,muz, tau1..taun (applied inputs, N,
/// N m), f1..f4 (applied rotor forces, N); 17 significant digits.
void WriteTrajectoryCsv(const tuning::SimulationResult& result, int num_links, std::ostream& out);

/// A short human-readable table of the metrics.
void PrintMetricsTable(const tuning::SimulationResult& result, std::ostream& out);

}  // namespace sera::toolbox
