#include "sera/toolbox/config/tuning_settings.h"

#include "sera/tuning/closed_loop_linearization.h"

#include "sera/models/angles.h"
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "sera/toolbox/io/csv_table.h"
#include "sera/toolbox/io/yaml_fields.h"
#include "sera/tuning/pid_gains.h"

namespace sera::toolbox {
namespace {
using models::kDeg;

using F = YamlFields;
using tuning::GoalType;

// A goal's bound key and its unit factor to SI.
struct LimitKey {
  const char* key;
  double to_si;
};
LimitKey LimitKeyOf(GoalType type) {
  switch (type) {
    case GoalType::kOvershoot:
    case GoalType::kMaxTilt: return {"max_deg", kDeg};
    case GoalType::kSettlingTime:
    case GoalType::kTrackingStart: return {"max_s", 1.0};
    case GoalType::kMaxPositionDeviation: return {"max_m", 1.0};
    case GoalType::kRotorForces: return {"", 1.0};
    case GoalType::kSaturationTime: return {"max_share", 1.0};
    case GoalType::kMinAltitude: return {"min_m", 1.0};
    default: return {"max", 1.0};
  }
}

double DefaultLimit(GoalType type) {
  switch (type) {
    case GoalType::kOvershoot: return 10 * kDeg;
    case GoalType::kMaxTilt: return 45 * kDeg;
    case GoalType::kSettlingTime:
    case GoalType::kTrackingStart: return 10.0;
    case GoalType::kMaxPositionDeviation: return 0.1;
    case GoalType::kSaturationTime: return tuning::kDefaultSaturationShare;
    case GoalType::kMinAltitude: return tuning::kDefaultMinAltitudeM;
    default: return 1.0;
  }
}

YAML::Node Number(double v) { return YAML::Node(FormatDouble(v)); }

// A value that must be given > 0 (and below `below`, when not 0).
double PositiveField(const YAML::Node& node, const std::string& key, const std::string& path, double below) {
  const double v = F::Number(node[key], path + "." + key);
  if (!(v > 0.0) || (below > 0.0 && !(v < below)))
    throw std::invalid_argument(path + "." + key + ": expected 0 < " + key + (below > 0.0 ? " < " + FormatDouble(below) : "") +
                                ", got " + FormatDouble(v) + F::Where(node[key]));
  return v;
}

// margins: gain_db, phase_deg, loops; poles: max_spectral_radius, min_damping.
void ParseLoopGoal(const YAML::Node& node, const std::string& path, int num_links, tuning::TuningGoal* goal) {
  if (goal->type == GoalType::kMargins) {
    F::CheckKeys(node, path, {"type", "hard", "gain_db", "phase_deg", "loops"});
    if (node["gain_db"]) {
      goal->gain_margin_db = F::Number(node["gain_db"], path + ".gain_db");
      if (!(goal->gain_margin_db > 0.0 && goal->gain_margin_db <= 40.0))
        throw std::invalid_argument(path + ".gain_db: expected 0 < gain_db <= 40 (dB), got " +
                                    FormatDouble(goal->gain_margin_db) + F::Where(node["gain_db"]));
    }
    if (node["phase_deg"]) goal->phase_margin_rad = PositiveField(node, "phase_deg", path, 90.0) * kDeg;
    if (const YAML::Node loops = node["loops"]) {
      const std::vector<std::string> names = tuning::LoopNames(num_links);
      if (!loops.IsSequence() || loops.size() == 0)
        throw std::invalid_argument(path + ".loops: expected a non-empty list of loop names (omit it for every loop)" +
                                    F::Where(loops));
      for (size_t i = 0; i < loops.size(); ++i) {
        const std::string field = path + ".loops[" + std::to_string(i) + "]";
        const std::string name = F::String(loops[i], field);
        if (std::find(names.begin(), names.end(), name) == names.end()) {
          std::string allowed;
          for (const std::string& n : names) allowed += (allowed.empty() ? "" : ", ") + n;
          throw std::invalid_argument(field + ": unknown loop '" + name + "'; expected one of " + allowed + F::Where(loops[i]));
        }
        if (std::find(goal->loops.begin(), goal->loops.end(), name) != goal->loops.end())
          throw std::invalid_argument(field + ": loop '" + name + "' is listed twice" + F::Where(loops[i]));
        goal->loops.push_back(name);
      }
    }
  } else {
    F::CheckKeys(node, path, {"type", "hard", "max_spectral_radius", "min_damping"});
    if (node["max_spectral_radius"]) goal->max_spectral_radius = PositiveField(node, "max_spectral_radius", path, 1.0);
    if (node["min_damping"]) goal->min_damping = PositiveField(node, "min_damping", path, 1.0);
  }
}

tuning::TuningGoal ParseGoal(const YAML::Node& node, const std::string& path, int num_links) {
  if (!node.IsMap()) throw std::invalid_argument(path + ": expected a mapping with a type" + F::Where(node));
  if (!node["type"]) throw std::invalid_argument(path + ".type: missing; every goal needs a type" + F::Where(node));
  tuning::TuningGoal goal;
  goal.type = tuning::ParseGoalType(F::String(node["type"], path + ".type"), path + ".type");
  goal.limit = DefaultLimit(goal.type);
  const LimitKey limit = LimitKeyOf(goal.type);
  if (goal.type == GoalType::kRotorForces) {
    F::CheckKeys(node, path, {"type", "hard", "min_n", "max_n"});
    if (!node["min_n"] || !node["max_n"])
      throw std::invalid_argument(path + ": rotor_forces needs min_n and max_n (N)" + F::Where(node));
    goal.min_n = F::Number(node["min_n"], path + ".min_n");
    goal.max_n = F::Number(node["max_n"], path + ".max_n");
  } else if (goal.type == GoalType::kMargins || goal.type == GoalType::kPoles) {
    ParseLoopGoal(node, path, num_links, &goal);
  } else if (goal.type == GoalType::kOvershoot || goal.type == GoalType::kSettlingTime) {
    F::CheckKeys(node, path, {"type", "hard", "link", limit.key});
    if (node["link"]) goal.link = static_cast<int>(F::Integer(node["link"], path + ".link", 1, num_links));
  } else {
    F::CheckKeys(node, path, {"type", "hard", limit.key});
  }
  if (limit.key[0] != '\0' && node[limit.key]) {
    const double v = F::Number(node[limit.key], path + "." + limit.key);
    if (!(v > 0.0))
      throw std::invalid_argument(path + "." + limit.key + ": expected a limit > 0, got " + FormatDouble(v) +
                                  F::Where(node[limit.key]));
    goal.limit = v * limit.to_si;
  }
  goal.hard = node["hard"] ? F::Boolean(node["hard"], path + ".hard") : false;
  goal.Validate(num_links, path);
  return goal;
}

void ParseScales(const YAML::Node& node, ScaleOverrides& s, int n) {
  const std::string p = "tuning.scales";
  F::CheckKeys(node, p, {"position_m", "roll_pitch_deg", "yaw_deg", "joints_deg", "thrust_rate_n_s",
                         "moment_rate_nm_s", "yaw_moment_rate_nm_s", "joint_torque_rate_nm_s"});
  auto positive = [&](const char* key, double scale) -> std::optional<double> {
    if (!node[key]) return std::nullopt;
    const double v = F::Number(node[key], p + "." + key);
    if (!(v > 0.0)) throw std::invalid_argument(p + "." + key + ": expected > 0, got " + FormatDouble(v) + F::Where(node[key]));
    return v * scale;
  };
  auto list = [&](const char* key, double scale) {
    std::vector<double> v;
    if (!node[key]) return v;
    v = node[key].IsSequence() ? F::Numbers(node[key], p + "." + key) : std::vector<double>{F::Number(node[key], p + "." + key)};
    if (v.size() != 1 && static_cast<int>(v.size()) != n)
      throw std::invalid_argument(p + "." + key + ": expected one value or " + std::to_string(n) + F::Where(node[key]));
    for (double& x : v) {
      if (!(x > 0.0)) throw std::invalid_argument(p + "." + key + ": expected values > 0" + F::Where(node[key]));
      x *= scale;
    }
    return v;
  };
  s.position_m = positive("position_m", 1.0);
  s.roll_pitch_rad = positive("roll_pitch_deg", kDeg);
  s.yaw_rad = positive("yaw_deg", kDeg);
  s.joints_rad = list("joints_deg", kDeg);
  s.thrust_rate_n_s = positive("thrust_rate_n_s", 1.0);
  s.moment_rate_nm_s = positive("moment_rate_nm_s", 1.0);
  s.yaw_moment_rate_nm_s = positive("yaw_moment_rate_nm_s", 1.0);
  s.joint_torque_rate_nm_s = list("joint_torque_rate_nm_s", 1.0);
}

Eigen::VectorXd ParseGainBound(const YAML::Node& node, const std::string& path, int num_links, double default_value) {
  const auto names = tuning::PidGains::GainNames(num_links);
  Eigen::VectorXd bound = Eigen::VectorXd::Constant(names.size(), default_value);
  if (node.IsScalar()) return Eigen::VectorXd::Constant(names.size(), F::Number(node, path));
  if (!node.IsMap()) throw std::invalid_argument(path + ": expected a number or a map of gain names" + F::Where(node));
  for (const auto& entry : node) {
    const std::string key = entry.first.as<std::string>();
    const auto it = std::find(names.begin(), names.end(), key);
    if (it == names.end())
      throw std::invalid_argument("unknown key '" + path + "." + key + "'" + F::Where(entry.first) +
                                  "; expected gain names kp_x ... kd_eta" + std::to_string(num_links));
    bound[it - names.begin()] = F::Number(entry.second, path + "." + key);
  }
  return bound;
}

std::vector<std::string> Split(const std::string& text) {
  std::vector<std::string> parts;
  std::stringstream s(text);
  for (std::string part; std::getline(s, part, ',');) {
    part.erase(0, part.find_first_not_of(" \t"));
    part.erase(part.find_last_not_of(" \t") + 1);
    if (!part.empty()) parts.push_back(part);
  }
  return parts;
}

}  // namespace

// The shortest decimal degrees that convert back to exactly `rad`, so that a
// written configuration reads back bit for bit.
std::string ExactDegrees(double rad) {
  const double deg = rad / kDeg;
  for (int precision = 1; precision <= 17; ++precision) {
    char b[40];
    std::snprintf(b, sizeof b, "%.*g", precision, deg);
    if (std::strtod(b, nullptr) * kDeg == rad) return b;
  }
  double up = deg, down = deg;
  for (int step = 0; step < 8; ++step) {
    up = std::nextafter(up, std::numeric_limits<double>::infinity());
    down = std::nextafter(down, -std::numeric_limits<double>::infinity());
    if (up * kDeg == rad) return FormatDouble(up);
    if (down * kDeg == rad) return FormatDouble(down);
  }
  return FormatDouble(deg);
}

PlantOverride ParsePlantOverride(const YAML::Node& node, const std::string& path) {
  F::CheckKeys(node, path, {"name", "payload_kg", "link_mass_kg", "link_length_m", "payload_known"});
  PlantOverride o;
  if (node["name"]) o.name = F::String(node["name"], path + ".name");
  auto value = [&](const char* key, bool positive) -> std::optional<double> {
    if (!node[key]) return std::nullopt;
    const double v = F::Number(node[key], path + "." + key);
    if (positive ? !(v > 0.0) : !(v >= 0.0))
      throw std::invalid_argument(path + "." + key + ": expected " + (positive ? "> 0" : ">= 0") + ", got " +
                                  FormatDouble(v) + F::Where(node[key]));
    return v;
  };
  o.payload_kg = value("payload_kg", false);
  o.link_mass_kg = value("link_mass_kg", true);
  o.link_length_m = value("link_length_m", true);
  if (node["payload_known"]) o.payload_known = F::Boolean(node["payload_known"], path + ".payload_known");
  return o;
}

std::vector<PlantOverride> PayloadPlants(const std::string& list) {
  std::vector<PlantOverride> plants;
  // Every field counts: "0,0.1," has an empty third payload, not two.
  std::vector<std::string> parts;
  for (std::size_t begin = 0;;) {
    const std::size_t comma = list.find(',', begin);
    std::string part = list.substr(begin, comma == std::string::npos ? std::string::npos : comma - begin);
    part.erase(0, part.find_first_not_of(" \t"));
    part.erase(part.find_last_not_of(" \t") + 1);
    parts.push_back(part);
    if (comma == std::string::npos) break;
    begin = comma + 1;
  }
  if (parts.size() > kMaxPlants)
    throw std::invalid_argument("--payloads: " + std::to_string(parts.size()) + " payloads, more than the limit of " +
                                std::to_string(kMaxPlants) + " plants");
  for (const std::string& part : parts) {
    char* end = nullptr;
    const double v = std::strtod(part.c_str(), &end);
    if (part.empty() || end == part.c_str() || *end != '\0' || !std::isfinite(v) || v < 0.0)
      throw std::invalid_argument("--payloads: expected comma-separated payloads >= 0 (kg), got '" + part + "' in '" +
                                  list + "'");
    for (const PlantOverride& earlier : plants)
      if (*earlier.payload_kg == v)
        throw std::invalid_argument("--payloads: " + part + " kg is listed twice in '" + list + "'; list each payload once");
    PlantOverride o;
    o.name = "payload " + part + " kg";
    o.payload_kg = v;
    plants.push_back(o);
  }
  if (plants.empty()) throw std::invalid_argument("--payloads: expected at least one payload (kg)");
  return plants;
}

void ParseTuningSettings(const YAML::Node& node, TuningSettings& t, int num_links) {
  const std::string p = "tuning";
  F::CheckKeys(node, p, {"population", "generations", "crossover_probability", "mutation_probability",
                         "crossover_eta", "mutation_eta", "seed", "objectives", "gain_lower_bound",
                         "gain_upper_bound", "goals", "scales", "plants", "reference_gains",
                         "initial_population", "scenarios", "noise_realisations", "noise_statistic",
                         "noise_seed"});
  if (node["population"]) t.nsga2.population_size = static_cast<int>(F::Integer(node["population"], p + ".population", 4, 100000));
  if (node["generations"]) t.nsga2.generations = static_cast<int>(F::Integer(node["generations"], p + ".generations", 0, 1000000));
  auto bounded = [&](const char* key, double& target, double max) {
    if (!node[key]) return;
    target = F::Number(node[key], p + "." + key);
    if (target < 0.0 || target > max)
      throw std::invalid_argument(p + "." + key + ": expected 0.." + FormatDouble(max) + F::Where(node[key]));
  };
  bounded("crossover_probability", t.nsga2.crossover_probability, 1.0);
  bounded("mutation_probability", t.nsga2.mutation_probability, 1.0);
  bounded("crossover_eta", t.nsga2.crossover_eta, 1000.0);
  bounded("mutation_eta", t.nsga2.mutation_eta, 1000.0);
  if (node["seed"]) t.nsga2.seed = static_cast<std::uint64_t>(F::Integer(node["seed"], p + ".seed", 0, std::numeric_limits<long>::max()));
  if (node["objectives"]) {
    t.objectives = F::String(node["objectives"], p + ".objectives");
    ParseObjectiveList(t.objectives, p + ".objectives");
  }
  if (node["gain_lower_bound"]) t.gain_lower_bounds = ParseGainBound(node["gain_lower_bound"], p + ".gain_lower_bound", num_links, 0.0);
  if (node["gain_upper_bound"]) t.gain_upper_bounds = ParseGainBound(node["gain_upper_bound"], p + ".gain_upper_bound", num_links, 50.0);
  if (const auto goals = node["goals"]) {
    if (!goals.IsSequence() || goals.size() == 0)
      throw std::invalid_argument(p + ".goals: expected a list of goals" + F::Where(goals));
    t.goals.clear();
    for (size_t i = 0; i < goals.size(); ++i) {
      const std::string gp = p + ".goals[" + std::to_string(i) + "]";
      t.goals.push_back(ParseGoal(goals[i], gp, num_links));
      for (size_t j = 0; j + 1 < t.goals.size(); ++j)
        if (t.goals[j].Name() == t.goals.back().Name() && t.goals[j].hard == t.goals.back().hard)
          throw std::invalid_argument(gp + ": goal '" + t.goals.back().Name() + "' is listed twice (also goals[" +
                                      std::to_string(j) + "]); keep one" + F::Where(goals[i]));
    }
    t.goals_given = true;
    if (std::none_of(t.goals.begin(), t.goals.end(), [](const tuning::TuningGoal& g) { return !g.hard; }))
      throw std::invalid_argument(p + ".goals: expected at least one soft goal (hard: false), the objectives");
  }
  if (node["scales"]) ParseScales(node["scales"], t.scales, num_links);
  if (const auto plants = node["plants"]) {
    if (!plants.IsSequence() || plants.size() == 0)
      throw std::invalid_argument(p + ".plants: expected a list of plant overrides" + F::Where(plants));
    if (plants.size() > kMaxPlants)
      throw std::invalid_argument(p + ".plants: " + std::to_string(plants.size()) + " plants, more than the limit of " +
                                  std::to_string(kMaxPlants) + F::Where(plants));
    t.plants.clear();
    for (size_t i = 0; i < plants.size(); ++i) {
      const std::string pp = p + ".plants[" + std::to_string(i) + "]";
      t.plants.push_back(ParsePlantOverride(plants[i], pp));
      for (size_t j = 0; j + 1 < t.plants.size(); ++j)
        if (!t.plants.back().name.empty() && t.plants[j].name == t.plants.back().name)
          throw std::invalid_argument(pp + ".name: '" + t.plants.back().name + "' is also the name of plants[" +
                                      std::to_string(j) + "]; give each plant its own name" + F::Where(plants[i]));
    }
  }
  if (const auto refs = node["reference_gains"]) {
    t.reference_gains = refs.IsSequence() ? std::vector<std::string>{} : Split(F::String(refs, p + ".reference_gains"));
    if (refs.IsSequence())
      for (size_t i = 0; i < refs.size(); ++i) t.reference_gains.push_back(F::String(refs[i], p + ".reference_gains"));
    for (const auto& name : t.reference_gains) {
      if (name == "config") continue;
      const auto names = tuning::PidGains::BuiltInNames();
      if (std::find(names.begin(), names.end(), name) == names.end())
        throw std::invalid_argument(p + ".reference_gains: unknown gain set '" + name + "'; expected config or set1..set6" +
                                    F::Where(refs));
    }
  }
  if (node["initial_population"]) t.initial_population = F::String(node["initial_population"], p + ".initial_population");
  // tuning.scenarios is parsed with the configuration (over its base scenario).
  if (node["noise_realisations"])
    t.noise_realisations = static_cast<int>(
        F::Integer(node["noise_realisations"], p + ".noise_realisations", 1, tuning::kMaxNoiseRealisations));
  if (node["noise_statistic"])
    t.noise_statistic = tuning::ParseNoiseStatistic(F::String(node["noise_statistic"], p + ".noise_statistic"),
                                                    p + ".noise_statistic");
  if (node["noise_seed"])
    t.noise_seed = static_cast<std::uint64_t>(
        F::Integer(node["noise_seed"], p + ".noise_seed", 0, std::numeric_limits<long>::max()));
}

std::vector<tuning::TuningGoal> ParseObjectiveList(const std::string& list, const std::string& field) {
  std::vector<tuning::TuningGoal> goals;
  for (const std::string& name : Split(list)) {
    if (name == "overshoot1") {
      goals.push_back(tuning::SeedGoals(true).back());
      continue;
    }
    tuning::TuningGoal g;
    g.type = tuning::ParseGoalType(name, field);
    if (g.type != GoalType::kTracking && g.type != GoalType::kSmoothness && g.type != GoalType::kG1 &&
        g.type != GoalType::kG2)
      throw std::invalid_argument(field + ": '" + name +
                                  "' is not an objective here; expected tracking, smoothness, g1, g2, overshoot1 "
                                  "(other goals go in tuning.goals)");
    goals.push_back(g);
  }
  if (goals.empty()) throw std::invalid_argument(field + ": expected a comma list such as tracking,smoothness or g1,g2");
  return goals;
}

std::vector<tuning::TuningGoal> ResolveGoals(const TuningSettings& t, const models::AerialManipulatorParameters& plant,
                                             const tuning::PlantOptions& plant_options) {
  if (t.goals_given) return t.goals;
  std::vector<tuning::TuningGoal> goals = ParseObjectiveList(t.objectives, "tuning.objectives");
  const bool seed = std::any_of(goals.begin(), goals.end(), [](const tuning::TuningGoal& g) {
    return g.type == GoalType::kG1 || g.type == GoalType::kG2;
  });
  if (!seed) {
    for (const auto& g : tuning::DefaultGoals(plant, plant_options))
      if (g.hard) goals.push_back(g);
  }
  return goals;
}

tuning::NormalisationScales ResolveScales(const ScaleOverrides& o, const models::AerialManipulatorParameters& plant,
                                          const tuning::PlantOptions& plant_options) {
  tuning::NormalisationScales s = tuning::NormalisationScales::Default(plant, plant_options);
  const int n = plant.num_links();
  if (o.position_m) s.error.head<3>().setConstant(*o.position_m);
  if (o.roll_pitch_rad) s.error.segment<2>(3).setConstant(*o.roll_pitch_rad);
  if (o.yaw_rad) s.error[5] = *o.yaw_rad;
  for (int i = 0; i < n && !o.joints_rad.empty(); ++i) s.error[6 + i] = o.joints_rad[o.joints_rad.size() == 1 ? 0 : i];
  if (o.thrust_rate_n_s) s.rate[0] = *o.thrust_rate_n_s;
  if (o.moment_rate_nm_s) s.rate.segment<2>(1).setConstant(*o.moment_rate_nm_s);
  if (o.yaw_moment_rate_nm_s) s.rate[3] = *o.yaw_moment_rate_nm_s;
  for (int i = 0; i < n && !o.joint_torque_rate_nm_s.empty(); ++i)
    s.rate[4 + i] = o.joint_torque_rate_nm_s[o.joint_torque_rate_nm_s.size() == 1 ? 0 : i];
  return s;
}

YAML::Node GoalYaml(const tuning::TuningGoal& g) {
  YAML::Node node;
  node["type"] = tuning::ToString(g.type);
  node["hard"] = g.hard;
  if (g.type == GoalType::kRotorForces) {
    node["min_n"] = Number(g.min_n);
    node["max_n"] = Number(g.max_n);
    return node;
  }
  if (g.type == GoalType::kMargins) {
    if (g.gain_margin_db > 0.0) node["gain_db"] = Number(g.gain_margin_db);
    if (g.phase_margin_rad > 0.0) node["phase_deg"] = ExactDegrees(g.phase_margin_rad);
    for (const std::string& l : g.loops) node["loops"].push_back(l);
    return node;
  }
  if (g.type == GoalType::kPoles) {
    if (g.max_spectral_radius > 0.0) node["max_spectral_radius"] = Number(g.max_spectral_radius);
    if (g.min_damping > 0.0) node["min_damping"] = Number(g.min_damping);
    return node;
  }
  if (g.link > 0) node["link"] = g.link;
  const LimitKey key = LimitKeyOf(g.type);
  node[key.key] = key.to_si == 1.0 ? Number(g.limit) : YAML::Node(ExactDegrees(g.limit));
  return node;
}

YAML::Node ScalesYaml(const tuning::NormalisationScales& s) {
  YAML::Node node;
  const int n = static_cast<int>(s.error.size()) - 6;
  node["position_m"] = Number(s.error[0]);
  node["roll_pitch_deg"] = ExactDegrees(s.error[3]);
  node["yaw_deg"] = ExactDegrees(s.error[5]);
  for (int i = 0; i < n; ++i) node["joints_deg"].push_back(ExactDegrees(s.error[6 + i]));
  node["thrust_rate_n_s"] = Number(s.rate[0]);
  node["moment_rate_nm_s"] = Number(s.rate[1]);
  node["yaw_moment_rate_nm_s"] = Number(s.rate[3]);
  for (int i = 0; i < n; ++i) node["joint_torque_rate_nm_s"].push_back(Number(s.rate[4 + i]));
  return node;
}

YAML::Node PlantOverrideYaml(const PlantOverride& o) {
  YAML::Node node;
  if (!o.name.empty()) node["name"] = o.name;
  if (o.payload_kg) node["payload_kg"] = Number(*o.payload_kg);
  if (o.link_mass_kg) node["link_mass_kg"] = Number(*o.link_mass_kg);
  if (o.link_length_m) node["link_length_m"] = Number(*o.link_length_m);
  node["payload_known"] = o.payload_known;
  return node;
}

}  // namespace sera::toolbox
