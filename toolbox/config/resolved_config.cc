#include "sera/toolbox/config/resolved_config.h"

#include <cmath>

#include <yaml-cpp/yaml.h>

#include "sera/toolbox/io/csv_table.h"

namespace sera::toolbox {
namespace {

YAML::Node Num(double v) { return YAML::Node(FormatDouble(v)); }
YAML::Node Deg(double rad) { return YAML::Node(ExactDegrees(rad)); }

YAML::Node Vector(const Eigen::VectorXd& v, bool degrees = false) {
  YAML::Node node;
  node.SetStyle(YAML::EmitterStyle::Flow);
  for (int i = 0; i < v.size(); ++i) node.push_back(degrees ? Deg(v[i]) : Num(v[i]));
  return node;
}

YAML::Node Model(const models::AerialManipulatorParameters& p) {
  YAML::Node node;
  node["body"]["mass_kg"] = Num(p.body_mass_kg);
  node["body"]["inertia_diag_kgm2"] = Vector(p.body_inertia_diag_kgm2);
  node["body"]["rotor_arm_length_m"] = Num(p.rotor_arm_length_m);
  node["body"]["thrust_factor"] = Num(p.thrust_factor);
  node["body"]["drag_factor"] = Num(p.drag_factor);
  for (const auto& link : p.links) {
    YAML::Node l;
    l.SetStyle(YAML::EmitterStyle::Flow);
    l["length_m"] = Num(link.length_m);
    l["mass_kg"] = Num(link.mass_kg);
    l["inertia_diag_kgm2"] = Vector(link.inertia_diag_kgm2);
    node["links"].push_back(l);
  }
  node["payload_kg"] = Num(p.payload_kg);
  node["gravity_mps2"] = Num(p.gravity_mps2);
  return node;
}

YAML::Node Sinusoid(const tuning::Sinusoid& s, bool angle) {
  YAML::Node node;
  node.SetStyle(YAML::EmitterStyle::Flow);
  node[angle ? "offset_deg" : "offset_m"] = angle ? Deg(s.offset) : Num(s.offset);
  node[angle ? "amplitude_deg" : "amplitude_m"] = angle ? Deg(s.amplitude) : Num(s.amplitude);
  node["frequency_rad_s"] = Num(s.frequency_rad_s);
  node["phase_deg"] = Deg(s.phase_rad);
  return node;
}

YAML::Node Vector3Node(const Eigen::Vector3d& v) { return Vector(Eigen::VectorXd(v)); }

// A scenario block, every key; its perturbations only where it has them (so
// that a configuration without them writes what it wrote before), or always
// (every_key: a tuning.scenarios entry, read back over the base scenario,
// must not inherit the base's).
YAML::Node ScenarioYaml(const tuning::Scenario& s, int n, bool every_key) {
  YAML::Node scenario;
  if (!s.name.empty()) scenario["name"] = s.name;
  scenario["duration_s"] = Num(s.duration_s);
  scenario["sample_time_s"] = Num(s.sample_time_s);
  scenario["initial"]["position_m"] = Vector(s.initial_q.head<3>());
  scenario["initial"]["attitude_deg"] = Vector(s.initial_q.segment<3>(3), true);
  scenario["initial"]["joints_deg"] = Vector(s.initial_q.tail(n), true);
  scenario["initial"]["velocity_mps"] = Vector(s.initial_qd.head<3>());
  scenario["initial"]["attitude_rate_deg_s"] = Vector(s.initial_qd.segment<3>(3), true);
  scenario["initial"]["joint_rates_deg_s"] = Vector(s.initial_qd.tail(n), true);
  const char* axes[] = {"x", "y", "z"};
  for (int a = 0; a < 3; ++a) scenario["reference"][axes[a]] = Sinusoid(s.position_reference[a], false);
  scenario["reference"]["yaw"] = Sinusoid(s.yaw_reference, true);
  scenario["reference"]["joints_deg"] = Vector(s.joint_reference_rad, true);
  scenario["reference"]["approach_s"] = Num(s.approach_s);
  const tuning::Disturbance& d = s.disturbance;
  if (d.active() || every_key) {
    YAML::Node node;
    node["type"] = tuning::ToString(d.type);
    node["force_n"] = Vector3Node(d.force_n);
    node["torque_nm"] = Vector3Node(d.torque_nm);
    node["start_s"] = Num(d.start_s);
    if (std::isfinite(d.end_s)) node["end_s"] = Num(d.end_s);
    else node["end_s"] = YAML::Node(YAML::NodeType::Null);
    node["frequency_rad_s"] = Num(d.frequency_rad_s);
    node["phase_deg"] = Deg(d.phase_rad);
    node["gust_force_std_n"] = Vector3Node(d.gust_force_std_n);
    node["gust_torque_std_nm"] = Vector3Node(d.gust_torque_std_nm);
    node["gust_time_constant_s"] = Num(d.gust_time_constant_s);
    scenario["disturbance"] = node;
  }
  const tuning::SensorNoise& noise = s.sensor_noise;
  if (noise.active() || every_key) {
    scenario["sensor_noise"]["position_m"] = Num(noise.position_m);
    scenario["sensor_noise"]["attitude_deg"] = Deg(noise.attitude_rad);
    scenario["sensor_noise"]["joints_deg"] = Deg(noise.joints_rad);
    scenario["sensor_noise"]["velocity_mps"] = Num(noise.velocity_mps);
    scenario["sensor_noise"]["attitude_rate_deg_s"] = Deg(noise.attitude_rate_rad_s);
    scenario["sensor_noise"]["joint_rates_deg_s"] = Deg(noise.joint_rates_rad_s);
  }
  if (every_key) scenario["payload_events"] = YAML::Node(YAML::NodeType::Sequence);
  if (!s.payload_events.empty()) {
    for (const tuning::PayloadEvent& e : s.payload_events) {
      YAML::Node event;
      event.SetStyle(YAML::EmitterStyle::Flow);
      event["time_s"] = Num(e.time_s);
      event["payload_kg"] = Num(e.payload_kg);
      scenario["payload_events"].push_back(event);
    }
  }
  return scenario;
}

YAML::Node Tuning(const SimulationConfig& c) {
  const TuningSettings& t = c.tuning;
  YAML::Node node;
  node["population"] = t.nsga2.population_size;
  node["generations"] = t.nsga2.generations;
  node["crossover_probability"] = Num(t.nsga2.crossover_probability);
  node["mutation_probability"] = Num(t.nsga2.mutation_probability);
  node["crossover_eta"] = Num(t.nsga2.crossover_eta);
  node["mutation_eta"] = Num(t.nsga2.mutation_eta);
  node["seed"] = t.nsga2.seed;
  node["objectives"] = t.objectives;
  const auto names = tuning::PidGains::GainNames(c.plant.num_links());
  const Eigen::VectorXd lower = t.gain_lower_bounds.size() ? t.gain_lower_bounds : Eigen::VectorXd::Zero(names.size());
  const Eigen::VectorXd upper =
      t.gain_upper_bounds.size() ? t.gain_upper_bounds : Eigen::VectorXd::Constant(names.size(), 50.0);
  for (size_t i = 0; i < names.size(); ++i) {
    node["gain_lower_bound"][names[i]] = Num(lower[i]);
    node["gain_upper_bound"][names[i]] = Num(upper[i]);
  }
  for (const auto& g : ResolveGoals(t, c.plant, c.plant_options)) {
    YAML::Node goal = GoalYaml(g);
    goal.SetStyle(YAML::EmitterStyle::Flow);
    node["goals"].push_back(goal);
  }
  node["scales"] = ScalesYaml(ResolveScales(t.scales, c.plant, c.plant_options));
  for (const auto& p : t.plants) {
    YAML::Node plant = PlantOverrideYaml(p);
    plant.SetStyle(YAML::EmitterStyle::Flow);
    node["plants"].push_back(plant);
  }
  for (const auto& r : t.reference_gains) node["reference_gains"].push_back(r);
  if (!t.initial_population.empty()) node["initial_population"] = t.initial_population;
  for (const auto& s : t.scenarios) node["scenarios"].push_back(ScenarioYaml(s, c.plant.num_links(), true));
  // Written where they differ from the defaults (as the scenarios' perturbations).
  const TuningSettings defaults;
  if (t.noise_realisations != defaults.noise_realisations || t.noise_statistic != defaults.noise_statistic ||
      t.noise_seed != defaults.noise_seed) {
    node["noise_realisations"] = t.noise_realisations;
    node["noise_statistic"] = tuning::ToString(t.noise_statistic);
    node["noise_seed"] = t.noise_seed;
  }
  return node;
}

}  // namespace

std::string ResolvedConfigYaml(const SimulationConfig& c) {
  YAML::Node root;
  YAML::Node plant = Model(c.plant);
  const auto& limits = c.plant_options.rotor_limits;
  plant["rotor_force_limits"]["enabled"] = limits.enabled;
  plant["rotor_force_limits"]["min_n"] = Num(limits.min_n);
  // null: the total weight (written, so that the default's value cannot return).
  if (limits.max_n) plant["rotor_force_limits"]["max_n"] = Num(*limits.max_n);
  else plant["rotor_force_limits"]["max_n"] = YAML::Node(YAML::NodeType::Null);
  plant["actuator_lag"]["rotor_time_constant_s"] = Num(c.plant_options.actuator_lag.rotor_time_constant_s);
  plant["actuator_lag"]["joint_time_constant_s"] = Num(c.plant_options.actuator_lag.joint_time_constant_s);
  root["plant"] = plant;

  YAML::Node ctl;
  ctl["type"] = c.controller == ControllerType::kNone ? "none" : "cascaded_pid";
  const auto names = tuning::PidGains::GainNames(c.plant.num_links());
  const Eigen::VectorXd gains = c.gains.ToVector();
  for (size_t i = 0; i < names.size(); ++i) ctl["gains"][names[i]] = Num(gains[i]);
  ctl["nominal_model"] = Model(c.nominal_model);
  ctl["integral_limit"] = Num(c.controller_options.integral_limit);
  ctl["reference_acceleration_feedforward"] = c.controller_options.reference_acceleration_feedforward;
  // Explicit null: a resolved file is read over the embedded default, whose
  // tilt limit must not come back.
  if (c.controller_options.tilt_limit_rad) ctl["tilt_limit_deg"] = Deg(*c.controller_options.tilt_limit_rad);
  else ctl["tilt_limit_deg"] = YAML::Node(YAML::NodeType::Null);
  ctl["allocation"] = models::ToString(c.controller_options.allocation);
  root["controller"] = ctl;

  root["scenario"] = ScenarioYaml(c.scenario, c.plant.num_links(), false);

  const tuning::SimulationOptions& o = c.simulation;
  YAML::Node sim;
  sim["integrator"] = tuning::ToString(o.integrator);
  sim["rk4_steps_per_sample"] = o.rk4.steps_per_interval;
  if (o.lanes >= 0) sim["lanes"] = o.lanes;  // unset: this machine's default
  sim["cvode_relative_tolerance"] = Num(o.cvode.relative_tolerance);
  sim["cvode_absolute_tolerance"] = Num(o.cvode.absolute_tolerance);
  sim["embedded_relative_tolerance"] = Num(o.embedded_rk.relative_tolerance);
  sim["embedded_absolute_tolerance"] = Num(o.embedded_rk.absolute_tolerance);
  sim["arkode_relative_tolerance"] = Num(o.arkode.relative_tolerance);
  sim["arkode_absolute_tolerance"] = Num(o.arkode.absolute_tolerance);
  sim["divergence"]["max_tilt_deg"] = Deg(o.divergence.max_tilt_rad);
  sim["divergence"]["max_position_m"] = Num(o.divergence.max_position_m);
  sim["divergence"]["max_speed_mps"] = Num(o.divergence.max_speed_mps);
  sim["divergence"]["max_angular_rate_deg_s"] = Deg(o.divergence.max_angular_rate_rad_s);
  sim["settling_fraction"] = Num(o.metrics.settling_fraction);
  sim["settling_min_band_deg"] = Num(o.metrics.settling_min_band_deg);
  sim["tracking_threshold_m"] = Num(o.metrics.tracking_threshold_m);
  root["simulation"] = sim;
  root["tuning"] = Tuning(c);
  root["mpc"] = MpcSettingsYaml(c.mpc);
  root["strict"] = c.strict;

  YAML::Emitter out;
  out << root;
  return "# Fully resolved configuration written by sera (every default filled in).\n" + std::string(out.c_str()) +
         "\n";
}

}  // namespace sera::toolbox
