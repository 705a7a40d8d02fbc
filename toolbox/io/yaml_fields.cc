#include "sera/toolbox/io/yaml_fields.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include <yaml-cpp/depthguard.h>
#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/parser.h>

namespace sera::toolbox {
namespace {

// A scalar meant as a number or a boolean: plain, or explicitly tagged so.
bool IsPlainOrTagged(const YAML::Node& node, std::initializer_list<const char*> tags) {
  const std::string& tag = node.Tag();
  if (tag == "?") return true;
  for (const char* t : tags) {
    if (tag == t) return true;
  }
  return false;
}

void CheckNode(const YAML::Node& node, const std::string& source, int depth) {
  if (depth > YamlFields::kMaxDepth) {
    throw std::invalid_argument(source + ": nested deeper than " + std::to_string(YamlFields::kMaxDepth) +
                                " levels" + YamlFields::Where(node));
  }
  if (node.IsMap()) {
    std::vector<std::string> keys;
    for (const auto& entry : node) {
      if (!entry.first.IsScalar()) {
        throw std::invalid_argument(source + ": a key must be a plain name" + YamlFields::Where(entry.first));
      }
      const std::string key = entry.first.Scalar();
      for (const std::string& k : keys) {
        if (k == key) {
          throw std::invalid_argument(source + ": key '" + key + "' given twice in one mapping" +
                                      YamlFields::Where(entry.first));
        }
      }
      keys.push_back(key);
      CheckNode(entry.second, source, depth + 1);
    }
  } else if (node.IsSequence()) {
    for (const auto& item : node) CheckNode(item, source, depth + 1);
  }
}

// Where each document of a stream starts, read without building nodes.
// yaml-cpp 0.7's LoadAll loops for ever (allocating) when a document starts
// with a token no node can begin with, such as a lone ',' (yaml-cpp issue
// 1040): the parser reports an empty document and consumes nothing, so the
// next "document" starts at the same place. Reading at most two documents,
// and seeing the second start where the first did, ends that loop.
class DocumentStarts : public YAML::EventHandler {
 public:
  std::vector<YAML::Mark> starts;
  void OnDocumentStart(const YAML::Mark& mark) override { starts.push_back(mark); }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
  void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t, const std::string&) override {}
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {}
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {}
  void OnMapEnd() override {}
};

std::string LineColumn(const YAML::Mark& mark) {
  return "line " + std::to_string(mark.line + 1) + ", column " + std::to_string(mark.column + 1);
}

// Refuses a stuck parser and a second document; at most two are read.
void CheckSingleDocument(const std::string& text, const std::string& source) {
  std::istringstream stream(text);
  YAML::Parser parser(stream);
  DocumentStarts documents;
  while (documents.starts.size() < 2 && parser.HandleNextDocument(documents)) {
  }
  if (documents.starts.size() < 2) return;
  const YAML::Mark& first = documents.starts[0];
  const YAML::Mark& second = documents.starts[1];
  if (first.pos == second.pos) {
    const char c = first.pos >= 0 && static_cast<std::size_t>(first.pos) < text.size() ? text[first.pos] : ' ';
    throw std::invalid_argument(source + ": not valid YAML: no value can start with '" + std::string(1, c) +
                                "' (" + LineColumn(first) + ")");
  }
  throw std::invalid_argument(source + ": holds more than one YAML document, expected one (a second '---' starts at " +
                              LineColumn(second) + ")");
}

}  // namespace

YAML::Node YamlFields::LoadDocument(const std::string& text, const std::string& source) {
  if (text.size() > kMaxBytes) {
    throw std::invalid_argument(source + ": larger than the " + std::to_string(kMaxBytes) +
                                " bytes (1 MiB) a configuration may have");
  }
  YAML::Node document;
  try {
    CheckSingleDocument(text, source);
    document = YAML::Load(text);
  } catch (const YAML::DeepRecursion& e) {
    throw std::invalid_argument(source + ": nested too deeply for the YAML parser (line " +
                                std::to_string(e.mark.line + 1) + ")");
  } catch (const YAML::Exception& e) {
    throw std::invalid_argument(source + ": not valid YAML: " + e.what());
  }
  CheckNode(document, source, 0);
  return document;
}

nlohmann::json YamlFields::ToJson(const YAML::Node& node) {
  if (node.IsMap()) {
    nlohmann::json j = nlohmann::json::object();
    for (const auto& entry : node) j[entry.first.Scalar()] = ToJson(entry.second);
    return j;
  }
  if (node.IsSequence()) {
    nlohmann::json j = nlohmann::json::array();
    for (const auto& item : node) j.push_back(ToJson(item));
    return j;
  }
  if (node.IsScalar()) {
    return node.Tag() == "?" || node.Tag() == "!" ? nlohmann::json(node.Scalar())
                                                  : nlohmann::json({{"tag", node.Tag()}, {"value", node.Scalar()}});
  }
  return nullptr;
}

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
  if (node.IsScalar() && !IsPlainOrTagged(node, {"tag:yaml.org,2002:float", "tag:yaml.org,2002:int"})) {
    throw std::invalid_argument(path + ": expected a number, got the string '" + node.Scalar() + "' (quoted or tagged)" +
                                Where(node));
  }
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
  if (node.IsScalar() && !IsPlainOrTagged(node, {"tag:yaml.org,2002:int"})) {
    throw std::invalid_argument(path + ": expected an integer, got the string '" + node.Scalar() + "' (quoted or tagged)" +
                                Where(node));
  }
  if (node.IsScalar()) {
    const std::string& text = node.Scalar();
    const std::size_t start = !text.empty() && (text[0] == '-' || text[0] == '+') ? 1 : 0;
    if (text.size() == start || text.find_first_not_of("0123456789", start) != std::string::npos) {
      throw std::invalid_argument(path + ": expected a decimal integer, got '" + text + "'" + Where(node));
    }
  }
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
  if (node.IsScalar() && !IsPlainOrTagged(node, {"tag:yaml.org,2002:bool"})) {
    throw std::invalid_argument(path + ": expected true or false, got the string '" + node.Scalar() + "'" + Where(node));
  }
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
