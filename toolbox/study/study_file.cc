#include "sera/toolbox/study/study_file.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <set>
#include <sstream>
#include <stdexcept>

#include <yaml-cpp/yaml.h>

#include "sera/toolbox/jobs/tune_case.h"
#include "sera/toolbox/io/yaml_fields.h"
#include "sera/tuning/pid_tuning_problem.h"

namespace sera::toolbox {
namespace {

using F = YamlFields;

const char* const kArmKeys[] = {"link_length_m", "link_mass_kg", "payload_kg"};

bool IsArmKey(const std::string& key) {
  return std::find(std::begin(kArmKeys), std::end(kArmKeys), key) != std::end(kArmKeys);
}

std::string ScalarText(const YAML::Node& node, const std::string& path) {
  if (!node.IsScalar()) throw std::invalid_argument(path + ": expected a scalar value" + F::Where(node));
  return node.Scalar();
}

// Sets a dotted key (a.b.c) in a YAML map tree, creating the maps on the way.
void SetDotted(YAML::Node root, const std::string& key, const YAML::Node& value, const std::string& path) {
  std::vector<std::string> parts;
  std::stringstream ss(key);
  for (std::string p; std::getline(ss, p, '.');) {
    if (p.empty()) throw std::invalid_argument(path + ": '" + key + "' has an empty part");
    parts.push_back(p);
  }
  YAML::Node node = root;
  for (size_t i = 0; i + 1 < parts.size(); ++i) {
    YAML::Node next = node[parts[i]];
    if (next && !next.IsMap())
      throw std::invalid_argument(path + ": '" + key + "': " + parts[i] + " is not a map in the configuration");
    if (!next) node[parts[i]] = YAML::Node(YAML::NodeType::Map);
    node.reset(node[parts[i]]);  // rebind, not assign
  }
  node[parts.back()] = YAML::Clone(value);
}

// A setting holds its YAML scalar behind a shared_ptr: yaml-cpp nodes have
// reference semantics (assigning one overwrites the node it refers to), and
// vectors of settings get assigned and reordered. The node itself (not its
// text) is kept so that the strict config parser still sees how it was
// written (plain or quoted).
struct Setting {
  std::string key, text;
  std::shared_ptr<const YAML::Node> node;
  YAML::Node value() const { return node ? YAML::Clone(*node) : YAML::Node(); }
};

std::shared_ptr<const YAML::Node> Keep(const YAML::Node& n) { return std::make_shared<const YAML::Node>(YAML::Clone(n)); }

// The value a setting's text stands for: a number by its value (0.1 and
// 0.10 are one case), anything else by its text.
std::string Canonical(const std::string& text) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (!text.empty() && *end == '\0' && std::isfinite(v)) {
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "%.17g", v);
    return buffer;
  }
  return text;
}

// Refuses a group of settings that another group already has (by value).
void CheckDistinctGroups(const std::vector<std::vector<Setting>>& groups, const std::string& where) {
  std::set<std::vector<std::string>> seen;
  for (size_t g = 0; g < groups.size(); ++g) {
    std::vector<std::string> key;
    for (const auto& s : groups[g]) key.push_back(s.key + "=" + Canonical(s.text));
    if (!seen.insert(key).second)
      throw std::invalid_argument(where + ": case " + std::to_string(g) + " repeats the values of an earlier one (" +
                                  key.front() + (key.size() > 1 ? ", ..." : "") + "): each value once");
  }
}

