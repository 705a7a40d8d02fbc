#include "toolbox/csv_table.h"

#include <charconv>
#include <cmath>
#include <stdexcept>

#include "toolbox/atomic_file.h"

namespace sera::toolbox {
namespace {

std::string Quote(const std::string& cell) {
  if (cell.find_first_of(",\"\n\r") == std::string::npos) return cell;
  std::string quoted = "\"";
  for (char c : cell) {
    if (c == '"') quoted += '"';
    quoted += c;
  }
  return quoted + "\"";
}

void AppendLine(const std::vector<std::string>& cells, std::string* out) {
  for (std::size_t k = 0; k < cells.size(); ++k) {
    if (k > 0) *out += ',';
    *out += Quote(cells[k]);
  }
  *out += '\n';
}

}  // namespace

std::string FormatDouble(double value) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  return std::string(buffer, result.ptr);
}

CsvTable::CsvTable(std::vector<std::string> header) : header_(std::move(header)) {}

void CsvTable::AddRow(std::vector<std::string> cells) {
  if (cells.size() != header_.size()) {
    throw std::invalid_argument("CSV row: expected " + std::to_string(header_.size()) +
                                " cells (one per column), got " + std::to_string(cells.size()));
  }
  rows_.push_back(std::move(cells));
}

void CsvTable::AddRow(const std::vector<double>& values) {
  std::vector<std::string> cells;
  cells.reserve(values.size());
  for (double v : values) cells.push_back(FormatDouble(v));
  AddRow(std::move(cells));
}

std::string CsvTable::ToString() const {
  std::string out;
  AppendLine(header_, &out);
  for (const auto& row : rows_) AppendLine(row, &out);
  return out;
}

void CsvTable::Write(const std::filesystem::path& path) const { ReplaceFileAtomically(path, ToString()); }

CsvTable ObjectivesTable(const std::vector<solvers::Solution>& solutions,
                         std::vector<std::string> names) {
  const std::size_t m = solutions.empty() ? names.size() : static_cast<std::size_t>(solutions[0].f.size());
  if (names.empty()) {
    for (std::size_t i = 0; i < m; ++i) {
      std::string name = "f";  // built in two steps: GCC 12 -Wrestrict false positive
      name += std::to_string(i + 1);
      names.push_back(std::move(name));
    }
  }
  CsvTable table(std::move(names));
  for (const solvers::Solution& solution : solutions) {
    table.AddRow(std::vector<double>(solution.f.data(), solution.f.data() + solution.f.size()));
  }
  return table;
}

}  // namespace sera::toolbox
