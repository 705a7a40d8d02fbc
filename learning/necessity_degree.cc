#include "sera/learning/necessity_degree.h"

#include "sera/models/field_error.h"
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace sera::learning {
namespace {

using models::FailWith;
using models::FieldGot;

void CheckReadingField(const char* field, double value) {
  if (!std::isfinite(value) || value < 0.0) {
    throw std::invalid_argument(FieldGot(field, "a finite value >= 0", value));
  }
}

}  // namespace

std::string_view NecessityNormalisationName(NecessityNormalisation n) {
  return n == NecessityNormalisation::kRelative ? "relative" : "raw";
}

NecessityNormalisation ParseNecessityNormalisation(std::string_view name,
                                                   std::string_view field) {
  if (name == "relative") return NecessityNormalisation::kRelative;
  if (name == "raw") return NecessityNormalisation::kRawSi;
  throw std::invalid_argument(std::string(field) + ": expected relative or raw, got '" +
                              std::string(name) + "'");
}

bool NecessityDegreeParameters::IsValid(std::string* why) const {
  static const char* kNames[4] = {"a1", "a2", "a3", "a4"};
  for (int i = 0; i < 4; ++i) {
    if (!std::isfinite(a[i]) || a[i] < 0.0) return FailWith(why, FieldGot(kNames[i], "a finite weight >= 0", a[i]));
  }
  if (!std::isfinite(phi_e_rad) || phi_e_rad <= 0.0) return FailWith(why, FieldGot("phi_e", "> 0", phi_e_rad));
  if (!std::isfinite(theta_e_rad) || theta_e_rad <= 0.0) {
    return FailWith(why, FieldGot("theta_e", "> 0", theta_e_rad));
  }
  if (!std::isfinite(cog_change_e_m) || cog_change_e_m <= 0.0) {
    return FailWith(why, FieldGot("cog_change_e", "> 0 (m)", cog_change_e_m));
  }
  if (!std::isfinite(end_effector_change_e_m) || end_effector_change_e_m <= 0.0) {
    return FailWith(why, FieldGot("end_effector_change_e", "> 0 (m)", end_effector_change_e_m));
  }
  if (!(alpha_threshold >= 0.0 && alpha_threshold <= 1.0)) {
    return FailWith(why, FieldGot("alpha_threshold", "[0, 1]", alpha_threshold));
  }
  return true;
}

double Sigmoid(double x) {
  if (x == std::numeric_limits<double>::infinity()) return 1.0;
  if (x == -std::numeric_limits<double>::infinity()) return 0.0;
  return 1.0 / (1.0 + std::exp(-x));
}

double NecessityArgument(const SituationReading& reading, const NecessityDegreeParameters& p) {
  std::string why;
  if (!p.IsValid(&why)) throw std::invalid_argument(why);
  CheckReadingField("max_abs_roll", reading.max_abs_roll_rad);
  CheckReadingField("max_abs_pitch", reading.max_abs_pitch_rad);
  CheckReadingField("cog_change", reading.cog_change_m);
  CheckReadingField("end_effector_change", reading.end_effector_change_m);
  if (reading.end_effector_change_m == 0.0) return std::numeric_limits<double>::infinity();
  const bool relative = p.normalisation == NecessityNormalisation::kRelative;
  auto term = [relative](double x, double x_e) { return relative ? (x - x_e) / x_e : x - x_e; };
  return p.a[0] * term(reading.max_abs_roll_rad, p.phi_e_rad) +
         p.a[1] * term(reading.max_abs_pitch_rad, p.theta_e_rad) +
         p.a[2] * term(reading.cog_change_m, p.cog_change_e_m) +
         p.a[3] * p.end_effector_change_e_m / reading.end_effector_change_m;
}

double NecessityDegree(const SituationReading& reading, const NecessityDegreeParameters& p) {
  return Sigmoid(NecessityArgument(reading, p));
}

long long MaxEpisodes(double alpha, long long episode_max_init, double b, double alpha_threshold) {
  if (episode_max_init < 1) {
    throw std::invalid_argument("episode_max_init: expected >= 1, got " +
                                std::to_string(episode_max_init));
  }
  if (!std::isfinite(b) || b < 0.0) throw std::invalid_argument(FieldGot("b", "a finite value >= 0", b));
  if (!(alpha >= 0.0 && alpha <= 1.0)) throw std::invalid_argument(FieldGot("alpha", "[0, 1]", alpha));
  if (!(alpha_threshold >= 0.0 && alpha_threshold <= 1.0)) {
    throw std::invalid_argument(FieldGot("alpha_threshold", "[0, 1]", alpha_threshold));
  }
  if (!IsNewSituation(alpha, alpha_threshold)) return episode_max_init;
  return std::llround(static_cast<double>(episode_max_init) * (1.0 + b * alpha));
}

}  // namespace sera::learning