StudyMethod ParseMethod(const YAML::Node& item, const std::string& path) {
  StudyMethod m;
  std::string kind;
  YAML::Node settings;
  if (item.IsScalar()) {
    kind = item.Scalar();
  } else if (item.IsMap() && item.size() == 1) {
    kind = item.begin()->first.as<std::string>();
    settings = item.begin()->second;
  } else {
    throw std::invalid_argument(path + ": expected a method name or {name: {settings}}" + F::Where(item));
  }
  const std::string p = path + "." + kind;
  if (kind == "nsga2") m.kind = StudyMethodKind::kNsga2;
  else if (kind == "nlopt") m.kind = StudyMethodKind::kNlopt;
  else if (kind == "ipopt") m.kind = StudyMethodKind::kIpopt;
  else if (kind == "mpc") m.kind = StudyMethodKind::kMpc;
  else throw std::invalid_argument(path + ": unknown method '" + kind + "', expected nsga2, nlopt, ipopt or mpc" + F::Where(item));
  m.label = kind;
  if (settings && !settings.IsNull()) {
    switch (m.kind) {
      case StudyMethodKind::kNsga2: F::CheckKeys(settings, p, {"label", "population", "generations", "initial_population"});
        break;
      case StudyMethodKind::kNlopt:
        F::CheckKeys(settings, p, {"label", "algorithm", "epsilons", "budget", "start_spread"});
        break;
      case StudyMethodKind::kIpopt: F::CheckKeys(settings, p, {"label", "epsilons", "budget", "start_spread"}); break;
      case StudyMethodKind::kMpc: F::CheckKeys(settings, p, {"label"}); break;
    }
    if (settings["label"]) {
      m.label = F::String(settings["label"], p + ".label");
      if (m.label.empty() || IdSafe(m.label) != m.label)
        throw std::invalid_argument(p + ".label: expected letters, digits and . + - only, got '" + m.label + "'");
    }
    if (settings["population"]) m.population = F::Integer(settings["population"], p + ".population", 4, 100000);
    if (settings["generations"]) m.generations = F::Integer(settings["generations"], p + ".generations", 0, 1000000);
    if (settings["initial_population"]) {
      m.initial_population = F::String(settings["initial_population"], p + ".initial_population");
      if (m.initial_population.empty())
        throw std::invalid_argument(p + ".initial_population: expected set names (e.g. set4) or a gains CSV path, got ''");
    }
    if (settings["epsilons"]) m.epsilons = F::Integer(settings["epsilons"], p + ".epsilons", 1, 1000);
    if (settings["algorithm"]) m.algorithm = F::String(settings["algorithm"], p + ".algorithm");
    if (settings["budget"]) m.budget = F::Integer(settings["budget"], p + ".budget", 2, 100000000);
    if (settings["start_spread"]) {
      m.start_spread = F::Number(settings["start_spread"], p + ".start_spread");
      if (!(m.start_spread >= 0.0 && m.start_spread <= 3.0))
        throw std::invalid_argument(p + ".start_spread: expected 0..3, got " + std::to_string(m.start_spread));
    }
  }
  if (m.kind != StudyMethodKind::kNlopt && m.kind != StudyMethodKind::kIpopt) m.start_spread = 0.0;
  return m;
}

