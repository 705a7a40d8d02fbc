#include "sera/tuning/pid_gains.h"

#include <cmath>
#include <map>
#include <stdexcept>

namespace sera::tuning {
namespace {

struct SeedSet {
  PidTriple position[3];
  PidTriple attitude[3];
  PidTriple joint[3];
};

// Tables 5.3 (sets 1–4) and 5.5 (sets 5–6) of the seed.
const std::map<std::string, SeedSet>& SeedSets() {
  static const std::map<std::string, SeedSet> sets = {
      {"set1", {{{8, 0, 2}, {8, 0, 2}, {8, 0, 2}}, {{10, 0, 2}, {10, 0, 2}, {10, 0, 2}},
                {{1, 0, 2}, {1, 0, 2}, {1, 0, 2}}}},
      {"set2", {{{8, 0, 2}, {8, 0, 2}, {8, 0, 2}}, {{10, 0, 2}, {10, 0, 2}, {10, 0, 2}},
                {{15, 0, 3}, {15, 0, 3}, {15, 0, 3}}}},
      {"set3", {{{2, 0, 2}, {2, 0, 2}, {2, 0, 2}}, {{10, 0, 2}, {10, 0, 2}, {10, 0, 2}},
                {{1, 0, 2}, {1, 0, 2}, {1, 0, 2}}}},
      {"set4", {{{2, 0, 2}, {2, 0, 2}, {2, 0, 2}}, {{10, 0, 2}, {10, 0, 2}, {10, 0, 2}},
                {{15, 0, 3}, {15, 0, 3}, {15, 0, 3}}}},
      {"set5", {{{13.15, 0.07, 2.94}, {11.38, 0.03, 3.25}, {18.46, 0.06, 3.99}},
                {{26.82, 0.09, 5.01}, {29.10, 0.11, 5.18}, {32.86, 0.09, 6.20}},
                {{20.34, 0.01, 9.54}, {19.42, 0.01, 8.98}, {19.98, 0.01, 9.06}}}},
      {"set6", {{{15.84, 0.06, 3.02}, {13.62, 0.04, 4.01}, {20.06, 0.03, 4.49}},
                {{25.53, 0.07, 3.41}, {28.61, 0.06, 3.93}, {29.84, 0.05, 4.07}},
                {{24.58, 0.01, 15.54}, {21.67, 0.01, 13.45}, {23.12, 0.01, 13.33}}}},
  };
  return sets;
}

}  // namespace

std::vector<std::string> PidGains::VariableNames(int num_links) {
  std::vector<std::string> names = {"x", "y", "z", "phi", "theta", "psi"};
  for (int i = 1; i <= num_links; ++i) names.push_back("eta" + std::to_string(i));
  return names;
}

std::vector<std::string> PidGains::GainNames(int num_links) {
  std::vector<std::string> names;
  for (const auto& v : VariableNames(num_links)) {
    names.push_back("kp_" + v);
    names.push_back("ki_" + v);
    names.push_back("kd_" + v);
  }
  return names;
}

std::vector<std::string> PidGains::BuiltInNames() {
  std::vector<std::string> names;
  for (const auto& [name, set] : SeedSets()) names.push_back(name);
  return names;
}

PidGains PidGains::Named(const std::string& name, int num_links) {
  const auto it = SeedSets().find(name);
  if (it == SeedSets().end()) {
    std::string allowed;
    for (const auto& n : BuiltInNames()) allowed += (allowed.empty() ? "" : "|") + n;
    throw std::invalid_argument("gains: unknown gain set '" + name + "', expected " + allowed +
                                " or a CSV file");
  }
  const SeedSet& set = it->second;
  std::vector<PidTriple> triples(set.position, set.position + 3);
  triples.insert(triples.end(), set.attitude, set.attitude + 3);
  for (int i = 0; i < num_links; ++i) triples.push_back(set.joint[i < 3 ? i : 2]);
  return PidGains(std::move(triples));
}

Eigen::VectorXd PidGains::ToVector() const {
  Eigen::VectorXd v(3 * num_variables());
  for (int i = 0; i < num_variables(); ++i) {
    v[3 * i] = triples_[i].kp;
    v[3 * i + 1] = triples_[i].ki;
    v[3 * i + 2] = triples_[i].kd;
  }
  return v;
}

PidGains PidGains::FromVector(const Eigen::VectorXd& v) {
  if (v.size() % 3 != 0 || v.size() < 21) {
    throw std::invalid_argument("gains: expected 3 x (6 + n) values for an arm of n >= 1 links (21, 24, 27, ...; "
                                "27 for the default's 3 links), got " + std::to_string(v.size()));
  }
  std::vector<PidTriple> triples(v.size() / 3);
  for (size_t i = 0; i < triples.size(); ++i) triples[i] = {v[3 * i], v[3 * i + 1], v[3 * i + 2]};
  return PidGains(std::move(triples));
}

void PidGains::Validate() const {
  const auto names = GainNames(num_links());
  const Eigen::VectorXd v = ToVector();
  for (int i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v[i]) || v[i] < 0.0) {
      throw std::invalid_argument("gains." + names[i] + ": expected a finite value >= 0, got " +
                                  std::to_string(v[i]));
    }
  }
}

}  // namespace sera::tuning
