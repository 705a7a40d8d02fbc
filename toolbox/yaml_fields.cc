#include "toolbox/yaml_fields.h"

#include <cmath>
#include <stdexcept>

namespace sera::toolbox {

std::string YamlFields::Where(const YAML::Node& node) {
  const YAML::Mark mark = node.Mark();
  if (mark.is_null()) return "";
  return " (line " + std::to_string(mark.line + 1) + ", column " + std::to_string(mark.column + 1) + ")";
}

void YamlFields::CheckKeys(const YAML::Node& map, const std::string& path,
                           std::initializer_list<const char*> allowed) {
  if (!map.IsMap()) throw std::invalid_argument(path + ": expected a mapping" + Where(map));
  for (const auto& entry : map) {
    const std::string key = entry.first.as<std::string>();
    bool known = false;
    for (const char* a : allowed) known = known || key == a;
    if (!known) {
      std::string list;
      for (const char* a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
      throw std::invalid_argument("unknown key '" + (path.empty() ? key : path + "." + key) + "'" +
                                  Where(entry.first) + "; expected one of: " + list);
    }
  }
}

double YamlFields::Number(const YAML::Node& node, const std::string& path) {
  double value = 0.0;
  try {
    value = node.as<double>();
  } catch (const YAML::Exception&) {
    throw std::invalid_argument(path + ": expected a number" + Where(node));
  }
  if (!std::isfinite(value)) throw std::invalid_argument(path + ": expected a finite number" + Where(node));
  return value;
}

long YamlFields::Integer(const YAML::Node& node, const std::string& path, long min, long max) {
  long value = 0;
  try {
    value = node.as<long>();
  } catch (const YAML::Exception&) {
    throw std::invalid_argument(path + ": expected an integer" + Where(node));
  }
  if (value < min || value > max)
    throw std::invalid_argument(path + ": expected " + std::to_string(min) + ".." +
                                std::to_string(max) + ", got " + std::to_string(value) + Where(node));
  return value;
}

bool YamlFields::Boolean(const YAML::Node& node, const std::string& path) {
  try {
    return node.as<bool>();
  } catch (const YAML::Exception&) {
    throw std::invalid_argument(path + ": expected true or false" + Where(node));
  }
}

std::string YamlFields::String(const YAML::Node& node, const std::string& path) {
  if (!node.IsScalar()) throw std::invalid_argument(path + ": expected a string" + Where(node));
  return node.as<std::string>();
}

std::vector<double> YamlFields::Numbers(const YAML::Node& node, const std::string& path,
                                        int expected_size) {
  if (!node.IsSequence()) throw std::invalid_argument(path + ": expected a list of numbers" + Where(node));
  if (expected_size >= 0 && static_cast<int>(node.size()) != expected_size)
    throw std::invalid_argument(path + ": expected " + std::to_string(expected_size) + " values, got " +
                                std::to_string(node.size()) + Where(node));
  std::vector<double> values;
  for (size_t i = 0; i < node.size(); ++i)
    values.push_back(Number(node[i], path + "[" + std::to_string(i) + "]"));
  return values;
}

}  // namespace sera::toolbox