// The settings of every group, in grid order (last key fastest).
std::vector<std::vector<Setting>> ParseGroups(const YAML::Node& root, std::vector<std::string>& keys) {
  std::vector<std::vector<Setting>> groups;
  if (root["grid"] && root["cases"]) throw std::invalid_argument("grid, cases: give one of them, not both");
  if (const YAML::Node grid = root["grid"]) {
    if (!grid.IsMap() || grid.size() == 0) throw std::invalid_argument("grid: expected a map of key: [values]" + F::Where(grid));
    groups.push_back({});
    for (const auto& kv : grid) {
      const std::string key = kv.first.as<std::string>();
      const std::string p = "grid." + key;
      if (!kv.second.IsSequence() || kv.second.size() == 0)
        throw std::invalid_argument(p + ": expected a non-empty list of values" + F::Where(kv.second));
      keys.push_back(key);
      if (groups.size() * kv.second.size() > kMaxStudyCases)
        throw std::invalid_argument(p + ": the grid has more than " + std::to_string(kMaxStudyCases) +
                                    " groups of settings (the limit of a study); split it into several studies");
      std::vector<std::vector<Setting>> next;
      for (const auto& g : groups)
        for (size_t i = 0; i < kv.second.size(); ++i) {
          auto extended = g;
          extended.push_back({key, ScalarText(kv.second[i], p + "[" + std::to_string(i) + "]"), Keep(kv.second[i])});
          next.push_back(extended);
        }
      groups = next;
    }
  } else if (const YAML::Node cases = root["cases"]) {
    if (!cases.IsSequence() || cases.size() == 0)
      throw std::invalid_argument("cases: expected a non-empty list of {key: value} maps" + F::Where(cases));
    if (cases.size() > kMaxStudyCases)
      throw std::invalid_argument("cases: " + std::to_string(cases.size()) + " entries, more than the limit of " +
                                  std::to_string(kMaxStudyCases) + "; split it into several studies");
    for (size_t i = 0; i < cases.size(); ++i) {
      const std::string p = "cases[" + std::to_string(i) + "]";
      if (!cases[i].IsMap()) throw std::invalid_argument(p + ": expected a map of key: value" + F::Where(cases[i]));
      std::vector<Setting> g;
      for (const auto& kv : cases[i]) {
        const std::string key = kv.first.as<std::string>();
        if (std::find(keys.begin(), keys.end(), key) == keys.end()) keys.push_back(key);
        g.push_back({key, ScalarText(kv.second, p + "." + key), Keep(kv.second)});
      }
      groups.push_back(g);
    }
    // Every group lists every key in one order; a missing key keeps the base.
    for (auto& g : groups) {
      std::vector<Setting> ordered;
      for (const auto& k : keys) {
        auto it = std::find_if(g.begin(), g.end(), [&k](const Setting& s) { return s.key == k; });
        ordered.push_back(it == g.end() ? Setting{k, "", nullptr} : *it);
      }
      g = ordered;
    }
  } else {
    groups.push_back({});  // one group: the base configuration
  }
  CheckDistinctGroups(groups, root["grid"] ? "grid" : "cases");
  for (const auto& k : keys)
    if (k == "tuning.seed" || k == "tuning.population" || k == "tuning.generations")
      throw std::invalid_argument((root["grid"] ? "grid." : "cases: ") + k +
                                  ": set seeds with seeds: and NSGA-II sizes under methods: nsga2");
  return groups;
}

std::string GroupId(const std::vector<Setting>& g) {
  std::string id;
  for (const auto& s : g) {
    if (s.text.empty()) continue;
    id += (id.empty() ? "" : "__") + IdSafe(s.key) + "=" + IdSafe(s.text);
  }
  return id.empty() ? "base" : id;
}

std::optional<double> ArmValue(const std::vector<Setting>& g, const std::string& key, bool allow_zero,
                               const std::string& where) {
  for (const auto& s : g)
    if (s.key == key && !s.text.empty()) {
      const double v = F::Number(s.value(), where + key);
      if (!(allow_zero ? v >= 0.0 : v > 0.0) || v > 100.0)
        throw std::invalid_argument(where + key + ": expected " + (allow_zero ? "0" : "> 0") + " .. 100, got " + s.text);
      return v;
    }
  return std::nullopt;
}

// The warm start is read before any case runs: a missing set or file, or
// more individuals than the population, fails the study file, not a case.
void CheckInitialPopulation(const SimulationConfig& c, const std::string& where) {
  Eigen::MatrixXd x;
  try {
    x = InitialPopulation(c);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(where + ": " + e.what());
  }
  if (x.cols() > c.tuning.nsga2.population_size)
    throw std::invalid_argument(where + ": " + std::to_string(x.cols()) + " gain sets, more than the population of " +
                                std::to_string(c.tuning.nsga2.population_size));
}

std::int64_t NsgaBudget(const SimulationConfig& c, const StudyMethod& m) {
  const std::int64_t pop = m.population.value_or(c.tuning.nsga2.population_size);
  const std::int64_t gen = m.generations.value_or(c.tuning.nsga2.generations);
  return pop * (gen + 1);
}

}  // namespace

