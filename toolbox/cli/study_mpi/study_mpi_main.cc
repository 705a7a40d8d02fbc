// sera-study-mpi: `sera study` over MPI ranks. Every rank parses the study
// (so a bad file fails on all of them alike, exit 2), rank 0 prepares the
// folder, then each rank takes the next case from a counter on rank 0
// (MPI_Fetch_and_op: dynamic scheduling, each case handed out once) and
// writes only that case's folder; after a barrier rank 0 aggregates. The
// tables come from the case folders alone, so they equal a serial run's.
//
//   mpirun -np 8 sera-study-mpi study.yaml --threads 2 --progress
//   srun --ntasks 8 --cpus-per-task 2 sera-study-mpi study.yaml --threads 2
#include <mpi.h>

#include <algorithm>
#include <iostream>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include <CLI/CLI.hpp>

#include "sera/toolbox/io/interrupt.h"
#include "sera/toolbox/io/progress.h"
#include "sera/toolbox/io/run_folder.h"
#include "sera/toolbox/study/study_aggregate.h"
#include "sera/toolbox/study/study_case_runner.h"
#include "sera/toolbox/cli/study_options.h"
#include "sera/toolbox/study/study_session.h"

namespace {

using namespace sera::toolbox;

// A shared counter in a window on rank 0.
class MpiScheduler final : public CaseScheduler {
 public:
  MpiScheduler(int num_cases, MPI_Comm comm) : n_(num_cases) {
    MPI_Comm_rank(comm, &rank_);
    MPI_Comm_size(comm, &size_);
    MPI_Win_allocate(rank_ == 0 ? sizeof(int) : 0, sizeof(int), MPI_INFO_NULL, comm, &counter_, &window_);
    if (rank_ == 0) {
      MPI_Win_lock(MPI_LOCK_EXCLUSIVE, 0, 0, window_);
      *counter_ = 0;
      MPI_Win_unlock(0, window_);
    }
    MPI_Barrier(comm);
  }
  ~MpiScheduler() override { MPI_Win_free(&window_); }  // collective: every rank gets here
  std::optional<int> Next() override {
    const int one = 1;
    int taken = 0;
    MPI_Win_lock(MPI_LOCK_SHARED, 0, 0, window_);
    MPI_Fetch_and_op(&one, &taken, MPI_INT, 0, 0, MPI_SUM, window_);
    MPI_Win_unlock(0, window_);
    last_ = taken;
    return taken < n_ ? std::optional<int>(taken) : std::nullopt;
  }
  int Remaining() const override { return std::max(0, n_ - last_ - 1); }
  int Workers() const override { return size_; }

 private:
  int n_, rank_ = 0, size_ = 1, last_ = -1;
  int* counter_ = nullptr;
  MPI_Win window_;
};

int Broadcast(int code) {
  MPI_Bcast(&code, 1, MPI_INT, 0, MPI_COMM_WORLD);
  return code;
}

int RunRank(const StudyArgs& a, int rank) {
  const Study study = LoadStudy(a.study_path);
  const std::filesystem::path out = StudyFolder(a, study);
  int code = 0;
  std::unique_ptr<FileLock> lock;  // rank 0 holds the study folder for the job
  if (rank == 0) {
    try {
      std::filesystem::create_directories(out);
      lock = std::make_unique<FileLock>(out / kRunFolderLockName, "--out '" + out.string() + "'");
      PrepareStudyFolder(study, out, a.resume);
    } catch (const std::invalid_argument& e) {
      std::cerr << "sera-study-mpi: error: " << e.what() << "\n";
      code = 2;
    }
  }
  if ((code = Broadcast(code)) != 0) return code;
  TuningCaseRunner runner;
  StudyProgressPrinter printer(std::cerr, "[rank " + std::to_string(rank) + "] ");
  InterruptFlag interrupt;
  StudyRunStats stats;
  {
    MpiScheduler scheduler(static_cast<int>(study.cases.size()), MPI_COMM_WORLD);
    StudyRunOptions options;
    options.out = out;
    options.threads = a.threads;
    options.runner = &runner;
    options.scheduler = &scheduler;
    options.stop = interrupt.flag();
    if (!a.quiet && (a.progress || StderrIsTerminal())) options.observer = &printer;
    stats = RunStudyCases(study, options);
  }
  int local[3] = {stats.ran, stats.failed, stats.skipped}, total[3] = {0, 0, 0};
  int stopped = stats.stopped ? 1 : 0, any_stopped = 0;
  MPI_Reduce(local, total, 3, MPI_INT, MPI_SUM, 0, MPI_COMM_WORLD);
  MPI_Reduce(&stopped, &any_stopped, 1, MPI_INT, MPI_MAX, 0, MPI_COMM_WORLD);
  if (rank == 0) {
    StudyRunStats all{total[0], total[1], total[2], any_stopped != 0};
    const AggregateResult result = AggregateStudy(study, out);
    PrintStudyResult(study, out, all, result, std::cout);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  CLI::App app{"sera-study-mpi: `sera study` distributed over MPI ranks"};
  StudyArgs args;
  AddStudyOptions(app, args);
  int code = 0;
  try {
    app.parse(argc, argv);
    ValidateStudyArgs(args);
    code = RunRank(args, rank);
  } catch (const CLI::ParseError& e) {
    code = rank == 0 ? app.exit(e) : (e.get_exit_code() == 0 ? 0 : 2);
    if (code != 0) code = 2;
  } catch (const std::invalid_argument& e) {
    if (rank == 0) std::cerr << "sera-study-mpi: error: " << e.what() << "\n";
    code = 2;
  } catch (const std::exception& e) {
    // A failure mid-run on one rank: the others would wait at the barrier.
    std::cerr << "sera-study-mpi: rank " << rank << " failed: " << e.what() << "\n";
    MPI_Abort(MPI_COMM_WORLD, 1);
  }
  MPI_Finalize();
  return code;
}
