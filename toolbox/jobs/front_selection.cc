#include "sera/toolbox/jobs/front_selection.h"

#include <cmath>
#include <cstdlib>
#include <limits>
#include <stdexcept>

#include <Eigen/Core>

#include "sera/solvers/indicators.h"

namespace sera::toolbox {
namespace {

void RequireColumn(const FrontTable& front, const std::string& column, const std::string& field) {
  if (front.Column(column) >= 0) return;
  std::string list;
  for (const auto& h : front.header) list += (list.empty() ? "" : ", ") + h;
  throw std::invalid_argument(field + ": unknown column '" + column + "' in " + front.path + "; expected one of " + list);
}

bool Meets(const Requirement& r, double v) {
  if (r.op == "<=") return v <= r.bound;
  if (r.op == ">=") return v >= r.bound;
  if (r.op == "<") return v < r.bound;
  return v > r.bound;
}

bool Flies(const FrontTable& front, int row) {
  return front.Column("status") < 0 || front.Cell(row, "status") == "completed";
}

}  // namespace

Requirement ParseRequirement(const std::string& text) {
  for (const char* op : {"<=", ">=", "<", ">"}) {
    const size_t at = text.find(op);
    if (at == std::string::npos || at == 0) continue;
    Requirement r;
    r.column = text.substr(0, at);
    r.op = op;
    r.text = text;
    const std::string value = text.substr(at + std::string(op).size());
    char* end = nullptr;
    r.bound = std::strtod(value.c_str(), &end);
    if (value.empty() || *end != '\0' || !std::isfinite(r.bound))
      throw std::invalid_argument("--require '" + text + "': expected COLUMN<=NUMBER (or >=, <, >)");
    return r;
  }
  throw std::invalid_argument("--require '" + text + "': expected COLUMN<=NUMBER (or >=, <, >)");
}

FrontSelection SelectFrontRow(const FrontTable& front, const std::vector<Requirement>& requirements,
                              const std::string& minimise, const std::vector<std::string>& knee_columns) {
  for (const auto& r : requirements) RequireColumn(front, r.column, "--require '" + r.text + "'");
  if (!minimise.empty()) RequireColumn(front, minimise, "--minimise");
  for (const auto& c : knee_columns) RequireColumn(front, c, "--knee");
  FrontSelection s;
  double nearest = std::numeric_limits<double>::infinity();
  for (int k = 0; k < front.num_rows(); ++k) {
    if (!Flies(front, k)) continue;
    double shortfall = 0.0;
    std::vector<RequirementMiss> misses;
    // A row whose objective is not a number cannot be ranked: it never
    // qualifies (a NaN would otherwise win every comparison it is not in).
    std::vector<std::string> ranked = knee_columns;
    if (!minimise.empty()) ranked.push_back(minimise);
    bool rankable = true;
    for (const auto& c : ranked) {
      const auto v = front.Number(k, c);
      rankable = rankable && v && std::isfinite(*v);
    }
    if (!rankable) {
      ++s.unrankable_rows;
      continue;
    }
    for (const auto& r : requirements) {
      const auto v = front.Number(k, r.column);
      if (v && Meets(r, *v)) continue;
      misses.push_back({r, v});
      shortfall += v ? std::abs(*v - r.bound) / std::max(std::abs(r.bound), 1e-12) : 1e6;
    }
    if (misses.empty()) {
      s.qualifying_rows.push_back(k);
    } else if (shortfall < nearest) {
      nearest = shortfall;
      s.nearest_row = k;
      s.nearest_misses = misses;
    }
  }
  if (s.qualifying_rows.empty()) return s;
  if (!minimise.empty()) {
    double best = std::numeric_limits<double>::infinity();
    for (int k : s.qualifying_rows) {
      const auto v = front.Number(k, minimise);
      if (v && *v < best) best = *v, s.row = k;
    }
    if (s.row < 0) s.row = s.qualifying_rows.front();
    return s;
  }
  if (knee_columns.size() < 2 || s.qualifying_rows.size() < 2) {
    s.row = s.qualifying_rows.front();
    return s;
  }
  Eigen::MatrixXd f(knee_columns.size(), s.qualifying_rows.size());
  for (size_t j = 0; j < s.qualifying_rows.size(); ++j)
    for (size_t i = 0; i < knee_columns.size(); ++i)
      f(i, j) = front.Number(s.qualifying_rows[j], knee_columns[i]).value_or(std::numeric_limits<double>::max());
  // The knee of the non-dominated qualifying rows.
  std::vector<int> kept;
  for (int j = 0; j < f.cols(); ++j) {
    bool dominated = false;
    for (int o = 0; o < f.cols() && !dominated; ++o)
      dominated = o != j && (f.col(o).array() <= f.col(j).array()).all() && (f.col(o).array() < f.col(j).array()).any();
    if (!dominated) kept.push_back(j);
  }
  Eigen::MatrixXd nd(f.rows(), kept.size());
  for (size_t j = 0; j < kept.size(); ++j) nd.col(j) = f.col(kept[j]);
  s.row = s.qualifying_rows[kept[nd.cols() >= 2 ? solvers::KneePointIndex(nd) : 0]];
  return s;
}

}  // namespace sera::toolbox