const char* ToString(StudyMethodKind kind) {
  switch (kind) {
    case StudyMethodKind::kNsga2: return "nsga2";
    case StudyMethodKind::kNlopt: return "nlopt";
    case StudyMethodKind::kIpopt: return "ipopt";
    case StudyMethodKind::kMpc: return "mpc";
  }
  return "?";
}

bool StudyMethod::Seeded() const {
  return kind == StudyMethodKind::kNsga2 || ((kind == StudyMethodKind::kNlopt || kind == StudyMethodKind::kIpopt) &&
                                             start_spread > 0.0);
}

nlohmann::json StudyMethod::Json() const {
  nlohmann::json j{{"label", label}, {"kind", ToString(kind)}};
  if (kind == StudyMethodKind::kNsga2) {
    if (population) j["population"] = *population;
    if (generations) j["generations"] = *generations;
    if (!initial_population.empty()) j["initial_population"] = initial_population;
  }
  if (kind == StudyMethodKind::kNlopt) j["algorithm"] = algorithm;
  if (kind == StudyMethodKind::kNlopt || kind == StudyMethodKind::kIpopt) {
    j["epsilons"] = epsilons;
    j["budget"] = budget;
    j["start_spread"] = start_spread;
  }
  return j;
}

std::string IdSafe(const std::string& text) {
  std::string out = text;
  for (char& ch : out)
    if (!std::isalnum(static_cast<unsigned char>(ch)) && ch != '.' && ch != '+' && ch != '-' && ch != '_') ch = '-';
  return out;
}

