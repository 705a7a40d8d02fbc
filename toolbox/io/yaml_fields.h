#pragma once
// Strict YAML reading: every key is checked against the allowed set and every
// value against its type and range; errors name the dotted field and its line.
//
//   YamlFields::CheckKeys(node, "plant.body", {"mass_kg", "inertia_diag_kgm2"});
//   double m = YamlFields::Number(node["mass_kg"], "plant.body.mass_kg");

#include <cstddef>
#include <initializer_list>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

namespace sera::toolbox {

struct YamlFields {
  /// Deepest nesting of mappings and sequences a configuration may have.
  static constexpr int kMaxDepth = 32;
  /// Largest configuration text, in bytes (the examples are a few KiB).
  static constexpr std::size_t kMaxBytes = 1 << 20;
  /// Parses one YAML document strictly: a text over kMaxBytes, a second
  /// document, a token no value can start with (a lone ','), a key given
  /// twice in one mapping, or nesting deeper than kMaxDepth is refused with
  /// std::invalid_argument naming `source` and the line. An empty text gives
  /// a null node.
  static YAML::Node LoadDocument(const std::string& text, const std::string& source);
  /// A canonical JSON image of a node (scalars as their text, tags kept when
  /// explicit), for fingerprints: equal for equal content, whatever the layout.
  static nlohmann::json ToJson(const YAML::Node& node);
  /// " (line L, column C)" for a node from a file; empty otherwise.
  static std::string Where(const YAML::Node& node);
  /// Throws std::invalid_argument for a non-map node or a key outside `allowed`.
  static void CheckKeys(const YAML::Node& map, const std::string& path,
                        std::initializer_list<const char*> allowed);
  /// A plain (unquoted, untagged or !!float / !!int) finite number: "0.1"
  /// in quotes and `!!str 0.1` are strings and refused.
  static double Number(const YAML::Node& node, const std::string& path);
  static long Integer(const YAML::Node& node, const std::string& path, long min, long max);
  static bool Boolean(const YAML::Node& node, const std::string& path);
  static std::string String(const YAML::Node& node, const std::string& path);
  /// A sequence of numbers; size checked when expected_size >= 0.
  static std::vector<double> Numbers(const YAML::Node& node, const std::string& path,
                                     int expected_size = -1);
};

}  // namespace sera::toolbox
