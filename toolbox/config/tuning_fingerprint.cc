#include "sera/toolbox/config/tuning_fingerprint.h"

#include <stdexcept>

#include "sera/toolbox/io/atomic_file.h"
#include "sera/toolbox/io/solver_json.h"
#include "sera/toolbox/io/yaml_fields.h"

namespace sera::toolbox {
namespace {

nlohmann::json ModelJson(const models::AerialManipulatorParameters& p) {
  nlohmann::json links = nlohmann::json::array();
  for (const auto& l : p.links) links.push_back({{"length_m", l.length_m}, {"mass_kg", l.mass_kg}});
  return {{"body_mass_kg", p.body_mass_kg},
          {"rotor_arm_length_m", p.rotor_arm_length_m},
          {"thrust_factor", p.thrust_factor},
          {"drag_factor", p.drag_factor},
          {"payload_kg", p.payload_kg},
          {"links", links}};
}

}  // namespace

nlohmann::json TuningFingerprint(const std::string& config_path, const SimulationConfig& config,
                                 const tuning::PidTuningProblem& problem, const nlohmann::json& nsga2,
                                 const std::vector<std::pair<std::string, Eigen::VectorXd>>& manual_objectives) {
  nlohmann::json config_json = "embedded default";
  if (!config_path.empty()) {
    const std::string text = ReadInputFile(config_path, "--config");
    config_json = YamlFields::ToJson(YamlFields::LoadDocument(text, config_path));
  }
  const auto& d = config.simulation.divergence;
  nlohmann::json objectives = nlohmann::json::array();
  for (const auto o : problem.options().objectives) objectives.push_back(tuning::ObjectiveColumn(o));
  nlohmann::json manual = nlohmann::json::object();
  for (const auto& [name, f] : manual_objectives) manual[name] = VectorJson(f);
  return {{"command", "tune"},
          {"config", config_json},
          {"plant", ModelJson(config.plant)},
          {"nominal_model", ModelJson(config.nominal_model)},
          {"rotor_force_limits", config.plant_options.rotor_limits.enabled},
          {"scenario", {{"duration_s", config.scenario.duration_s}, {"sample_time_s", config.scenario.sample_time_s}}},
          {"integrator", tuning::ToString(config.simulation.integrator)},
          {"rk4_steps_per_sample", config.simulation.rk4.steps_per_interval},
          {"divergence",
           {{"max_tilt_rad", d.max_tilt_rad},
            {"max_position_m", d.max_position_m},
            {"max_speed_mps", d.max_speed_mps},
            {"max_angular_rate_rad_s", d.max_angular_rate_rad_s}}},
          {"objectives", objectives},
          {"gain_bounds", {{"lower", VectorJson(problem.LowerBounds())}, {"upper", VectorJson(problem.UpperBounds())}}},
          {"nsga2", nsga2},
          {"manual_set_objectives", manual}};
}

}  // namespace sera::toolbox
