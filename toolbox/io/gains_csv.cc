#include "sera/toolbox/io/gains_csv.h"

#include <filesystem>
#include <stdexcept>
#include <vector>

#include "sera/toolbox/io/atomic_file.h"
#include "sera/toolbox/io/csv_table.h"

namespace sera::toolbox {
namespace {

constexpr int kMaxLinks = 32;

// The number of links whose joint gains the header holds (0 when none).
int LinksInHeader(const std::vector<std::string>& header) {
  int links = 0;
  for (int n = 1; n <= kMaxLinks; ++n) {
    const std::string suffix = "eta" + std::to_string(n);
    for (const std::string& h : header) {
      if (h == "kp_" + suffix || h == "ki_" + suffix || h == "kd_" + suffix) links = n;
    }
  }
  return links;
}

}  // namespace

tuning::PidGains ReadGainsCsv(const std::string& path, int row, int num_links) {
  if (row < 0) throw std::invalid_argument("--row: expected >= 0, got " + std::to_string(row));
  const std::string text = ReadInputFile(path, "--gains");
  const CsvData csv = ParseCsv(text, path);
  const int links = LinksInHeader(csv.header);
  if (links != num_links) {
    throw std::invalid_argument(path + ": holds joint gains for " + std::to_string(links) + " link(s), the arm has " +
                                std::to_string(num_links));
  }
  const auto names = tuning::PidGains::GainNames(num_links);
  std::vector<std::size_t> columns;
  for (const auto& name : names) {
    std::size_t found = csv.header.size();
    for (std::size_t c = 0; c < csv.header.size(); ++c) {
      if (csv.header[c] == name) found = c;
    }
    if (found == csv.header.size()) throw std::invalid_argument(path + ": header lacks the column '" + name + "'");
    columns.push_back(found);
  }
  if (row >= static_cast<int>(csv.rows.size())) {
    throw std::invalid_argument("--row: " + path + " has " + std::to_string(csv.rows.size()) + " gain rows, row " +
                                std::to_string(row) + " does not exist");
  }
  const auto& cells = csv.rows[static_cast<std::size_t>(row)];
  const int line = csv.row_lines[static_cast<std::size_t>(row)];
  Eigen::VectorXd v(static_cast<Eigen::Index>(names.size()));
  for (std::size_t i = 0; i < names.size(); ++i) {
    const std::string& cell = cells[columns[i]];
    const std::optional<double> value = ParseCsvNumber(cell);
    if (!value) {
      throw std::invalid_argument(path + ":" + std::to_string(line) + ": column '" + names[i] +
                                  "' is not a finite decimal number ('" + cell + "')");
    }
    v[static_cast<Eigen::Index>(i)] = *value;
  }
  auto gains = tuning::PidGains::FromVector(v);
  gains.Validate();
  return gains;
}

tuning::PidGains ResolveGains(const std::string& name_or_path, std::optional<int> row, int num_links) {
  for (const auto& name : tuning::PidGains::BuiltInNames()) {
    if (name == name_or_path) {
      if (row) throw std::invalid_argument("--row: only with a gains CSV file, not with the named set '" + name + "'");
      return tuning::PidGains::Named(name, num_links);
    }
  }
  if (std::filesystem::exists(name_or_path)) return ReadGainsCsv(name_or_path, row.value_or(0), num_links);
  if (name_or_path.find('/') != std::string::npos || name_or_path.find('.') != std::string::npos) {
    throw std::invalid_argument("--gains: file '" + name_or_path + "' does not exist");
  }
  std::string names;
  for (const auto& name : tuning::PidGains::BuiltInNames()) names += (names.empty() ? "" : "|") + name;
  throw std::invalid_argument("--gains: '" + name_or_path + "' is neither a gain set (" + names +
                              ") nor an existing CSV file");
}

}  // namespace sera::toolbox
