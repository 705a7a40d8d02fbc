#pragma once
// What the `sera` Python module's bindings share: a configuration given from
// Python (None, a path or a dict, plus the arm overrides every command takes)
// and JSON handed back as Python objects.
#include <cstdint>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>
#include <pybind11/pybind11.h>

#include "sera/toolbox/config/simulation_config.h"
#include "sera/toolbox/jobs/tune_case.h"

namespace sera::python {

/// JSON as the Python object json.loads makes of it.
pybind11::object FromJson(const nlohmann::json& json);

/// A config given as None (the seed's case), a path (str or os.PathLike) or
/// a dict with the YAML file's layout (sent through JSON, which YAML reads).
/// Bad content raises ValueError naming the field, as the commands do.
toolbox::SimulationConfig ConfigFrom(const pybind11::object& config);

/// A path argument given as str, os.PathLike or None (then nullopt); any
/// other type raises TypeError naming `keyword`.
std::optional<std::string> OptionalPath(const pybind11::object& path, const char* keyword);

/// The path of a config given as a path, else empty (a dict or None).
std::string ConfigPath(const pybind11::object& config);

/// ConfigFrom with the command-line overrides of `sera simulate` / `sera
/// tune`: --strict, --link-length, --link-mass, --payload, --integrator.
toolbox::SimulationConfig ConfigWithOverrides(const pybind11::object& config, std::optional<double> link_length_m,
                                              std::optional<double> link_mass_kg, std::optional<double> payload_kg,
                                              const std::optional<std::string>& integrator, bool strict);

/// The tuning overrides of `sera tune` as keywords (toolbox/jobs/tune_case.h).
using TuneOverrides = toolbox::TuneOverrides;

/// Applies them as `sera tune` does; errors name the keyword and its range.
inline void ApplyTuneOverrides(toolbox::SimulationConfig& config, const TuneOverrides& overrides) {
  toolbox::ApplyTuneOverrides(config, overrides, "");
}

}  // namespace sera::python
