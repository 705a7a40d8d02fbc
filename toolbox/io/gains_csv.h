#pragma once
// Gain sets as CSV: a header naming the 3 (6 + n) gains kp_x, ki_x, kd_x, ...,
// kd_etan (other columns ignored, in any order), one gain set per row. The
// tuner writes its Pareto front in this format (CsvTable), so a front row can
// be flown with `sera simulate --gains pareto.csv --row K`. The reader
// mirrors the writer (ParseCsv: RFC 4180 quoting, BOM, CRLF, rows as wide as
// the header, no duplicate columns) and parses numbers strictly.

#include <optional>
#include <string>

#include "sera/tuning/pid_gains.h"

namespace sera::toolbox {

/// Reads data row `row` (0-based, header excluded). Throws std::invalid_argument
/// naming the file, the line and the missing or malformed column; a file with
/// gains for another number of links than `num_links` is refused.
tuning::PidGains ReadGainsCsv(const std::string& path, int row, int num_links);

/// A set name (set1..set6) or a CSV path. `row` only with a CSV file (a row
/// given with a named set is refused); default row 0.
tuning::PidGains ResolveGains(const std::string& name_or_path, std::optional<int> row, int num_links);

}  // namespace sera::toolbox
