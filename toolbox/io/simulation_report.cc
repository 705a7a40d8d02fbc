#include "sera/toolbox/io/simulation_report.h"

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>
#include <iomanip>
#include <sstream>
#include <stdexcept>

namespace sera::toolbox {
namespace {

nlohmann::json Optional(const std::optional<double>& v) {
  return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
}

std::string Format(const std::optional<double>& v, int precision) {
  if (!v) return "-";
  std::ostringstream os;
  os << std::fixed << std::setprecision(precision) << *v;
  return os.str();
}

}  // namespace

nlohmann::json MetricsJson(const tuning::SimulationResult& r) {
  const tuning::Metrics& m = r.metrics;
  nlohmann::json settling = nlohmann::json::array();
  for (const auto& s : m.settling_time_s) settling.push_back(Optional(s));
  nlohmann::json j;
  j["status"] = tuning::ToString(r.status);
  j["diverged_at_s"] = Optional(r.diverged_at_s);
  // A diverged run says why; a failed integrator gives its own message.
  if (r.status != tuning::SimulationStatus::kCompleted) j["divergence_reason"] = r.divergence_reason;
  // A run that stopped before its first summed sample has no G1, G2,
  // overshoot or tilt: null, never the 0 that would read as the best score.
  const bool flown = m.summed_samples > 0;
  j["overshoot_deg"] = flown ? nlohmann::json(m.overshoot_deg) : nlohmann::json(std::vector<std::nullptr_t>(m.overshoot_deg.size()));
  j["settling_time_s"] = settling;
  j["tracking_starts_s"] = Optional(m.tracking_starts_s);
  j["tracking_phase_found"] = m.tracking_starts_s.has_value();
  j["max_position_deviation_m"] = Optional(m.max_position_deviation_m);
  j["max_attitude_deviation_deg"] = Optional(m.max_attitude_deviation_deg);
  j["max_tilt_deg"] = flown ? nlohmann::json(m.max_tilt_rad * 180.0 / 3.14159265358979323846) : nlohmann::json();
  j.update(FeasibilityJson(m));
  j["g1"] = flown ? nlohmann::json(m.g1) : nlohmann::json();
  j["g2"] = flown ? nlohmann::json(m.g2) : nlohmann::json();
  j["samples_completed"] = r.samples_completed;
  j["derivative_evaluations"] = r.derivative_evaluations;
  j["wall_time_s"] = r.wall_time_s;
  return j;
}

nlohmann::json FeasibilityJson(const tuning::Metrics& m) {
  nlohmann::json j;
  j["min_demanded_rotor_force_n"] = Optional(m.min_demanded_rotor_force_n);
  j["max_demanded_rotor_force_n"] = Optional(m.max_demanded_rotor_force_n);
  j["min_applied_rotor_force_n"] = Optional(m.min_applied_rotor_force_n);
  j["max_applied_rotor_force_n"] = Optional(m.max_applied_rotor_force_n);
  j["saturation_time_s"] = m.saturation_time_s;
  j["within_rotor_limits"] = m.within_rotor_limits ? nlohmann::json(*m.within_rotor_limits) : nlohmann::json();
  j["peak_joint_torque_nm"] = m.peak_joint_torque_nm;
  j["min_altitude_m"] = Optional(m.min_altitude_m);
  return j;
}

std::string RotorBandViolation(const tuning::Metrics& m, double lo, double hi) {
  if (!m.min_demanded_rotor_force_n || !m.max_demanded_rotor_force_n) return "";
  if (*m.min_demanded_rotor_force_n >= lo && *m.max_demanded_rotor_force_n <= hi) return "";
  std::ostringstream out;
  out.precision(3);
  out << "demanded rotor forces " << *m.min_demanded_rotor_force_n << " ... " << *m.max_demanded_rotor_force_n
      << " N, outside the band [" << lo << ", " << hi << "] N";
  return out.str();
}

void WriteTrajectoryCsv(const tuning::SimulationResult& r, int n, std::ostream& out) {
  std::vector<std::string> q = {"x", "y", "z", "phi", "theta", "psi"};
  for (int i = 1; i <= n; ++i) q.push_back("eta" + std::to_string(i));
  out << "t";
  for (const auto& c : q) out << "," << c;
  for (const auto& c : q) out << "," << c << "_dot";
  for (const auto& c : q) out << "," << c << "_ref";
  out << ",fz,mux,muy,muz";
  for (int i = 1; i <= n; ++i) out << ",tau" << i;
  out << ",f1,f2,f3,f4\n";
  const tuning::Trajectory& tr = r.trajectory;
  char buffer[40];
  auto cell = [&](double v) {
    std::snprintf(buffer, sizeof buffer, ",%.17g", v);
    out << buffer;
  };
  const bool rates = tr.qd.rows() == tr.size();
  for (int k = 0; k < tr.size(); ++k) {
    std::snprintf(buffer, sizeof buffer, "%.17g", tr.t[k]);
    out << buffer;
    for (int c = 0; c < tr.q.cols(); ++c) cell(tr.q(k, c));
    for (int c = 0; c < tr.q.cols(); ++c) cell(rates ? tr.qd(k, c) : std::nan(""));
    for (int c = 0; c < tr.reference.cols(); ++c) cell(tr.reference(k, c));
    for (int c = 0; c < tr.w.cols(); ++c) cell(tr.w(k, c));
    for (int c = 0; c < 4; ++c) cell(tr.rotor_forces(k, c));
    out << "\n";
  }
}

void PrintMetricsTable(const tuning::SimulationResult& r, std::ostream& out) {
  const tuning::Metrics& m = r.metrics;
  out << "status: " << tuning::ToString(r.status);
  if (r.diverged_at_s) out << " at t = " << std::fixed << std::setprecision(2) << *r.diverged_at_s << " s (" << r.divergence_reason << ")";
  out << "\n";
  out << "link  overshoot_deg  settling_time_s\n";
  const bool flown = m.summed_samples > 0;  // else no G1, G2 or overshoot: n/a
  for (size_t i = 0; i < m.overshoot_deg.size(); ++i) {
    const std::optional<double> overshoot = flown ? std::optional<double>(m.overshoot_deg[i]) : std::nullopt;
    out << std::setw(4) << i + 1 << "  " << std::setw(13) << Format(overshoot, 2) << "  "
        << std::setw(15) << Format(m.settling_time_s[i], 2) << "\n";
  }
  out << "tracking phase starts:      " << Format(m.tracking_starts_s, 2) << " s\n";
  out << "max position deviation:     " << Format(m.max_position_deviation_m, 3) << " m (tracking phase)\n";
  out << "max attitude deviation:     " << Format(m.max_attitude_deviation_deg, 2) << " deg (tracking phase)\n";
  out << "rotor forces demanded:      " << Format(m.min_demanded_rotor_force_n, 2) << " ... "
      << Format(m.max_demanded_rotor_force_n, 2) << " N";
  if (m.within_rotor_limits) out << (*m.within_rotor_limits ? " (within the rotor band)" : " (OUTSIDE the rotor band)");
  out << "\nrotor forces applied:       " << Format(m.min_applied_rotor_force_n, 2) << " ... "
      << Format(m.max_applied_rotor_force_n, 2) << " N; demand outside the band for " << std::fixed
      << std::setprecision(2) << m.saturation_time_s << " s\n";
  out << "lowest altitude:            " << Format(m.min_altitude_m, 3) << " m\n";
  out << "peak joint torques:        ";
  for (double t : m.peak_joint_torque_nm) out << " " << std::setprecision(3) << t;
  out << " N m\n" << std::defaultfloat;
  if (!flown) {
    out << "G1 (tracking error):        n/a (no sample flown)\nG2 (control rate):          n/a (no sample flown)\n";
    return;
  }
  out << "G1 (tracking error):        " << std::setprecision(6) << std::defaultfloat << m.g1 << "\n";
  out << "G2 (control rate):          " << m.g2 << "\n";
}

}  // namespace sera::toolbox
