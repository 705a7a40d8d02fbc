#include "sera/toolbox/study/study_session.h"
#include "sera/solvers/thread_count.h"

#include <cstdio>
#include <stdexcept>

namespace sera::toolbox {

std::filesystem::path StudyFolder(const StudyArgs& args, const Study& study) {
  return args.out.empty() ? std::filesystem::path("runs") / study.name : std::filesystem::path(args.out);
}

void ValidateStudyArgs(const StudyArgs& args) {
  if (!solvers::ValidThreadCount(args.threads))
    throw std::invalid_argument(solvers::ThreadCountError("--threads", args.threads));
}

std::string FormatDuration(double s) {
  char buf[32];
  if (s < 90) std::snprintf(buf, sizeof buf, "%.0f s", s);
  else if (s < 5400) std::snprintf(buf, sizeof buf, "%.1f min", s / 60);
  else std::snprintf(buf, sizeof buf, "%.1f h", s / 3600);
  return buf;
}

void StudyProgressPrinter::OnCaseFinished(const StudyCase& c, const CaseOutcome& o, const StudyProgress& p) {
  out_ << prefix_ << "case " << c.id << "  " << o.status << "  front " << o.front.cols() << "  " << o.evaluations
       << " sim  " << FormatDuration(o.wall_time_s) << "  (" << p.finished << " done here";
  if (p.skipped) out_ << ", " << p.skipped << " skipped";
  if (p.failed) out_ << ", " << p.failed << " failed";
  out_ << ", " << p.remaining << " left";
  if (p.eta_s >= 0 && p.remaining > 0) out_ << ", ETA " << FormatDuration(p.eta_s);
  out_ << ")";
  if (o.status != "ok") out_ << "  " << o.error;
  out_ << std::endl;
}

void PrintStudyResult(const Study& study, const std::filesystem::path& out, const StudyRunStats& stats,
                      const AggregateResult& r, std::ostream& os) {
  os << "study " << study.name << ": " << study.cases.size() << " cases; this session ran " << stats.ran << " ("
     << stats.failed << " failed), skipped " << stats.skipped << " finished; " << r.finished << " ok, " << r.failed
     << " failed, " << r.missing << " not run\n";
  if (stats.stopped) os << "interrupted; continue with the same command and --resume\n";
  for (const auto& n : r.notes) os << "  " << n << "\n";
  os << "wrote " << out.string() << "/{study.csv,summary.csv,tests.csv,report.md,...}\n";
}

}  // namespace sera::toolbox
