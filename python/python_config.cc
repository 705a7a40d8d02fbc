#include "python_config.h"

#include <stdexcept>
#include <vector>

#include "sera/toolbox/tuning_settings.h"
#include "sera/tuning/closed_loop_simulator.h"

namespace py = pybind11;

namespace sera::python {

py::object FromJson(const nlohmann::json& json) {
  return py::module_::import("json").attr("loads")(json.dump());
}

std::optional<std::string> OptionalPath(const py::object& path) {
  if (path.is_none()) return std::nullopt;
  return py::module_::import("os").attr("fspath")(path).cast<std::string>();
}

std::string ConfigPath(const py::object& config) {
  if (config.is_none() || py::isinstance<py::dict>(config)) return "";
  return py::module_::import("os").attr("fspath")(config).cast<std::string>();
}

toolbox::SimulationConfig ConfigFrom(const py::object& config) {
  if (config.is_none()) return toolbox::SimulationConfig{};
  if (py::isinstance<py::dict>(config)) {
    const std::string text = py::module_::import("json").attr("dumps")(config).cast<std::string>();
    return toolbox::ParseSimulationConfig(text, "config dict");
  }
  return toolbox::LoadSimulationConfig(ConfigPath(config));
}

toolbox::SimulationConfig ConfigWithOverrides(const py::object& config_arg, std::optional<double> link_length_m,
                                              std::optional<double> link_mass_kg, std::optional<double> payload_kg,
                                              const std::optional<std::string>& integrator, bool strict) {
  toolbox::SimulationConfig config = ConfigFrom(config_arg);
  if (strict) config.strict = true;
  toolbox::ApplyArmOverrides(config, link_length_m, link_mass_kg, payload_kg);
  if (integrator) config.simulation.integrator = tuning::ParseIntegratorKind(*integrator);
  return config;
}

void ApplyTuneOverrides(toolbox::SimulationConfig& config, const TuneOverrides& o) {
  toolbox::TuningSettings& t = config.tuning;
  if (o.population) t.population = *o.population;
  if (o.generations) t.generations = *o.generations;
  if (o.objectives) {
    std::vector<tuning::TuningGoal> goals = toolbox::ParseObjectiveList(*o.objectives, "objectives");
    t.objectives = *o.objectives;
    if (t.goals_given) {
      for (const auto& g : t.goals)
        if (g.hard) goals.push_back(g);
      t.goals = goals;
    }
  }
  if (o.payloads) t.plants = toolbox::PayloadPlants(*o.payloads);
  if (o.initial_population) t.initial_population = *o.initial_population;
  if (o.seed) t.seed = *o.seed;
  if (t.population < 4 || t.population > 100000)
    throw std::invalid_argument("population: expected 4..100000, got " + std::to_string(t.population));
  if (t.generations < 0 || t.generations > 1000000)
    throw std::invalid_argument("generations: expected 0..1000000, got " + std::to_string(t.generations));
}

}  // namespace sera::python
