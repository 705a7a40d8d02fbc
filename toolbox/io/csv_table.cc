#include "sera/toolbox/io/csv_table.h"

#include <charconv>
#include <cmath>
#include <stdexcept>

#include "sera/toolbox/io/atomic_file.h"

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

CsvData ParseCsv(std::string_view text, const std::string& source) {
  if (text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);
  CsvData data;
  std::vector<std::vector<std::string>> records;
  std::vector<int> lines;
  std::vector<std::string> record;
  std::string cell;
  bool quoted_cell = false;  // the current cell was quoted
  int line = 1, record_line = 1;
  auto fail = [&](int at, const std::string& what) -> void {
    throw std::invalid_argument(source + ":" + std::to_string(at) + ": " + what);
  };
  auto end_record = [&] {
    record.push_back(cell);
    const bool blank = record.size() == 1 && record[0].empty() && !quoted_cell;
    if (!blank) {
      records.push_back(std::move(record));
      lines.push_back(record_line);
    }
    record.clear();
    cell.clear();
    quoted_cell = false;
  };
  std::size_t k = 0;
  const std::size_t n = text.size();
  while (k < n) {
    const char c = text[k];
    if (c == '\0') fail(line, "NUL byte in the file (not a text CSV)");
    if (c == '"' && cell.empty() && !quoted_cell) {
      // A quoted cell: up to the closing quote, "" standing for one quote.
      quoted_cell = true;
      const int opened = line;
      ++k;
      for (;;) {
        if (k >= n) fail(opened, "quoted cell never closed");
        const char q = text[k];
        if (q == '\0') fail(line, "NUL byte in the file (not a text CSV)");
        if (q == '"') {
          if (k + 1 < n && text[k + 1] == '"') {
            cell += '"';
            k += 2;
            continue;
          }
          ++k;
          break;
        }
        if (q == '\n') ++line;
        cell += q;
        ++k;
      }
      if (k < n && text[k] != ',' && text[k] != '\n' && !(text[k] == '\r' && k + 1 < n && text[k + 1] == '\n') &&
          text[k] != '\r') {
        fail(line, "text after the closing quote of a cell");
      }
      continue;
    }
    if (c == '"') fail(line, "a quote inside an unquoted cell (quote the whole cell and double the quote)");
    if (c == ',') {
      if (quoted_cell) {
        record.push_back(cell);
        cell.clear();
        quoted_cell = false;
      } else {
        record.push_back(cell);
        cell.clear();
      }
      ++k;
      continue;
    }
    if (c == '\r' && k + 1 < n && text[k + 1] == '\n') ++k;
    if (c == '\n' || c == '\r') {
      end_record();
      ++line;
      ++k;
      record_line = line;
      continue;
    }
    if (quoted_cell) fail(line, "text after the closing quote of a cell");
    cell += c;
    ++k;
  }
  if (!cell.empty() || !record.empty() || quoted_cell) end_record();
  if (records.empty()) throw std::invalid_argument(source + ": empty file, expected a header line");
  data.header = std::move(records[0]);
  // Column names without the blanks of a ", "-separated header (numbers are
  // trimmed the same way by ParseCsvNumber).
  for (std::string& name : data.header) {
    const std::size_t first = name.find_first_not_of(" \t");
    const std::size_t last = name.find_last_not_of(" \t");
    name = first == std::string::npos ? std::string() : name.substr(first, last - first + 1);
  }
  for (std::size_t a = 0; a < data.header.size(); ++a) {
    for (std::size_t b = 0; b < a; ++b) {
      if (data.header[a] == data.header[b]) fail(lines[0], "column '" + data.header[a] + "' appears twice in the header");
    }
  }
  for (std::size_t r = 1; r < records.size(); ++r) {
    if (records[r].size() != data.header.size()) {
      fail(lines[r], "row has " + std::to_string(records[r].size()) + " cells, the header has " +
                         std::to_string(data.header.size()));
    }
    data.rows.push_back(std::move(records[r]));
    data.row_lines.push_back(lines[r]);
  }
  return data;
}

std::optional<double> ParseCsvNumber(std::string_view cell) {
  while (!cell.empty() && (cell.front() == ' ' || cell.front() == '\t')) cell.remove_prefix(1);
  while (!cell.empty() && (cell.back() == ' ' || cell.back() == '\t')) cell.remove_suffix(1);
  if (!cell.empty() && cell.front() == '+') cell.remove_prefix(1);
  if (cell.empty() || cell.front() == '+') return std::nullopt;
  // from_chars would read "inf" and "nan": allow only digits, sign, point, exponent.
  if (cell.find_first_not_of("0123456789.eE+-") != std::string_view::npos) return std::nullopt;
  double value = 0.0;
  const auto [end, error] = std::from_chars(cell.data(), cell.data() + cell.size(), value);
  if (error != std::errc() || end != cell.data() + cell.size() || !std::isfinite(value)) return std::nullopt;
  return value;
}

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
