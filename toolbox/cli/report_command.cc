// `sera report RUN_DIR [--out FILE.html]`: one self-contained HTML page of a
// tune, compare, study, analysis or validation folder (toolbox/report/).
#include <chrono>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>

#include "sera/toolbox/cli/cli_checks.h"
#include "sera/toolbox/cli/commands.h"
#include "sera/toolbox/io/run_folder.h"
#include "sera/toolbox/report/run_report.h"

namespace sera::toolbox {
namespace {

struct ReportArgs {
  std::string run_dir;
  std::string out;
  bool overwrite = false;
  bool accept_modified = false;
  int threads = 0;
  int samples = 200;
  bool quiet = false;
};

void RunReportCommand(const ReportArgs& a) {
  const std::filesystem::path dir = a.run_dir;
  const std::filesystem::path out = a.out.empty() ? DefaultReportPath(dir) : std::filesystem::path(a.out);
  // Refused before any work: no report replaces a file without being asked.
  CheckNewFile(out, a.out.empty() ? "report" : "--out", a.overwrite);  // the default file is not an --out the user gave
  RunReportSettings settings;
  settings.threads = a.threads;
  settings.max_samples = a.samples;
  settings.accept_modified = a.accept_modified;
  settings.command_line = "sera report " + ShellWord(a.run_dir) + (a.out.empty() ? "" : " --out " + ShellWord(a.out));
  const auto t0 = std::chrono::steady_clock::now();
  const RunReport report = BuildRunReport(dir, settings, std::cerr);
  WriteRunReport(report, out);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (a.quiet) return;
  std::cout << "sera report: a " << report.kind << " page, " << report.html.size() / 1024 << " KiB";
  if (report.reflight.rows > 0)
    std::cout << "; re-flew " << report.reflight.rows << " front rows (" << report.reflight.flights << " flights, "
              << report.reflight.lanes << " lanes x " << report.reflight.threads << " threads) in "
              << report.reflight.wall_time_s << " s";
  std::cout << "; " << seconds << " s in all\nwrote " << out.string() << "\n";
}

}  // namespace

void AddReportCommand(CLI::App& app) {
  auto a = std::make_shared<ReportArgs>();
  CLI::App* cmd = app.add_subcommand(
      "report", "Write one self-contained HTML page (offline: data, script and pictures inline) of a run folder");
  cmd->add_option("RUN_DIR", a->run_dir, "a sera tune, compare, study (or study case), analyze or validate folder")
      ->required()
      ->check(NonEmpty());
  cmd->add_option("--out", a->out, "the HTML file to write (default: RUN_DIR/report.html)")->check(NonEmpty());
  cmd->add_flag("--overwrite", a->overwrite, "replace an existing --out file (without it, it is refused)");
  cmd->add_flag("--accept-modified", a->accept_modified,
                "report a tune folder whose config.yaml or pareto.csv changed after sera tune wrote them (warns)");
  cmd->add_option("--threads", a->threads, "threads for re-flying a tune's front (0: all cores)")
      ->check(ThreadCount());
  cmd->add_option("--samples", a->samples, "points kept per response curve (default 200)")->check(IntegerWithin(10, 100000));
  cmd->add_flag("--quiet", a->quiet, "print nothing on success");
  cmd->callback([a]() { RunReportCommand(*a); });
}

}  // namespace sera::toolbox
