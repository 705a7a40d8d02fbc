#pragma once
// `sera report` as a library job: the HTML report of a run folder, built in
// one step (BuildRunReport reads the folder, checks every file it uses and,
// for a tune, re-flies the front to draw each row's responses) and written in
// another (WriteRunReport, atomically). It dispatches on what the folder
// holds: a tune (summary.json with "command": "tune"), a study case (case.json;
// its tune/ when NSGA-II ran it), a compare (compare.json), a study
// (study.json), an analysis (analysis.json) or a validation (validation.csv).
//
//   RunReportSettings settings;
//   const RunReport report = BuildRunReport("runs/tune-1", settings, std::cerr);
//   WriteRunReport(report, "runs/tune-1/report.html");
//
// A missing or damaged file (pareto.csv with a wrong number of cells or a
// cell that is not a number, JSON that does not parse, a changed file whose
// digest summary.json records) throws std::invalid_argument naming the file.

#include <filesystem>
#include <iosfwd>
#include <string>
#include <vector>

namespace sera::toolbox {

struct RunReportSettings {
  int threads = 0;  ///< OpenMP threads for the tune's re-flight (0: all cores)
  /// Points kept per response curve (the flights are downsampled to it).
  int max_samples = 200;
  /// Report a tune folder whose config.yaml or pareto.csv changed after sera
  /// tune wrote them (a warning instead of a refusal).
  bool accept_modified = false;
  /// The command line that asked for the report, for the page ("" : none).
  std::string command_line;
};

/// What the report costs to make: the tune's re-flight.
struct ReportReflight {
  int rows = 0;                ///< front rows re-flown
  int flights = 0;             ///< rows x plants
  int lanes = 0;               ///< SIMD lanes per batch (0: one at a time)
  int threads = 0;
  double wall_time_s = 0.0;
  /// Largest |re-flown - stored| / max(1, |stored|) over the objectives of
  /// the rows that fly (0 when the flights reproduce pareto.csv).
  double max_objective_difference = 0.0;
};

struct RunReport {
  std::string kind;  ///< tune, compare, study, analysis, validation
  std::string html;  ///< the whole page
  std::filesystem::path run_dir;
  ReportReflight reflight;  ///< rows == 0 when nothing was flown
  std::vector<std::string> notes;  ///< what the page says it left out
};

/// Reads `run_dir` and builds its page. Warnings (a modified folder accepted,
/// a PNG too large to inline) go to `warnings`. Throws std::invalid_argument
/// naming the file for a folder sera did not write or a damaged file.
RunReport BuildRunReport(const std::filesystem::path& run_dir, const RunReportSettings& settings,
                         std::ostream& warnings);

/// The default output: RUN_DIR/report.html.
std::filesystem::path DefaultReportPath(const std::filesystem::path& run_dir);

/// Writes the page to `out` atomically (a crash leaves the old file or the
/// whole new one).
void WriteRunReport(const RunReport& report, const std::filesystem::path& out);

}  // namespace sera::toolbox
