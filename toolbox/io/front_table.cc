#include "sera/toolbox/io/front_table.h"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "sera/toolbox/io/atomic_file.h"
#include "sera/tuning/pid_gains.h"

namespace sera::toolbox {
namespace {

// RFC 4180 cells: commas split, double quotes quote.
std::vector<std::string> SplitCsvLine(const std::string& line) {
  std::vector<std::string> cells(1);
  bool quoted = false;
  for (size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') cells.back() += '"', ++i;
      else if (c == '"') quoted = false;
      else cells.back() += c;
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      cells.emplace_back();
    } else if (c != '\r') {
      cells.back() += c;
    }
  }
  return cells;
}

}  // namespace

int FrontTable::Column(const std::string& name) const {
  for (size_t i = 0; i < header.size(); ++i)
    if (header[i] == name) return static_cast<int>(i);
  return -1;
}

const std::string& FrontTable::Cell(int row, const std::string& name) const {
  const int c = Column(name);
  if (c < 0) throw std::invalid_argument(path + ": no column '" + name + "'");
  return rows.at(row).at(c);
}

std::optional<double> FrontTable::Number(int row, const std::string& name) const {
  const std::string& cell = Cell(row, name);
  if (cell.empty()) return std::nullopt;
  char* end = nullptr;
  const double v = std::strtod(cell.c_str(), &end);
  if (end == cell.c_str() || *end != '\0')
    throw std::invalid_argument(path + ": row " + std::to_string(row) + ", column '" + name + "': expected a number, got '" +
                                cell + "'");
  return v;
}

Eigen::MatrixXd FrontTable::Gains(int num_links) const {
  const auto names = tuning::PidGains::GainNames(num_links);
  Eigen::MatrixXd gains(names.size(), num_rows());
  for (size_t i = 0; i < names.size(); ++i) {
    if (Column(names[i]) < 0)
      throw std::invalid_argument(path + ": no gain column '" + names[i] + "' (was it written for another arm?)");
    for (int r = 0; r < num_rows(); ++r) {
      const auto v = Number(r, names[i]);
      if (!v || !std::isfinite(*v))
        throw std::invalid_argument(path + ": row " + std::to_string(r) + " has no finite value for '" + names[i] + "'");
      gains(i, r) = *v;
    }
  }
  return gains;
}

FrontTable ReadFrontTable(const std::string& path) {
  std::istringstream in(ReadInputFile(path, ""));
  FrontTable t;
  t.path = path;
  std::string line;
  if (!std::getline(in, line)) throw std::invalid_argument(path + ": empty file, expected a header line");
  t.header = SplitCsvLine(line);
  int number = 1;
  while (std::getline(in, line)) {
    ++number;
    if (line.empty() || line == "\r") continue;
    auto cells = SplitCsvLine(line);
    if (cells.size() != t.header.size())
      throw std::invalid_argument(path + ":" + std::to_string(number) + ": expected " + std::to_string(t.header.size()) +
                                  " cells, got " + std::to_string(cells.size()));
    t.rows.push_back(std::move(cells));
  }
  return t;
}

}  // namespace sera::toolbox
