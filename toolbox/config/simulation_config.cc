#include "sera/toolbox/config/simulation_config.h"

#include "sera/models/angles.h"
#include "sera/toolbox/config/default_config.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include <yaml-cpp/yaml.h>

#include "sera/solvers/random_stream.h"
#include "sera/toolbox/io/atomic_file.h"
#include "sera/toolbox/io/csv_table.h"
#include "sera/toolbox/io/yaml_fields.h"

namespace sera::toolbox {
namespace {
using models::kDeg;

using F = YamlFields;

Eigen::Vector3d Vector3(const YAML::Node& node, const std::string& path) {
  const auto v = F::Numbers(node, path, 3);
  return {v[0], v[1], v[2]};
}

// A link without inertia_diag_kgm2 is a solid rod of radius kRodRadiusM about
// its centre, from its own length and mass (never another link's inertia):
// I_x = m r^2 / 2, I_y = I_z = m (3 r^2 + L^2) / 12.
constexpr double kRodRadiusM = 0.01;

void ParseLink(const YAML::Node& node, const std::string& path, models::ArmLink& link) {
  F::CheckKeys(node, path, {"length_m", "mass_kg", "inertia_diag_kgm2"});
  if (node["length_m"]) link.length_m = F::Number(node["length_m"], path + ".length_m");
  if (node["mass_kg"]) link.mass_kg = F::Number(node["mass_kg"], path + ".mass_kg");
  if (node["inertia_diag_kgm2"]) {
    link.inertia_diag_kgm2 = Vector3(node["inertia_diag_kgm2"], path + ".inertia_diag_kgm2");
  } else {
    const double m = link.mass_kg, r = kRodRadiusM, l = link.length_m;
    const double across = m * (3.0 * r * r + l * l) / 12.0;
    link.inertia_diag_kgm2 = {0.5 * m * r * r, across, across};
  }
}

// The physical model: shared by `plant` and `controller.nominal_model`.
void ParseModel(const YAML::Node& node, const std::string& path,
                models::AerialManipulatorParameters& p, bool allow_plant_only_keys) {
  if (allow_plant_only_keys) {
    F::CheckKeys(node, path, {"body", "links", "payload_kg", "gravity_mps2", "rotor_force_limits",
                              "actuator_lag"});
  } else {
    F::CheckKeys(node, path, {"body", "links", "payload_kg", "gravity_mps2"});
  }
  if (const auto body = node["body"]) {
    const std::string b = path + ".body";
    F::CheckKeys(body, b, {"mass_kg", "inertia_diag_kgm2", "rotor_arm_length_m", "thrust_factor",
                           "drag_factor"});
    if (body["mass_kg"]) p.body_mass_kg = F::Number(body["mass_kg"], b + ".mass_kg");
    if (body["inertia_diag_kgm2"])
      p.body_inertia_diag_kgm2 = Vector3(body["inertia_diag_kgm2"], b + ".inertia_diag_kgm2");
    if (body["rotor_arm_length_m"])
      p.rotor_arm_length_m = F::Number(body["rotor_arm_length_m"], b + ".rotor_arm_length_m");
    if (body["thrust_factor"]) p.thrust_factor = F::Number(body["thrust_factor"], b + ".thrust_factor");
    if (body["drag_factor"]) p.drag_factor = F::Number(body["drag_factor"], b + ".drag_factor");
  }
  if (const auto links = node["links"]) {
    const std::string l = path + ".links";
    if (!links.IsSequence() || links.size() < 1 || links.size() > models::kMaxLinks)
      throw std::invalid_argument(l + ": expected a list of 1 to 6 links" + F::Where(links));
    std::vector<models::ArmLink> parsed(links.size());
    for (size_t i = 0; i < links.size(); ++i) ParseLink(links[i], l + "[" + std::to_string(i) + "]", parsed[i]);
    p.links = parsed;
  }
  if (node["payload_kg"]) p.payload_kg = F::Number(node["payload_kg"], path + ".payload_kg");
  if (node["gravity_mps2"]) p.gravity_mps2 = F::Number(node["gravity_mps2"], path + ".gravity_mps2");
}

void ParsePlantOptions(const YAML::Node& node, tuning::PlantOptions& o) {
  if (const auto r = node["rotor_force_limits"]) {
    const std::string path = "plant.rotor_force_limits";
    F::CheckKeys(r, path, {"enabled", "min_n", "max_n"});
    if (r["enabled"]) o.rotor_limits.enabled = F::Boolean(r["enabled"], path + ".enabled");
    if (r["min_n"]) o.rotor_limits.min_n = F::Number(r["min_n"], path + ".min_n");
    if (r["max_n"]) {
      if (r["max_n"].IsNull()) o.rotor_limits.max_n.reset();  // null: the total weight
      else o.rotor_limits.max_n = F::Number(r["max_n"], path + ".max_n");
    }
  }
  if (const auto lag = node["actuator_lag"]) {
    const std::string path = "plant.actuator_lag";
    F::CheckKeys(lag, path, {"rotor_time_constant_s", "joint_time_constant_s"});
    if (lag["rotor_time_constant_s"])
      o.actuator_lag.rotor_time_constant_s =
          F::Number(lag["rotor_time_constant_s"], path + ".rotor_time_constant_s");
    if (lag["joint_time_constant_s"])
      o.actuator_lag.joint_time_constant_s =
          F::Number(lag["joint_time_constant_s"], path + ".joint_time_constant_s");
  }
}

tuning::PidGains ParseGains(const YAML::Node& node, int num_links) {
  if (node.IsScalar()) {
    try {
      return tuning::PidGains::Named(node.as<std::string>(), num_links);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("controller." + std::string(e.what()) + F::Where(node));  // "gains: unknown ..."
    }
  }
  const auto names = tuning::PidGains::GainNames(num_links);
  if (!node.IsMap())
    throw std::invalid_argument("controller.gains: expected a set name or a map of gains" + F::Where(node));
  for (const auto& entry : node) {
    const std::string key = entry.first.as<std::string>();
    if (std::find(names.begin(), names.end(), key) == names.end())
      throw std::invalid_argument("unknown key 'controller.gains." + key + "'" + F::Where(entry.first) +
                                  "; expected the gain names kp_x, ki_x, kd_x, ..., kd_eta" +
                                  std::to_string(num_links));
  }
  Eigen::VectorXd v(names.size());
  for (size_t i = 0; i < names.size(); ++i) {
    if (!node[names[i]])
      throw std::invalid_argument("controller.gains." + names[i] + ": missing (every gain must be given)" +
                                  F::Where(node));
    v[i] = F::Number(node[names[i]], "controller.gains." + names[i]);
  }
  return tuning::PidGains::FromVector(v);
}

tuning::Sinusoid ParseSinusoid(const YAML::Node& node, const std::string& path, bool angle,
                               tuning::Sinusoid s) {
  const char* offset_key = angle ? "offset_deg" : "offset_m";
  const char* amplitude_key = angle ? "amplitude_deg" : "amplitude_m";
  F::CheckKeys(node, path, {offset_key, amplitude_key, "frequency_rad_s", "phase_deg"});
  const double scale = angle ? kDeg : 1.0;
  if (node[offset_key]) s.offset = scale * F::Number(node[offset_key], path + "." + offset_key);
  if (node[amplitude_key]) s.amplitude = scale * F::Number(node[amplitude_key], path + "." + amplitude_key);
  if (node["frequency_rad_s"]) s.frequency_rad_s = F::Number(node["frequency_rad_s"], path + ".frequency_rad_s");
  if (node["phase_deg"]) s.phase_rad = kDeg * F::Number(node["phase_deg"], path + ".phase_deg");
  return s;
}

// scenario.disturbance: a force (world, N) and torque (body, N m) on the body.
void ParseDisturbance(const YAML::Node& node, const std::string& path, tuning::Disturbance& d) {
  F::CheckKeys(node, path, {"type", "force_n", "torque_nm", "start_s", "end_s", "frequency_rad_s", "phase_deg",
                            "gust_force_std_n", "gust_torque_std_nm", "gust_time_constant_s"});
  if (!node["type"]) throw std::invalid_argument(path + ".type: missing; expected none, step, sinusoid or gust" + F::Where(node));
  d.type = tuning::ParseDisturbanceType(F::String(node["type"], path + ".type"), path + ".type");
  if (node["force_n"]) d.force_n = Vector3(node["force_n"], path + ".force_n");
  if (node["torque_nm"]) d.torque_nm = Vector3(node["torque_nm"], path + ".torque_nm");
  if (node["start_s"]) d.start_s = F::Number(node["start_s"], path + ".start_s");
  if (node["end_s"]) {
    if (node["end_s"].IsNull()) d.end_s = std::numeric_limits<double>::infinity();  // null: to the end
    else d.end_s = F::Number(node["end_s"], path + ".end_s");
  }
  if (node["frequency_rad_s"]) d.frequency_rad_s = F::Number(node["frequency_rad_s"], path + ".frequency_rad_s");
  if (node["phase_deg"]) d.phase_rad = kDeg * F::Number(node["phase_deg"], path + ".phase_deg");
  if (node["gust_force_std_n"]) d.gust_force_std_n = Vector3(node["gust_force_std_n"], path + ".gust_force_std_n");
  if (node["gust_torque_std_nm"])
    d.gust_torque_std_nm = Vector3(node["gust_torque_std_nm"], path + ".gust_torque_std_nm");
  if (node["gust_time_constant_s"])
    d.gust_time_constant_s = F::Number(node["gust_time_constant_s"], path + ".gust_time_constant_s");
  d.Validate(path);
}

// scenario.sensor_noise: standard deviations, angles in degrees.
void ParseSensorNoise(const YAML::Node& node, const std::string& path, tuning::SensorNoise& noise) {
  F::CheckKeys(node, path, {"position_m", "attitude_deg", "joints_deg", "velocity_mps", "attitude_rate_deg_s",
                            "joint_rates_deg_s"});
  auto set = [&](const char* key, double scale, double& field) {
    if (node[key]) field = scale * F::Number(node[key], path + "." + key);
  };
  set("position_m", 1.0, noise.position_m);
  set("attitude_deg", kDeg, noise.attitude_rad);
  set("joints_deg", kDeg, noise.joints_rad);
  set("velocity_mps", 1.0, noise.velocity_mps);
  set("attitude_rate_deg_s", kDeg, noise.attitude_rate_rad_s);
  set("joint_rates_deg_s", kDeg, noise.joint_rates_rad_s);
  noise.Validate(path);
}

void ParseScenario(const YAML::Node& node, tuning::Scenario& s, int n, const std::string& path = "scenario") {
  F::CheckKeys(node, path, {"name", "duration_s", "sample_time_s", "initial", "reference", "disturbance",
                            "sensor_noise", "payload_events"});
  if (node["name"]) {
    s.name = F::String(node["name"], path + ".name");
    if (s.name.empty() || s.name.size() > 64 || s.name.find_first_of(",\n\r\"") != std::string::npos)
      throw std::invalid_argument(path + ".name: expected 1 to 64 characters without commas, quotes or line breaks" +
                                  F::Where(node["name"]));
  }
  if (node["duration_s"]) s.duration_s = F::Number(node["duration_s"], path + ".duration_s");
  if (node["sample_time_s"]) s.sample_time_s = F::Number(node["sample_time_s"], path + ".sample_time_s");
  if (node["disturbance"]) ParseDisturbance(node["disturbance"], path + ".disturbance", s.disturbance);
  if (node["sensor_noise"]) ParseSensorNoise(node["sensor_noise"], path + ".sensor_noise", s.sensor_noise);
  if (const auto events = node["payload_events"]) {
    const std::string ep = path + ".payload_events";
    if (!events.IsSequence() || events.size() > 100)
      throw std::invalid_argument(ep + ": expected a list of at most 100 {time_s, payload_kg}" + F::Where(events));
    s.payload_events.clear();
    for (size_t i = 0; i < events.size(); ++i) {
      const std::string e = ep + "[" + std::to_string(i) + "]";
      F::CheckKeys(events[i], e, {"time_s", "payload_kg"});
      if (!events[i]["time_s"] || !events[i]["payload_kg"])
        throw std::invalid_argument(e + ": expected time_s and payload_kg" + F::Where(events[i]));
      s.payload_events.push_back({F::Number(events[i]["time_s"], e + ".time_s"),
                                  F::Number(events[i]["payload_kg"], e + ".payload_kg")});
    }
  }
  if (const auto init = node["initial"]) {
    const std::string p = path + ".initial";
    F::CheckKeys(init, p, {"position_m", "attitude_deg", "joints_deg", "velocity_mps",
                           "attitude_rate_deg_s", "joint_rates_deg_s"});
    auto set = [&](const char* key, int offset, int size, double scale, Eigen::VectorXd& target) {
      if (!init[key]) return;
      const auto v = F::Numbers(init[key], p + "." + key, size);
      for (int i = 0; i < size; ++i) target[offset + i] = scale * v[i];
    };
    set("position_m", 0, 3, 1.0, s.initial_q);
    set("attitude_deg", 3, 3, kDeg, s.initial_q);
    set("joints_deg", 6, n, kDeg, s.initial_q);
    set("velocity_mps", 0, 3, 1.0, s.initial_qd);
    set("attitude_rate_deg_s", 3, 3, kDeg, s.initial_qd);
    set("joint_rates_deg_s", 6, n, kDeg, s.initial_qd);
  }
  if (const auto ref = node["reference"]) {
    const std::string p = path + ".reference";
    F::CheckKeys(ref, p, {"x", "y", "z", "yaw", "joints_deg", "approach_s"});
    if (ref["approach_s"]) s.approach_s = F::Number(ref["approach_s"], p + ".approach_s");
    const char* axes[] = {"x", "y", "z"};
    for (int a = 0; a < 3; ++a) {
      if (ref[axes[a]])
        s.position_reference[a] = ParseSinusoid(ref[axes[a]], p + "." + axes[a], false, s.position_reference[a]);
    }
    if (ref["yaw"]) s.yaw_reference = ParseSinusoid(ref["yaw"], p + ".yaw", true, s.yaw_reference);
    if (ref["joints_deg"]) {
      const auto v = F::Numbers(ref["joints_deg"], p + ".joints_deg", n);
      for (int i = 0; i < n; ++i) s.joint_reference_rad[i] = kDeg * v[i];
    }
  }
}

void ParseSimulation(const YAML::Node& node, tuning::SimulationOptions& o) {
  const std::string p = "simulation";
  F::CheckKeys(node, p, {"integrator", "rk4_steps_per_sample", "cvode_relative_tolerance",
                         "cvode_absolute_tolerance", "embedded_relative_tolerance", "embedded_absolute_tolerance",
                         "arkode_relative_tolerance", "arkode_absolute_tolerance", "divergence",
                         "settling_fraction", "settling_min_band_deg", "tracking_threshold_m", "lanes"});
  if (node["integrator"]) o.integrator = tuning::ParseIntegratorKind(F::String(node["integrator"], p + ".integrator"));
  if (node["rk4_steps_per_sample"])
    o.rk4.steps_per_interval = static_cast<int>(F::Integer(node["rk4_steps_per_sample"], p + ".rk4_steps_per_sample", 1, 100000));
  if (node["lanes"]) o.lanes = static_cast<int>(F::Integer(node["lanes"], p + ".lanes", 0, 64));
  if (node["cvode_relative_tolerance"])
    o.cvode.relative_tolerance = F::Number(node["cvode_relative_tolerance"], p + ".cvode_relative_tolerance");
  if (node["cvode_absolute_tolerance"])
    o.cvode.absolute_tolerance = F::Number(node["cvode_absolute_tolerance"], p + ".cvode_absolute_tolerance");
  // The adaptive integrators' error control (dp54, bs32; arkode-*): a
  // tolerance outside (0, 0.1] is no error control at all.
  auto tolerance = [&](const char* key, double& field) {
    if (!node[key]) return;
    const double v = F::Number(node[key], p + "." + key);
    if (!(v > 0.0 && v <= 0.1))
      throw std::invalid_argument(p + "." + key + ": expected a tolerance in (0, 0.1], got " + node[key].as<std::string>() +
                                  F::Where(node[key]));
    field = v;
  };
  tolerance("embedded_relative_tolerance", o.embedded_rk.relative_tolerance);
  tolerance("embedded_absolute_tolerance", o.embedded_rk.absolute_tolerance);
  tolerance("arkode_relative_tolerance", o.arkode.relative_tolerance);
  tolerance("arkode_absolute_tolerance", o.arkode.absolute_tolerance);
  if (const auto d = node["divergence"]) {
    const std::string dp = p + ".divergence";
    F::CheckKeys(d, dp, {"max_tilt_deg", "max_position_m", "max_speed_mps", "max_angular_rate_deg_s"});
    if (d["max_tilt_deg"]) o.divergence.max_tilt_rad = kDeg * F::Number(d["max_tilt_deg"], dp + ".max_tilt_deg");
    if (d["max_position_m"]) o.divergence.max_position_m = F::Number(d["max_position_m"], dp + ".max_position_m");
    if (d["max_speed_mps"]) o.divergence.max_speed_mps = F::Number(d["max_speed_mps"], dp + ".max_speed_mps");
    if (d["max_angular_rate_deg_s"])
      o.divergence.max_angular_rate_rad_s = kDeg * F::Number(d["max_angular_rate_deg_s"], dp + ".max_angular_rate_deg_s");
  }
  if (node["settling_fraction"]) o.metrics.settling_fraction = F::Number(node["settling_fraction"], p + ".settling_fraction");
  if (node["settling_min_band_deg"])
    o.metrics.settling_min_band_deg = F::Number(node["settling_min_band_deg"], p + ".settling_min_band_deg");
  if (node["tracking_threshold_m"])
    o.metrics.tracking_threshold_m = F::Number(node["tracking_threshold_m"], p + ".tracking_threshold_m");
}

// Resizes the scenario's arm parts when the arm has another number of links
// (the approach is kept).
void FitScenarioToArm(tuning::Scenario& s, int n) {
  if (s.num_links() == n) return;
  const double approach_s = s.approach_s;
  s = tuning::Scenario::Seed(n);
  s.approach_s = approach_s;
}

// The base's gains for an arm of n links: the same body loops, and every
// joint loop like the base's first joint.
tuning::PidGains FitGainsToArm(const tuning::PidGains& base, int n) {
  if (base.num_links() == n) return base;
  const Eigen::VectorXd b = base.ToVector();
  Eigen::VectorXd v(3 * (6 + n));
  v.head(18) = b.head(18);
  for (int i = 0; i < n; ++i) v.segment<3>(18 + 3 * i) = b.segment<3>(18);
  return tuning::PidGains::FromVector(v);
}

// The controller allocates to the rotors the plant has: their band when the
// plant's limits are on (f_max by default the total weight, as the plant's).
void ResolveRotorBand(SimulationConfig& c) {
  const auto& limits = c.plant_options.rotor_limits;
  c.controller_options.rotor_band.reset();
  if (!limits.enabled) return;
  c.controller_options.rotor_band = tuning::AirframeRotorBand(c.plant, c.plant_options);
}

SimulationConfig ParseOver(const std::string& text, const std::string& source, SimulationConfig c);

// A list of scenario blocks (`p` names it), each over the base scenario, named.
std::vector<tuning::Scenario> ParseScenarioBlocks(const YAML::Node& list, const tuning::Scenario& base, int n,
                                                  const std::string& p) {
  if (!list.IsSequence() || list.size() == 0)
    throw std::invalid_argument(p + ": expected a list of scenario blocks, each with a name" + F::Where(list));
  if (list.size() > kMaxScenarios)
    throw std::invalid_argument(p + ": " + std::to_string(list.size()) + " scenarios, more than the limit of " +
                                std::to_string(kMaxScenarios) + F::Where(list));
  std::vector<tuning::Scenario> scenarios;
  for (size_t i = 0; i < list.size(); ++i) {
    const std::string path = p + "[" + std::to_string(i) + "]";
    if (!list[i].IsMap()) throw std::invalid_argument(path + ": expected a scenario block" + F::Where(list[i]));
    if (!list[i]["name"]) throw std::invalid_argument(path + ".name: missing; every scenario needs a name" + F::Where(list[i]));
    tuning::Scenario s = base;  // the block applies over the base, perturbations included
    ParseScenario(list[i], s, n, path);
    const bool approach_given = list[i]["reference"] && list[i]["reference"]["approach_s"];
    if (!approach_given && std::isfinite(s.duration_s) && s.duration_s > 0.0)
      s.approach_s = std::min(base.approach_s, s.duration_s);
    for (size_t j = 0; j < scenarios.size(); ++j)
      if (scenarios[j].name == s.name)
        throw std::invalid_argument(path + ".name: '" + s.name + "' is also the name of scenarios[" + std::to_string(j) +
                                    "]; give each scenario its own name" + F::Where(list[i]["name"]));
    scenarios.push_back(s);
  }
  return scenarios;
}

// tuning.scenarios: each entry a scenario block over the base scenario, named.
void ParseScenarioList(const YAML::Node& list, SimulationConfig& c, int n) {
  c.tuning.scenarios = ParseScenarioBlocks(list, c.scenario, n, "tuning.scenarios");
}

}  // namespace

SimulationConfig SeedCaseConfig() {
  SimulationConfig c;
  c.source = "seed case (Table 5.1, built in)";
  return c;
}

SimulationConfig DefaultSimulationConfig() {
  static const SimulationConfig embedded = [] {
    SimulationConfig c = ParseOver(DefaultConfigYaml(), "embedded default", SeedCaseConfig());
    ValidateSimulationConfig(c);
    return c;
  }();
  return embedded;
}

SimulationConfig ParseSimulationConfig(const std::string& text, const std::string& source) {
  return ParseOver(text, source, DefaultSimulationConfig());
}

namespace {

SimulationConfig ParseOver(const std::string& text, const std::string& source, SimulationConfig c) {
  c.source = source;
  const YAML::Node root = F::LoadDocument(text, source);  // one document, no duplicate keys
  if (root.IsNull()) return c;
  try {
    F::CheckKeys(root, "", {"plant", "controller", "scenario", "simulation", "tuning", "mpc", "strict"});
    if (root["strict"]) c.strict = F::Boolean(root["strict"], "strict");
    if (const auto plant = root["plant"]) {
      ParseModel(plant, "plant", c.plant, true);
      ParsePlantOptions(plant, c.plant_options);
    }
    const int n = c.plant.num_links();
    c.nominal_model = c.plant;
    c.gains = FitGainsToArm(c.gains, n);
    FitScenarioToArm(c.scenario, n);
    if (const auto ctl = root["controller"]) {
      const std::string p = "controller";
      F::CheckKeys(ctl, p, {"type", "gains", "nominal_model", "integral_limit",
                            "reference_acceleration_feedforward", "tilt_limit_deg", "allocation"});
      if (ctl["allocation"])
        c.controller_options.allocation =
            models::ParseAllocationMode(F::String(ctl["allocation"], p + ".allocation"), p + ".allocation");
      if (ctl["type"]) {
        const std::string type = F::String(ctl["type"], p + ".type");
        if (type == "cascaded_pid") c.controller = ControllerType::kCascadedPid;
        else if (type == "none") c.controller = ControllerType::kNone;
        else throw std::invalid_argument("controller.type: expected cascaded_pid or none, got '" + type + "'" + F::Where(ctl["type"]));
      }
      if (ctl["gains"]) {
        c.gains = ParseGains(ctl["gains"], n);
        c.gains_name = ctl["gains"].IsScalar() ? ctl["gains"].as<std::string>() : "config";
      }
      if (ctl["nominal_model"]) {
        ParseModel(ctl["nominal_model"], "controller.nominal_model", c.nominal_model, false);
        if (c.nominal_model.num_links() != n)
          throw std::invalid_argument("controller.nominal_model.links: expected " + std::to_string(n) + " links like the plant");
      }
      if (ctl["integral_limit"]) c.controller_options.integral_limit = F::Number(ctl["integral_limit"], p + ".integral_limit");
      if (ctl["reference_acceleration_feedforward"])
        c.controller_options.reference_acceleration_feedforward =
            F::Boolean(ctl["reference_acceleration_feedforward"], p + ".reference_acceleration_feedforward");
      if (ctl["tilt_limit_deg"]) {
        if (ctl["tilt_limit_deg"].IsNull()) c.controller_options.tilt_limit_rad.reset();  // null: no limit
        else c.controller_options.tilt_limit_rad = kDeg * F::Number(ctl["tilt_limit_deg"], p + ".tilt_limit_deg");
      }
    }
    const double inherited_approach_s = c.scenario.approach_s;
    if (root["scenario"]) ParseScenario(root["scenario"], c.scenario, n);
    // An approach the file does not set is the base's, shortened to a
    // shorter flight (an explicit approach_s beyond the flight is an error).
    const bool approach_given = root["scenario"] && root["scenario"]["reference"] &&
                                root["scenario"]["reference"]["approach_s"];
    if (!approach_given && std::isfinite(c.scenario.duration_s) && c.scenario.duration_s > 0.0)
      c.scenario.approach_s = std::min(inherited_approach_s, c.scenario.duration_s);
    if (root["simulation"]) ParseSimulation(root["simulation"], c.simulation);
    if (root["tuning"]) ParseTuningSettings(root["tuning"], c.tuning, n);
    if (root["tuning"] && root["tuning"]["scenarios"]) ParseScenarioList(root["tuning"]["scenarios"], c, n);
    if (root["mpc"]) ParseMpcSettings(root["mpc"], c.mpc);
    ResolveRotorBand(c);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(source + ": " + e.what());
  } catch (const YAML::Exception& e) {
    throw std::invalid_argument(source + ": " + e.what());
  }
  return c;
}

}  // namespace

SimulationConfig LoadSimulationConfig(const std::string& path) {
  return ParseSimulationConfig(ReadInputFile(path, "--config", F::kMaxBytes), path);
}

std::vector<tuning::Scenario> LoadScenarioFile(const std::string& path, const SimulationConfig& config) {
  const std::string text = ReadInputFile(path, "--scenarios", F::kMaxBytes);
  try {
    const YAML::Node root = F::LoadDocument(text, path);
    // A configuration (maneuvers.yaml) lends its tuning.scenarios.
    const bool from_config = root.IsMap() && !root["scenarios"] && root["tuning"] && root["tuning"].IsMap() &&
                             root["tuning"]["scenarios"];
    if (!from_config && (root.IsNull() || !root.IsMap() || !root["scenarios"]))
      throw std::invalid_argument("scenarios: missing; expected a list of scenario blocks, each with a name "
                                  "(or a configuration with tuning.scenarios)");
    if (!from_config) F::CheckKeys(root, "", {"scenarios"});
    const std::string prefix = from_config ? "tuning.scenarios" : "scenarios";
    std::vector<tuning::Scenario> scenarios = ParseScenarioBlocks(
        from_config ? root["tuning"]["scenarios"] : root["scenarios"], config.scenario, config.plant.num_links(), prefix);
    for (size_t i = 0; i < scenarios.size(); ++i) {
      const std::string at = prefix + "[" + std::to_string(i) + "]";
      scenarios[i].Validate(config.plant.num_links(), at);
      if (scenarios[i].sample_time_s != config.scenario.sample_time_s)
        throw std::invalid_argument(at + ".sample_time_s: expected the run's " + FormatDouble(config.scenario.sample_time_s) +
                                    " s, got " + FormatDouble(scenarios[i].sample_time_s));
    }
    return scenarios;
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(path + ": " + e.what());
  } catch (const YAML::Exception& e) {
    throw std::invalid_argument(path + ": " + e.what());
  }
}

SimulationConfig LoadResolvedConfig(const std::string& path) {
  return ParseOver(ReadInputFile(path, "--run", F::kMaxBytes), path, SeedCaseConfig());
}

void ApplyArmOverrides(SimulationConfig& c, std::optional<double> length, std::optional<double> mass,
                       std::optional<double> payload) {
  for (auto* model : {&c.plant, &c.nominal_model}) {
    for (auto& link : model->links) {
      if (length) link.length_m = *length;
      if (mass) link.mass_kg = *mass;
    }
  }
  if (payload) c.plant.payload_kg += *payload;
}

std::vector<std::string> ValidateSimulationConfig(const SimulationConfig& c) {
  try {
    c.plant.Validate();
    c.nominal_model.Validate();
    c.plant_options.Validate();
    // Rotors that cannot lift the vehicle make every flight a fall.
    const auto& limits = c.plant_options.rotor_limits;
    const double weight = c.plant.total_mass_kg() * c.plant.gravity_mps2;
    if (limits.enabled && limits.max_n && 4.0 * *limits.max_n <= weight)
      throw std::invalid_argument("plant.rotor_force_limits.max_n: 4 x " + FormatDouble(*limits.max_n) + " N cannot lift the " +
                                  FormatDouble(weight) + " N the vehicle weighs (" + FormatDouble(c.plant.total_mass_kg()) +
                                  " kg with arm and payload); expected max_n > " + FormatDouble(weight / 4.0) + " N");
    c.scenario.Validate(c.plant.num_links());
    for (size_t i = 0; i < c.tuning.scenarios.size(); ++i) {
      const tuning::Scenario& s = c.tuning.scenarios[i];
      const std::string path = "tuning.scenarios[" + std::to_string(i) + "]";
      s.Validate(c.plant.num_links(), path);
      // The goals are scored at one sample time (settling, rates).
      if (s.sample_time_s != c.scenario.sample_time_s)
        throw std::invalid_argument(path + ".sample_time_s: expected the base scenario's " +
                                    FormatDouble(c.scenario.sample_time_s) + " s (every maneuver is scored at one "
                                    "sample time), got " + FormatDouble(s.sample_time_s));
    }
    const std::size_t cases = std::max<std::size_t>(1, c.tuning.plants.size()) *
                              std::max<std::size_t>(1, c.tuning.scenarios.size()) *
                              static_cast<std::size_t>(c.tuning.noise_realisations);
    if (cases > kMaxFlightCases)
      throw std::invalid_argument("tuning: plants x scenarios x noise_realisations = " + std::to_string(cases) +
                                  " flights per candidate, more than the limit of " + std::to_string(kMaxFlightCases) +
                                  "; use fewer plants, scenarios or realisations");
    std::string why;
    if (!c.simulation.IsValid(&why)) throw std::invalid_argument(why);
    if (!c.controller_options.IsValid(&why)) throw std::invalid_argument(why);
    c.gains.Validate();
    for (size_t i = 0; i < c.tuning.goals.size(); ++i) {
      const tuning::TuningGoal& g = c.tuning.goals[i];
      if (g.type == tuning::GoalType::kMaxTilt && g.limit >= c.simulation.divergence.max_tilt_rad)
        throw std::invalid_argument("tuning.goals[" + std::to_string(i) + "].max_deg: " + FormatDouble(g.limit / kDeg) +
                                    " is not below the divergence limit simulation.divergence.max_tilt_deg = " +
                                    FormatDouble(c.simulation.divergence.max_tilt_rad / kDeg) +
                                    " (a flight that tilts so far ends as diverged); choose a smaller limit");
    }
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(c.source + ": " + e.what());
  }
  auto warnings = c.plant.InertiaWarnings();
  if (c.strict && !warnings.empty())
    throw std::invalid_argument(c.source + ": " + warnings.front() + " (refused under --strict)");
  return warnings;
}

void PrintInertiaWarning(const std::vector<std::string>& warnings, std::ostream& out) {
  if (warnings.empty()) return;
  out << "sera: warning: ";
  for (size_t i = 0; i < warnings.size(); ++i) out << (i ? "; " : "") << warnings[i];
  out << " (the seed's Table 5.1 link inertia does; use --strict to refuse)\n";
}

SimulationConfig ApplyPlantOverride(const SimulationConfig& config, const PlantOverride& o) {
  SimulationConfig c = config;
  for (auto* model : {&c.plant, &c.nominal_model}) {
    for (auto& link : model->links) {
      if (o.link_length_m) link.length_m = *o.link_length_m;
      if (o.link_mass_kg) link.mass_kg = *o.link_mass_kg;
    }
  }
  if (o.payload_kg) c.plant.payload_kg = *o.payload_kg;
  if (o.payload_known) c.nominal_model.payload_kg = c.plant.payload_kg;
  return c;
}

std::uint64_t FlightSeed(std::uint64_t noise_seed, int scenario, int realisation) {
  return solvers::StreamSeed(solvers::StreamSeed(noise_seed, static_cast<std::uint64_t>(scenario)),
                             static_cast<std::uint64_t>(realisation));
}

std::vector<tuning::Scenario> FlightScenarios(const SimulationConfig& config) {
  if (config.tuning.scenarios.empty()) return {config.scenario};
  return config.tuning.scenarios;
}

std::vector<tuning::PlantCase> MakePlantCases(const SimulationConfig& config) {
  // Plant i, scenario s, realisation r is case (i S + s) N + r: each
  // (plant, scenario)'s N realisations side by side, as PidTuningProblem
  // reduces them.
  std::vector<SimulationConfig> plants;
  std::vector<std::string> plant_names;
  if (config.tuning.plants.empty()) {
    plants.push_back(config);
    plant_names.push_back("nominal");
  }
  for (size_t i = 0; i < config.tuning.plants.size(); ++i) {
    const PlantOverride& o = config.tuning.plants[i];
    SimulationConfig c = ApplyPlantOverride(config, o);
    try {
      c.plant.Validate();
      c.nominal_model.Validate();
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("tuning.plants[" + std::to_string(i) + "]: " + e.what());
    }
    plants.push_back(std::move(c));
    plant_names.push_back(o.name.empty() ? "plant " + std::to_string(i) : o.name);
  }
  const std::vector<tuning::Scenario> scenarios = FlightScenarios(config);
  const bool named_scenarios = !config.tuning.scenarios.empty();
  const int realisations = config.tuning.noise_realisations;
  std::vector<tuning::PlantCase> cases;
  for (size_t i = 0; i < plants.size(); ++i) {
    for (size_t s = 0; s < scenarios.size(); ++s) {
      // One simulator per (plant, scenario); its realisations are copies
      // that differ in the seed only and share the reference table.
      tuning::ClosedLoopSimulator base(plants[i].plant, plants[i].plant_options, scenarios[s], plants[i].simulation);
      for (int r = 0; r < realisations; ++r) {
        std::string name = plant_names[i];
        if (named_scenarios) name += " on " + scenarios[s].name;
        if (realisations > 1) name += ", realisation " + std::to_string(r);
        cases.push_back({name, base.WithSeed(FlightSeed(config.tuning.noise_seed, static_cast<int>(s), r)),
                         plants[i].nominal_model});
      }
    }
  }
  return cases;
}

tuning::PidTuningProblem MakeTuningProblem(const SimulationConfig& config) {
  tuning::PidTuningOptions options;
  options.goals = ResolveGoals(config.tuning, config.plant, config.plant_options);
  options.scales = ResolveScales(config.tuning.scales, config.plant, config.plant_options);
  options.lower_bounds = config.tuning.gain_lower_bounds;
  options.upper_bounds = config.tuning.gain_upper_bounds;
  options.noise_realisations = config.tuning.noise_realisations;
  options.noise_statistic = config.tuning.noise_statistic;
  return tuning::PidTuningProblem(MakePlantCases(config), config.controller_options, options);
}

tuning::ClosedLoopSimulator SimulationConfig::MakeSimulator() const {
  // The base scenario's realisation 0, as a tuning flies it first.
  tuning::Scenario s = scenario;
  s.seed = FlightSeed(tuning.noise_seed, 0, 0);
  return tuning::ClosedLoopSimulator(plant, plant_options, s, simulation);
}

std::unique_ptr<tuning::Controller> SimulationConfig::MakeController() const {
  return MakeController(gains);
}

std::unique_ptr<tuning::Controller> SimulationConfig::MakeController(const tuning::PidGains& g) const {
  if (controller == ControllerType::kNone)
    return std::make_unique<tuning::ZeroInputController>(plant.num_links());
  return std::make_unique<tuning::CascadedPidController>(g, nominal_model, controller_options);
}

}  // namespace sera::toolbox
