#pragma once
// Writing result tables (fronts, Pareto sets) as CSV with round-trip numbers.

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "sera/solvers/solver.h"

namespace sera::toolbox {

/// The shortest decimal text that reads back as exactly the same double
/// (std::to_chars), so CSV files compare byte for byte between runs that
/// produced identical numbers; "nan", "inf" and "-inf" for the rest.
std::string FormatDouble(double value);

/// CsvTable collects a header and rows of cells and writes them as RFC 4180
/// CSV (cells with a comma, quote or newline are quoted), replacing the
/// target file atomically. Use it for every table the toolbox writes (front
/// CSVs, `pareto.csv` of `sera tune` with gain, objective and status columns).
///
///   CsvTable table({"f1", "f2"});
///   table.AddRow(std::vector<double>{0.5, 0.29});
///   table.Write("out/front.csv");
class CsvTable {
 public:
  explicit CsvTable(std::vector<std::string> header);

  /// Adds a row of ready-made cells; throws std::invalid_argument when the
  /// row does not have one cell per header column.
  void AddRow(std::vector<std::string> cells);
  /// Adds a row of numbers formatted with FormatDouble.
  void AddRow(const std::vector<double>& values);

  int num_rows() const { return static_cast<int>(rows_.size()); }
  std::string ToString() const;
  /// Writes ToString() through ReplaceFileAtomically.
  void Write(const std::filesystem::path& path) const;

 private:
  std::vector<std::string> header_;
  std::vector<std::vector<std::string>> rows_;
};

/// A CSV text read back the way CsvTable writes it (RFC 4180): an optional
/// UTF-8 byte-order mark, LF or CRLF line ends, cells in double quotes
/// (with "" for a quote, commas and line breaks inside), every row exactly
/// as wide as the header, no duplicate header names, no NUL byte; blank
/// lines are skipped. Errors are std::invalid_argument "<source>:<line>: ...".
struct CsvData {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  std::vector<int> row_lines;  ///< the line each row starts on (1-based)
};
CsvData ParseCsv(std::string_view text, const std::string& source);

/// A CSV cell as a finite double, parsed strictly: an optional sign, decimal
/// digits, point and exponent, nothing else (no hex, no "inf", no trailing
/// text); spaces around it are allowed. std::nullopt otherwise.
std::optional<double> ParseCsvNumber(std::string_view cell);

/// The objectives of solutions as a table with columns names (f1..fm when
/// names is empty), one row per solution, in the given order.
CsvTable ObjectivesTable(const std::vector<solvers::Solution>& solutions,
                         std::vector<std::string> names = {});

}  // namespace sera::toolbox
