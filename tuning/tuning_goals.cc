#include "sera/tuning/tuning_goals.h"

#include "sera/models/angles.h"
#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>

namespace sera::tuning {
namespace {
using models::kDeg;


struct GoalName {
  GoalType type;
  const char* name;
};
constexpr GoalName kGoalNames[] = {
    {GoalType::kTracking, "tracking"},
    {GoalType::kSmoothness, "smoothness"},
    {GoalType::kG1, "g1"},
    {GoalType::kG2, "g2"},
    {GoalType::kOvershoot, "overshoot"},
    {GoalType::kSettlingTime, "settling_time"},
    {GoalType::kMaxPositionDeviation, "max_position_deviation"},
    {GoalType::kTrackingStart, "tracking_start"},
    {GoalType::kMaxTilt, "max_tilt"},
    {GoalType::kRotorForces, "rotor_forces"},
    {GoalType::kSaturationTime, "saturation_time"},
    {GoalType::kMinAltitude, "min_altitude"},
    {GoalType::kMargins, "margins"},
    {GoalType::kPoles, "poles"},
};

std::string Figure(double v) {
  std::ostringstream out;
  out.precision(3);
  out << v;
  return out.str();
}

bool PerLink(GoalType type) { return type == GoalType::kOvershoot || type == GoalType::kSettlingTime; }

double Measured(const std::optional<double>& v) { return v ? *v : kUnmeasuredGoalValue; }

// A time goal that was never reached: at least the whole run over the limit
// (and at least 1), times 1 + how far the run stayed from reaching it.
double NeverReached(double limit_s, const Metrics& m, double distance) {
  return std::max(1.0, m.last_time_s / limit_s) * (1.0 + distance);
}

// Worst (largest) per-link value over the goal's links; a link that never
// settles is graded by its final error (NeverReached).
double LinkValue(const TuningGoal& goal, const Metrics& m) {
  const int links = static_cast<int>(m.overshoot_deg.size());
  const int first = goal.link > 0 ? goal.link - 1 : 0;
  const int last = goal.link > 0 ? goal.link : links;
  double worst = 0.0;
  for (int i = first; i < last && i < links; ++i) {
    double v = 0.0;
    if (goal.type == GoalType::kOvershoot) {
      v = m.overshoot_deg[i] * kDeg / goal.limit;
    } else {
      const double residual = i < static_cast<int>(m.settling_residual.size()) ? m.settling_residual[i] : 1.0;
      v = m.settling_time_s[i] ? *m.settling_time_s[i] / goal.limit : NeverReached(goal.limit, m, residual);
    }
    worst = std::max(worst, v);
  }
  return worst;
}

}  // namespace

const char* ToString(GoalType type) {
  for (const auto& g : kGoalNames)
    if (g.type == type) return g.name;
  return "unknown";
}

GoalType ParseGoalType(const std::string& name, const std::string& field) {
  for (const auto& g : kGoalNames)
    if (name == g.name) return g.type;
  std::string allowed;
  for (const auto& g : kGoalNames) allowed += std::string(allowed.empty() ? "" : ", ") + g.name;
  throw std::invalid_argument(field + ": unknown goal type '" + name + "'; expected one of " + allowed);
}

NormalisationScales NormalisationScales::Default(const models::AerialManipulatorParameters& p,
                                                 const PlantOptions& o) {
  const int n = p.num_links();
  NormalisationScales s;
  s.error.resize(6 + n);
  s.error << 0.1, 0.1, 0.1, 5 * kDeg, 5 * kDeg, 5 * kDeg, Eigen::VectorXd::Constant(n, 2 * kDeg);
  const double weight = p.total_mass_kg() * p.gravity_mps2;
  s.rate.resize(4 + n);
  s.rate[0] = weight;
  const double f_min = o.rotor_limits.enabled ? o.rotor_limits.min_n : 0.0;
  const double f_span = o.rotor_limits.max_n.value_or(weight) - f_min;
  s.rate[1] = s.rate[2] = p.rotor_arm_length_m * f_span;
  s.rate[3] = 2.0 * p.drag_thrust_ratio() * f_span;
  for (int i = 0; i < n; ++i) {
    // Links i..n-1 and the payload held horizontally about joint i.
    double torque = 0.0, reach = 0.0;
    for (int j = i; j < n; ++j) {
      torque += p.links[j].mass_kg * (reach + 0.5 * p.links[j].length_m);
      reach += p.links[j].length_m;
    }
    torque += p.payload_kg * reach;
    s.rate[4 + i] = torque * p.gravity_mps2;
  }
  return s;
}

bool NormalisationScales::IsValid(int n, std::string* why) const {
  std::ostringstream out;
  if (error.size() != 6 + n) {
    out << "tuning.scales: expected " << 6 + n << " error tolerances, got " << error.size();
  } else if (rate.size() != 4 + n) {
    out << "tuning.scales: expected " << 4 + n << " rate tolerances, got " << rate.size();
  } else {
    for (int i = 0; i < error.size() && out.str().empty(); ++i)
      if (!(error[i] > 0.0 && std::isfinite(error[i]))) out << "tuning.scales: error tolerance " << i << " must be finite and > 0, got " << error[i];
    for (int j = 0; j < rate.size() && out.str().empty(); ++j)
      if (!(rate[j] > 0.0 && std::isfinite(rate[j]))) out << "tuning.scales: rate tolerance " << j << " must be finite and > 0, got " << rate[j];
  }
  if (out.str().empty()) return true;
  if (why) *why = out.str();
  return false;
}

std::string TuningGoal::Name() const {
  switch (type) {
    case GoalType::kOvershoot: return link > 0 ? "overshoot" + std::to_string(link) : "overshoot";
    case GoalType::kSettlingTime: return link > 0 ? "settling" + std::to_string(link) : "settling";
    case GoalType::kTracking:
    case GoalType::kSmoothness:
    case GoalType::kG1:
    case GoalType::kG2:
      // A hard bound beside the soft objective of the same measure.
      return std::string(ToString(type)) + (hard ? "_limit" : "");
    default: return ToString(type);
  }
}

void TuningGoal::Validate(int num_links, const std::string& field) const {
  if (type == GoalType::kMargins) {
    // The disk margin alpha < 2 of a finite gain margin and a phase margin below 90 deg.
    if (!(gain_margin_db >= 0.0 && gain_margin_db <= 40.0))
      throw std::invalid_argument(field + ".gain_db: expected 0 < gain_db <= 40 dB, got " + Figure(gain_margin_db));
    if (!(phase_margin_rad >= 0.0 && phase_margin_rad < std::numbers::pi / 2.0))
      throw std::invalid_argument(field + ".phase_deg: expected 0 < phase_deg < 90 deg, got " +
                                  Figure(phase_margin_rad * 180.0 / std::numbers::pi));
    if (gain_margin_db == 0.0 && phase_margin_rad == 0.0)
      throw std::invalid_argument(field + ": a margins goal needs gain_db, phase_deg or both");
    return;
  }
  if (type == GoalType::kPoles) {
    if (!(max_spectral_radius >= 0.0 && max_spectral_radius < 1.0))
      throw std::invalid_argument(field + ".max_spectral_radius: expected 0 < value < 1, got " + Figure(max_spectral_radius));
    if (!(min_damping >= 0.0 && min_damping < 1.0))
      throw std::invalid_argument(field + ".min_damping: expected 0 < value < 1, got " + Figure(min_damping));
    if (max_spectral_radius == 0.0 && min_damping == 0.0)
      throw std::invalid_argument(field + ": a poles goal needs max_spectral_radius, min_damping or both");
    return;
  }
  if (type == GoalType::kRotorForces) {
    if (!(std::isfinite(min_n) && std::isfinite(max_n) && min_n < max_n))
      throw std::invalid_argument(field + ": expected finite min_n < max_n, got [" + std::to_string(min_n) + ", " +
                                  std::to_string(max_n) + "] N");
    return;
  }
  if (!(limit > 0.0 && std::isfinite(limit)))
    throw std::invalid_argument(field + ": expected a finite limit > 0, got " + std::to_string(limit));
  if (PerLink(type) && (link < 0 || link > num_links))
    throw std::invalid_argument(field + ".link: expected 1.." + std::to_string(num_links) +
                                " (or none for every link), got " + std::to_string(link));
}

double TrackingValue(const Metrics& m, const NormalisationScales& s) {
  if (m.summed_samples <= 0) return kUnmeasuredGoalValue;
  double sum = 0.0;
  for (size_t i = 0; i < m.squared_error_sum.size(); ++i) sum += m.squared_error_sum[i] / (s.error[i] * s.error[i]);
  return sum / m.summed_samples;
}

double SmoothnessValue(const Metrics& m, const NormalisationScales& s, double sample_time_s) {
  if (m.summed_samples <= 0) return kUnmeasuredGoalValue;
  double sum = 0.0;
  for (size_t j = 0; j < m.squared_rate_sum.size(); ++j) {
    // squared_rate_sum holds 1/2 dw^2 (the seed's G2 terms).
    const double r = s.rate[j] * sample_time_s;
    sum += 2.0 * m.squared_rate_sum[j] / (r * r);
  }
  return sum / m.summed_samples;
}

double GoalValue(const TuningGoal& goal, const Metrics& m, const GoalContext& c) {
  switch (goal.type) {
    case GoalType::kTracking: return TrackingValue(m, c.scales) / goal.limit;
    case GoalType::kSmoothness: return SmoothnessValue(m, c.scales, c.sample_time_s) / goal.limit;
    case GoalType::kG1: return m.g1 / goal.limit;
    case GoalType::kG2: return m.g2 / goal.limit;
    case GoalType::kOvershoot:
    case GoalType::kSettlingTime: return LinkValue(goal, m);
    case GoalType::kMaxPositionDeviation:
      if (m.max_position_deviation_m) return *m.max_position_deviation_m / goal.limit;
      return m.min_position_error_m ? 1.0 + *m.min_position_error_m / goal.limit : kUnmeasuredGoalValue;
    case GoalType::kTrackingStart:
      if (m.tracking_starts_s) return *m.tracking_starts_s / goal.limit;
      return m.min_position_error_m ? NeverReached(goal.limit, m, *m.min_position_error_m / c.tracking_threshold_m)
                                    : kUnmeasuredGoalValue;
    case GoalType::kMaxTilt: return m.max_tilt_rad / goal.limit;
    case GoalType::kRotorForces: {
      if (!m.min_demanded_rotor_force_n || !m.max_demanded_rotor_force_n) return kUnmeasuredGoalValue;
      // Distance from the band's centre in half-widths: 1 at either edge.
      const double centre = 0.5 * (goal.min_n + goal.max_n), half = 0.5 * (goal.max_n - goal.min_n);
      return std::max(*m.max_demanded_rotor_force_n - centre, centre - *m.min_demanded_rotor_force_n) / half;
    }
    case GoalType::kSaturationTime:
      if (!(m.last_time_s > 0.0)) return kUnmeasuredGoalValue;
      return m.saturation_time_s / (m.last_time_s * goal.limit);
    case GoalType::kMinAltitude:
      // 1 at the bound, 0 at twice the bound, 2 on the ground: graded both ways.
      return m.min_altitude_m ? (2.0 * goal.limit - *m.min_altitude_m) / goal.limit : kUnmeasuredGoalValue;
    case GoalType::kMargins:
    case GoalType::kPoles:
      throw std::logic_error(std::string("goal ") + ToString(goal.type) +
                             " is scored on the linearised loop (LoopGoalValue), not on a flight's metrics");
  }
  return Measured(std::nullopt);
}

bool IsLoopGoal(GoalType type) { return type == GoalType::kMargins || type == GoalType::kPoles; }

namespace {

// A per-link time goal (settling) past its limit on one of its links: settled
// after the limit (it can only settle later), or still outside its band at a
// sample past it.
bool SettlesTooLate(const TuningGoal& goal, const Metrics& m) {
  const int links = static_cast<int>(m.settling_time_s.size());
  for (int i = goal.link > 0 ? goal.link - 1 : 0; i < (goal.link > 0 ? goal.link : links) && i < links; ++i) {
    const std::optional<double>& settled = m.settling_time_s[i];
    if (settled ? *settled > goal.limit : m.last_time_s > goal.limit) return true;
  }
  return false;
}

}  // namespace

bool MissedForCertain(const TuningGoal& goal, const Metrics& so_far, int samples, const GoalContext& context) {
  if (!so_far.min_altitude_m) return false;  // no sample yet: nothing is measured
  switch (goal.type) {
    case GoalType::kMaxTilt:
    case GoalType::kRotorForces:
    case GoalType::kMinAltitude:
    case GoalType::kOvershoot:
    case GoalType::kG1:
    case GoalType::kG2: return GoalValue(goal, so_far, context) > 1.0;
    case GoalType::kTracking:
    case GoalType::kSmoothness: {  // the sums so far over all K terms: the rest only adds
      Metrics whole = so_far;
      whole.summed_samples = samples;
      return so_far.summed_samples > 0 && GoalValue(goal, whole, context) > 1.0;
    }
    case GoalType::kMaxPositionDeviation:
      return so_far.max_position_deviation_m && GoalValue(goal, so_far, context) > 1.0;
    case GoalType::kTrackingStart:
      return so_far.tracking_starts_s ? *so_far.tracking_starts_s > goal.limit : so_far.last_time_s > goal.limit;
    case GoalType::kSettlingTime: return SettlesTooLate(goal, so_far);
    case GoalType::kSaturationTime:
      return so_far.saturation_time_s > goal.limit * samples * context.sample_time_s;
    case GoalType::kMargins:
    case GoalType::kPoles: return false;
  }
  return false;
}

namespace {

// The worst link of a per-link goal that never settled, or -1.
int UnsettledLink(const TuningGoal& goal, const Metrics& m) {
  const int links = static_cast<int>(m.settling_time_s.size());
  for (int i = goal.link > 0 ? goal.link - 1 : 0; i < (goal.link > 0 ? goal.link : links) && i < links; ++i)
    if (!m.settling_time_s[i]) return i;
  return -1;
}

}  // namespace

std::string DescribeMiss(const TuningGoal& goal, const Metrics& m, const GoalContext& c) {
  const double v = GoalValue(goal, m, c);
  if (v <= 1.0) return "";
  const std::string name = goal.Name();
  switch (goal.type) {
    case GoalType::kOvershoot:
      return name + " " + Figure(v * goal.limit / kDeg) + " deg > " + Figure(goal.limit / kDeg) + " deg";
    case GoalType::kMaxTilt:
      return name + " " + Figure(m.max_tilt_rad / kDeg) + " deg > " + Figure(goal.limit / kDeg) + " deg";
    case GoalType::kSettlingTime: {
      const int i = UnsettledLink(goal, m);
      if (i >= 0)
        return name + ": link " + std::to_string(i + 1) + " never settles (ends " +
               Figure(i < static_cast<int>(m.settling_residual.size()) ? m.settling_residual[i] : 0.0) +
               " x its band off)";
      return name + " " + Figure(v * goal.limit) + " s > " + Figure(goal.limit) + " s";
    }
    case GoalType::kMaxPositionDeviation:
    case GoalType::kTrackingStart:
      if (!m.tracking_starts_s)
        return name + ": never within " + Figure(c.tracking_threshold_m) + " m of the reference (closest " +
               Figure(m.min_position_error_m.value_or(NAN)) + " m)";
      return goal.type == GoalType::kTrackingStart
                 ? name + " " + Figure(*m.tracking_starts_s) + " s > " + Figure(goal.limit) + " s"
                 : name + " " + Figure(*m.max_position_deviation_m) + " m > " + Figure(goal.limit) + " m";
    case GoalType::kRotorForces:
      return name + ": demanded " + Figure(m.min_demanded_rotor_force_n.value_or(NAN)) + " ... " +
             Figure(m.max_demanded_rotor_force_n.value_or(NAN)) + " N, outside [" + Figure(goal.min_n) + ", " +
             Figure(goal.max_n) + "] N";
    case GoalType::kSaturationTime:
      return name + " " + Figure(100.0 * v * goal.limit) + " % > " + Figure(100.0 * goal.limit) + " % of the flight";
    case GoalType::kMinAltitude:
      return name + " " + Figure(m.min_altitude_m.value_or(NAN)) + " m < " + Figure(goal.limit) + " m";
    default: return name + " " + Figure(v * goal.limit) + " > " + Figure(goal.limit);
  }
}

std::vector<TuningGoal> DefaultGoals(const models::AerialManipulatorParameters& plant,
                                     const PlantOptions& plant_options) {
  std::vector<TuningGoal> goals = {
      {GoalType::kTracking, false, 1.0},
      {GoalType::kSmoothness, false, 1.0},
      // No chatter: at most kDefaultSmoothnessLimit (see the header).
      {GoalType::kSmoothness, true, kDefaultSmoothnessLimit},
      {GoalType::kMaxPositionDeviation, true, 0.1},
      {GoalType::kTrackingStart, true, 10.0},
      {GoalType::kOvershoot, true, 10 * kDeg},
      {GoalType::kSettlingTime, true, 10.0},
      {GoalType::kMaxTilt, true, 45 * kDeg},
      {GoalType::kSaturationTime, true, kDefaultSaturationShare},
      {GoalType::kMinAltitude, true, kDefaultMinAltitudeM},
  };
  // Rotors only push, and only so hard: the band is a requirement also for
  // an idealised plant that delivers any force, so that gains tuned on it
  // are gains a real airframe can fly. (The seed's 1.24 kg m^2 body on a
  // 0.1 m rotor arm cannot: its set 4 demands -18.5 ... 33.5 N.)
  TuningGoal rotors{GoalType::kRotorForces, true};
  const models::RotorBand band = AirframeRotorBand(plant, plant_options);
  rotors.min_n = band.min_n;
  rotors.max_n = band.max_n;
  goals.push_back(rotors);
  // A front row that meets every goal on the task can still be unstable as
  // linearised, growing slowly beyond the task's length: require stability
  // at hover and along the path.
  TuningGoal poles{GoalType::kPoles, true};
  poles.max_spectral_radius = kDefaultMaxSpectralRadius;
  goals.push_back(poles);
  return goals;
}

std::vector<TuningGoal> SeedGoals(bool with_overshoot) {
  std::vector<TuningGoal> goals = {{GoalType::kG1, false, 1.0}, {GoalType::kG2, false, 1.0}};
  // limit 1 deg: the objective is link 1's overshoot in degrees, as in the seed.
  if (with_overshoot) goals.push_back({GoalType::kOvershoot, false, kDeg, 1});
  return goals;
}

}  // namespace sera::tuning
