#pragma once
// One session of `sera study` (serial, or one MPI rank of sera-study-mpi):
// the steps the command and the MPI executable share, and the progress line.

#include <filesystem>
#include <ostream>
#include <string>

#include "sera/toolbox/study/study_aggregate.h"
#include "sera/toolbox/study/study_file.h"
#include "sera/toolbox/study/study_runner.h"

namespace sera::toolbox {

struct StudyArgs {
  std::string study_path;
  std::string out;        ///< empty: runs/<study name>
  bool resume = false;
  int threads = 0;        ///< per case
  bool progress = false;  ///< progress lines even when stderr is not a terminal
  bool quiet = false;
};

/// The study folder: args.out, or runs/<name>.
std::filesystem::path StudyFolder(const StudyArgs& args, const Study& study);

/// Checks --threads; throws std::invalid_argument naming it.
void ValidateStudyArgs(const StudyArgs& args);

/// StudyProgressPrinter writes one line per finished case, e.g.
///   "[rank 1] case 7 done (5 this session, 2 skipped, 1 failed, 20 left)  <id>  ok  front 9  780 sim  12.3 s  ETA 4 min"
class StudyProgressPrinter final : public StudyObserver {
 public:
  StudyProgressPrinter(std::ostream& out, std::string prefix) : out_(out), prefix_(std::move(prefix)) {}
  void OnCaseFinished(const StudyCase& c, const CaseOutcome& outcome, const StudyProgress& progress) override;

 private:
  std::ostream& out_;
  std::string prefix_;
};

/// "12 s", "4.2 min", "1.5 h".
std::string FormatDuration(double seconds);

/// The short account `sera study` prints after aggregating.
void PrintStudyResult(const Study& study, const std::filesystem::path& out, const StudyRunStats& stats,
                      const AggregateResult& result, std::ostream& os);

}  // namespace sera::toolbox
