#pragma once
// One NSGA-II run end to end, the one every command and study uses: the
// checkpoint guard and the output folder claimed before any work, the warm
// start, resume, observers and interrupt wired into the options, and the
// solver's refusals turned into the errors a command reports (exit 2 for bad
// input, exit 1 for a failed run). `sera tune` (and so studies and Python),
// `sera compare`, `sera optimize` and `sera learn reset-tune` go through it,
// so a fix to one is a fix to all.
//
//   Nsga2RunSpec spec;
//   spec.options = config.tuning.nsga2;   // warm start, threads... set by the caller
//   spec.fingerprint = fingerprint;       // what defines the problem
//   spec.out = args.out;                  // empty: a new runs/<prefix>-<time>
//   spec.out_prefix = "tune";
//   Nsga2Run run(std::move(spec));        // claims checkpoint and folder
//   const solvers::Summary summary = run.Solve(problem);
//   ... write into run.folder().path() ...
//   run.ThrowIfCheckpointFailed();

#include <atomic>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sera/solvers/nsga2.h"
#include "sera/solvers/problem.h"
#include "sera/toolbox/io/checkpoint.h"
#include "sera/toolbox/io/run_folder.h"

namespace sera::toolbox {

struct Nsga2RunSpec {
  solvers::Nsga2Options options;  ///< everything but resume_from and the checkpoint observer
  std::string checkpoint;         ///< --checkpoint FILE; empty: none
  bool resume = false;            ///< --resume: continue from `checkpoint`
  bool overwrite = false;         ///< --overwrite: replace `checkpoint` and write into a non-empty `out`
  nlohmann::json fingerprint;     ///< what a resumed run must match (CheckpointGuard)
  /// The output folder; empty: none is claimed (compare's NSGA-II writes into
  /// its caller's folder) unless out_prefix is set.
  std::string out;
  /// Prefix of the folder made when `out` is empty (runs/<prefix>-<time>);
  /// empty with `out` empty: no folder.
  std::string out_prefix;
};

class Nsga2Run {
 public:
  /// Checks and claims the checkpoint, then the folder; throws
  /// std::invalid_argument naming the option when either is refused.
  explicit Nsga2Run(Nsga2RunSpec spec);

  /// Runs NSGA-II on `problem` with `observers` (not owned) after the
  /// checkpoint writer. Throws std::invalid_argument when the solver refuses
  /// its input (a resume says to use the interrupted run's options), and
  /// std::runtime_error when interrupted before any generation finished or
  /// when the run gives no usable front.
  solvers::Summary Solve(const solvers::Problem& problem, const std::vector<solvers::Nsga2Observer*>& observers = {});

  const solvers::Nsga2Options& options() const { return spec_.options; }
  /// The claimed folder; empty path when none was asked for.
  const std::filesystem::path& out_dir() const { return out_dir_; }
  /// The generation resumed from, or unset.
  std::optional<int> resumed_from_generation() const;
  /// Empty while every checkpoint write succeeded, else the error naming
  /// the results folder (the results were written all the same).
  std::string CheckpointError() const;
  /// Throws CheckpointError() as std::runtime_error when there is one.
  void ThrowIfCheckpointFailed() const;

 private:
  Nsga2RunSpec spec_;
  CheckpointGuard checkpoint_;
  std::optional<RunFolder> folder_;
  std::filesystem::path out_dir_;
};

}  // namespace sera::toolbox
