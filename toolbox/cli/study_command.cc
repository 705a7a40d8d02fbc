// `sera study study.yaml`: a batch of tuning cases (grid x methods x seeds)
// run resumably into cases/<id>/, then aggregated into tables, statistics,
// plots and report.md. The MPI variant is sera-study-mpi (study_mpi_main.cc).
#include <iostream>
#include <memory>

#include "sera/toolbox/cli/commands.h"
#include "sera/toolbox/io/interrupt.h"
#include "sera/toolbox/io/progress.h"
#include "sera/toolbox/io/run_folder.h"
#include "sera/toolbox/study/study_aggregate.h"
#include "sera/toolbox/study/study_case_runner.h"
#include "sera/toolbox/cli/study_options.h"
#include "sera/toolbox/study/study_session.h"

namespace sera::toolbox {
namespace {

void RunStudyCommand(const StudyArgs& a) {
  ValidateStudyArgs(a);
  const Study study = LoadStudy(a.study_path);  // every case validated before any runs
  const std::filesystem::path out = StudyFolder(a, study);
  std::filesystem::create_directories(out);
  const FileLock lock(out / kRunFolderLockName, "--out '" + out.string() + "'");  // one sera run per study folder
  PrepareStudyFolder(study, out, a.resume);
  TuningCaseRunner runner;
  StudyProgressPrinter printer(std::cerr, "");
  InterruptFlag interrupt;
  StudyRunOptions options;
  options.out = out;
  options.threads = a.threads;
  options.runner = &runner;
  options.stop = interrupt.flag();
  if (!a.quiet && (a.progress || StderrIsTerminal())) options.observer = &printer;
  const StudyRunStats stats = RunStudyCases(study, options);
  const AggregateResult result = AggregateStudy(study, out);
  PrintStudyResult(study, out, stats, result, std::cout);
}

}  // namespace

void AddStudyCommand(CLI::App& app) {
  auto a = std::make_shared<StudyArgs>();
  CLI::App* cmd = app.add_subcommand("study", "Run a batch study (grid of settings x methods x seeds) with statistics and a report");
  AddStudyOptions(*cmd, *a);
  cmd->callback([a]() { RunStudyCommand(*a); });
}

}  // namespace sera::toolbox
