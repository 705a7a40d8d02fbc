#include "python_config.h"

#include <stdexcept>
#include <vector>

#include "sera/toolbox/config/tuning_settings.h"
#include "sera/tuning/closed_loop_simulator.h"

namespace py = pybind11;

namespace sera::python {

py::object FromJson(const nlohmann::json& json) {
  return py::module_::import("json").attr("loads")(json.dump());
}

namespace {

std::string TypeName(const py::handle& value) {
  return py::str(py::type::handle_of(value).attr("__name__")).cast<std::string>();
}

// A str or os.PathLike as text; a TypeError naming `keyword` otherwise.
std::string Path(const py::object& path, const char* keyword, const char* expected) {
  if (!py::isinstance<py::str>(path) && !py::isinstance<py::bytes>(path) && !py::hasattr(path, "__fspath__"))
    throw py::type_error(std::string(keyword) + ": expected " + expected + ", got " + TypeName(path));
  const py::object text = py::module_::import("os").attr("fspath")(path);
  if (!py::isinstance<py::str>(text) && !py::isinstance<py::bytes>(text))
    throw py::type_error(std::string(keyword) + ": its __fspath__ returned " + TypeName(text) + ", expected str");
  return text.cast<std::string>();
}

}  // namespace

std::optional<std::string> OptionalPath(const py::object& path, const char* keyword) {
  if (path.is_none()) return std::nullopt;
  return Path(path, keyword, "a path (str or os.PathLike) or None");
}

std::string ConfigPath(const py::object& config) {
  if (config.is_none() || py::isinstance<py::dict>(config)) return "";
  return Path(config, "config", "None, a dict or a path (str or os.PathLike)");
}

toolbox::SimulationConfig ConfigFrom(const py::object& config) {
  if (config.is_none()) return toolbox::DefaultSimulationConfig();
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

}  // namespace sera::python
