#include "toolbox/gains_csv.h"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace sera::toolbox {
namespace {

std::vector<std::string> SplitCsvLine(const std::string& line) {
  std::vector<std::string> cells;
  std::string cell;
  std::stringstream stream(line);
  while (std::getline(stream, cell, ',')) {
    while (!cell.empty() && (cell.back() == '\r' || cell.back() == ' ')) cell.pop_back();
    while (!cell.empty() && cell.front() == ' ') cell.erase(cell.begin());
    cells.push_back(cell);
  }
  if (!line.empty() && line.back() == ',') cells.push_back("");
  return cells;
}

}  // namespace

tuning::PidGains ReadGainsCsv(const std::string& path, int row, int num_links) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument("--gains: cannot read '" + path + "'");
  std::string line;
  if (!std::getline(in, line)) throw std::invalid_argument(path + ": empty file, expected a header line");
  const auto header = SplitCsvLine(line);
  const auto names = tuning::PidGains::GainNames(num_links);
  std::vector<int> columns;
  for (const auto& name : names) {
    int found = -1;
    for (size_t c = 0; c < header.size(); ++c)
      if (header[c] == name) found = static_cast<int>(c);
    if (found < 0) throw std::invalid_argument(path + ": header lacks the column '" + name + "'");
    columns.push_back(found);
  }
  if (row < 0) throw std::invalid_argument("--row: expected >= 0, got " + std::to_string(row));
  int data_row = -1, line_number = 1;
  while (std::getline(in, line)) {
    ++line_number;
    if (line.empty() || line == "\r") continue;
    if (++data_row < row) continue;
    const auto cells = SplitCsvLine(line);
    Eigen::VectorXd v(names.size());
    for (size_t i = 0; i < names.size(); ++i) {
      const int c = columns[i];
      char* end = nullptr;
      const std::string cell = c < static_cast<int>(cells.size()) ? cells[c] : "";
      const double value = std::strtod(cell.c_str(), &end);
      if (cell.empty() || *end != '\0' || !std::isfinite(value))
        throw std::invalid_argument(path + ":" + std::to_string(line_number) + ": column '" + names[i] +
                                    "' is not a number ('" + cell + "')");
      v[i] = value;
    }
    auto gains = tuning::PidGains::FromVector(v);
    gains.Validate();
    return gains;
  }
  throw std::invalid_argument("--row: " + path + " has " + std::to_string(data_row + 1) +
                              " gain rows, row " + std::to_string(row) + " does not exist");
}

tuning::PidGains ResolveGains(const std::string& name_or_path, int row, int num_links) {
  for (const auto& name : tuning::PidGains::BuiltInNames())
    if (name == name_or_path) return tuning::PidGains::Named(name, num_links);
  if (std::filesystem::exists(name_or_path)) return ReadGainsCsv(name_or_path, row, num_links);
  return tuning::PidGains::Named(name_or_path, num_links);  // throws with the allowed names
}

}  // namespace sera::toolbox
