#pragma once
// What the pages of sera report share inside toolbox/report/: checked reads
// of a run folder's files (each failure an std::invalid_argument naming the
// file, and the line and column of a bad cell) and the page header.

#include <cstddef>
#include <filesystem>
#include <iosfwd>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sera/toolbox/io/front_table.h"
#include "sera/toolbox/report/run_report.h"

namespace sera::toolbox::report_detail {

/// PNGs larger than this are left out of a page (with a warning).
inline constexpr std::size_t kMaxInlineImageBytes = std::size_t{2} << 20;

std::string ReadRequiredFile(const std::filesystem::path& path);
nlohmann::json ReadRequiredJson(const std::filesystem::path& path);
/// A CSV whose every line has the header's number of cells, with `required_columns`.
FrontTable ReadCheckedCsv(const std::filesystem::path& path, const std::vector<std::string>& required_columns);
/// Every cell of `columns` (those present) is a number (or empty, when allowed).
void CheckNumbers(const FrontTable& t, const std::vector<std::string>& columns, bool allow_empty);
/// {"columns": header, "rows": cells}.
nlohmann::json CsvJson(const FrontTable& t);
/// images[file name] = a data: URL of `png`, when it exists, is a PNG and is small enough.
void AddImage(nlohmann::json& images, const std::filesystem::path& png, std::ostream& warnings);
/// The page's "meta" block.
nlohmann::json Meta(const std::filesystem::path& dir, const std::string& title, const std::string& command,
                    const RunReportSettings& settings);
/// `v` to 4 significant digits (a smaller page; the plots cannot show more).
double Decimate(double v);
/// analysis.json, checked: an object; closed_loop_stable a bool, spectral_radius
/// and the loops' margins numbers (or null) where present.
nlohmann::json ReadAnalysisJson(const std::filesystem::path& path);
/// validation.csv, checked: row, scenario, meets_hard_goals, within_rotor_limits, numbers elsewhere.
FrontTable ReadValidationCsv(const std::filesystem::path& path);

/// The page of a tune folder; `context` (e.g. "study case <id>") heads it when not empty.
RunReport TuneReport(const std::filesystem::path& dir, const RunReportSettings& settings, std::ostream& warnings,
                     const std::string& context);

}  // namespace sera::toolbox::report_detail