Study ParseStudy(const std::string& yaml_text, const std::filesystem::path& base_dir, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw std::invalid_argument(source + ": not valid YAML: " + e.what());
  }
  if (!root.IsMap()) throw std::invalid_argument(source + ": expected a map of study keys");
  F::CheckKeys(root, "study", {"name", "config", "overrides", "grid", "cases", "methods", "seeds"});
  Study study;
  study.source = source;
  study.name = root["name"] ? F::String(root["name"], "name") : std::filesystem::path(source).stem().string();
  // One safe path segment: runs/<name> must stay inside runs/.
  if (study.name.empty() || IdSafe(study.name) != study.name || study.name == "." || study.name == "..")
    throw std::invalid_argument("name: expected one folder name of letters, digits and . + - _ (not '.' or '..'), got '" +
                                study.name + "'");

  YAML::Node base(YAML::NodeType::Map);
  if (root["config"]) {
    const std::filesystem::path p = base_dir / F::String(root["config"], "config");
    try {
      base = YAML::LoadFile(p.string());
    } catch (const YAML::Exception& e) {
      throw std::invalid_argument("config: cannot read '" + p.string() + "': " + e.what());
    }
    if (!base.IsMap()) throw std::invalid_argument("config: '" + p.string() + "' is not a configuration map");
  }
  // A study tunes what sera tune tunes: its config's goals, by default the
  // soft goals tracking and smoothness under the default hard goals.
  std::vector<Setting> overrides;
  if (const YAML::Node o = root["overrides"]) {
    if (!o.IsMap()) throw std::invalid_argument("overrides: expected a map of key: value" + F::Where(o));
    for (const auto& kv : o) {
      const std::string key = kv.first.as<std::string>();
      overrides.push_back({key, ScalarText(kv.second, "overrides." + key), Keep(kv.second)});
    }
  }

  const YAML::Node methods = root["methods"];
  if (!methods || !methods.IsSequence() || methods.size() == 0)
    throw std::invalid_argument("methods: expected a non-empty list (nsga2, nlopt, ipopt, mpc)" +
                                (methods ? F::Where(methods) : std::string()));
  for (size_t i = 0; i < methods.size(); ++i) {
    study.methods.push_back(ParseMethod(methods[i], "methods[" + std::to_string(i) + "]"));
    for (size_t j = 0; j < i; ++j)
      if (study.methods[j].label == study.methods.back().label)
        throw std::invalid_argument("methods[" + std::to_string(i) + "]: label '" + study.methods[j].label +
                                    "' is used twice; give one a label:");
  }
  const auto first_nsga = std::find_if(study.methods.begin(), study.methods.end(),
                                       [](const StudyMethod& m) { return m.kind == StudyMethodKind::kNsga2; });
  for (size_t i = 0; i < study.methods.size(); ++i) {
    const auto& m = study.methods[i];
    if ((m.kind == StudyMethodKind::kNlopt || m.kind == StudyMethodKind::kIpopt) && m.budget == 0 &&
        first_nsga == study.methods.end())
      throw std::invalid_argument("methods[" + std::to_string(i) + "]." + ToString(m.kind) +
                                  ".budget: needed when the study has no nsga2 method to equal");
  }

  if (const YAML::Node seeds = root["seeds"]) {
    if (!seeds.IsSequence() || seeds.size() == 0)
      throw std::invalid_argument("seeds: expected a non-empty list of integers >= 1" + F::Where(seeds));
    for (size_t i = 0; i < seeds.size(); ++i) {
      const auto s = static_cast<std::uint64_t>(F::Integer(seeds[i], "seeds[" + std::to_string(i) + "]", 1, 1L << 62));
      if (std::find(study.seeds.begin(), study.seeds.end(), s) != study.seeds.end())
        throw std::invalid_argument("seeds[" + std::to_string(i) + "]: seed " + std::to_string(s) + " is listed twice");
      study.seeds.push_back(s);
    }
  } else {
    study.seeds = {1};
  }

  const auto groups = ParseGroups(root, study.varied_keys);
  // Every grid group sets each grid key, so an override of one is dead (a
  // `cases:` entry that omits a key keeps the override: its documented use).
  for (const auto& o : overrides)
    if (root["grid"] && std::find(study.varied_keys.begin(), study.varied_keys.end(), o.key) != study.varied_keys.end())
      throw std::invalid_argument("overrides." + o.key + ": the key is also varied by grid, which sets it in every "
                                  "case; drop one of them");
  const std::size_t seeded = std::count_if(study.methods.begin(), study.methods.end(), [](const StudyMethod& m) { return m.Seeded(); });
  const std::size_t per_group = seeded * study.seeds.size() + (study.methods.size() - seeded);
  if (groups.size() * per_group > kMaxStudyCases)
    throw std::invalid_argument("study: " + std::to_string(groups.size()) + " groups x " + std::to_string(per_group) +
                                " cases per group, more than the limit of " + std::to_string(kMaxStudyCases) +
                                " cases; split it into several studies");
  std::set<std::string> ids;
  for (size_t g = 0; g < groups.size(); ++g) {
    StudyGroup group{GroupId(groups[g]), {}};
    for (const auto& s : groups[g]) group.settings.push_back({s.key, s.text});
    const std::string where = (root["grid"] ? std::string("grid (") : std::string("cases[" + std::to_string(g) + "] (")) +
                              group.id + "): ";
    YAML::Node config = YAML::Clone(base);
    for (const auto& s : overrides)
      if (!IsArmKey(s.key)) SetDotted(config, s.key, s.value(), "overrides." + s.key);
    for (const auto& s : groups[g])
      if (!IsArmKey(s.key) && !s.text.empty()) SetDotted(config, s.key, s.value(), where + s.key);
    YAML::Emitter emitter;
    emitter << config;
    const std::string config_yaml = std::string(emitter.c_str()) + "\n";
    std::vector<Setting> arm = overrides;
    for (const auto& s : groups[g]) arm.push_back(s);  // the grid's value wins over the override
    std::reverse(arm.begin(), arm.end());
    const auto length = ArmValue(arm, "link_length_m", false, where);
    const auto mass = ArmValue(arm, "link_mass_kg", false, where);
    const auto payload = ArmValue(arm, "payload_kg", true, where);
    SimulationConfig parsed;
    try {
      parsed = ParseSimulationConfig(config_yaml, "study " + source + " " + group.id);
      ApplyArmOverrides(parsed, length, mass, payload);
      ValidateSimulationConfig(parsed);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(where + e.what());
    }
    if (parsed.controller != ControllerType::kCascadedPid)
      throw std::invalid_argument(where + "controller.type: a study tunes the cascaded PID; 'none' has no gains");

    for (size_t mi = 0; mi < study.methods.size(); ++mi) {
      const StudyMethod& m = study.methods[mi];
      const std::string mp = "methods[" + std::to_string(mi) + "]." + ToString(m.kind);
      std::int64_t budget = 1;
      if (m.kind == StudyMethodKind::kNsga2) budget = NsgaBudget(parsed, m);
      if (m.kind == StudyMethodKind::kNlopt || m.kind == StudyMethodKind::kIpopt) {
        budget = m.budget ? m.budget : NsgaBudget(parsed, *first_nsga);
        const int objectives = MakeTuningProblem(parsed).NumObjectives();
        if (objectives != 2)
          throw std::invalid_argument(where + mp + ": the epsilon sweep traces a two-objective front; the tuning has " +
                                      std::to_string(objectives) + " soft goals (tuning.objectives / tuning.goals)");
        if (budget < 2 * (m.epsilons + 2))
          throw std::invalid_argument(where + mp + ".budget: expected >= 2 (epsilons + 2) = " +
                                      std::to_string(2 * (m.epsilons + 2)) + " simulations, got " + std::to_string(budget));
      }
      if (g == 0) study.method_budgets.push_back(budget);
      const std::vector<std::uint64_t> seeds = m.Seeded() ? study.seeds : std::vector<std::uint64_t>{0};
      for (std::uint64_t seed : seeds) {
        StudyCase c;
        c.group = static_cast<int>(g);
        c.method = static_cast<int>(mi);
        c.seed = seed;
        c.id = group.id + "__" + m.label + (m.Seeded() ? "__seed=" + std::to_string(seed) : "");
        if (!ids.insert(c.id).second)
          throw std::invalid_argument(where + "two cases get the id '" + c.id + "'; their values differ only in characters outside [A-Za-z0-9.+-]");
        c.config_yaml = config_yaml;
        c.link_length_m = length;
        c.link_mass_kg = mass;
        c.payload_kg = payload;
        c.config = parsed;
        if (seed) c.config.tuning.nsga2.seed = seed;
        if (m.population) c.config.tuning.nsga2.population_size = *m.population;
        if (m.generations) c.config.tuning.nsga2.generations = *m.generations;
        if (!m.initial_population.empty()) {
          c.config.tuning.initial_population = m.initial_population;
          CheckInitialPopulation(c.config, "methods[" + std::to_string(mi) + "].nsga2.initial_population");
        }
        nlohmann::json settings = nlohmann::json::object();
        for (const auto& s : group.settings) settings[s.first] = s.second;
        nlohmann::json arm_json = nlohmann::json::object();
        if (length) arm_json["link_length_m"] = *length;
        if (mass) arm_json["link_mass_kg"] = *mass;
        if (payload) arm_json["payload_kg"] = *payload;
        c.spec = {{"settings", settings}, {"method", m.Json()},     {"seed", seed},
                  {"config_yaml", config_yaml}, {"arm_overrides", arm_json}, {"simulation_budget", budget}};
        study.cases.push_back(std::move(c));
      }
    }
    study.groups.push_back(std::move(group));
  }
  return study;
}

Study LoadStudy(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw std::invalid_argument("study file '" + path.string() + "' does not exist");
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return ParseStudy(text.str(), path.parent_path(), path.filename().string());
}

}  // namespace sera::toolbox
