#pragma once
// NSGA-II checkpoints on disk: an observer that writes the solver's state
// after every generation, atomically, and the reader that resumes from it.

#include <filesystem>

#include "solvers/nsga2.h"

namespace sera::toolbox {

/// Nsga2CheckpointWriter is the Nsga2Observer behind `--checkpoint FILE`:
/// after each generation it replaces FILE with Nsga2State::Serialize()
/// through ReplaceFileAtomically, so a run killed at any moment (SIGKILL
/// included) leaves the last completed generation on disk, whole. Resume
/// with ReadNsga2Checkpoint and Nsga2Options::resume_from; the resumed run
/// ends bit-identical to an uninterrupted one. An I/O error throws
/// std::runtime_error, which ends the Solve with TerminationType::kFailure.
///
///   sera::toolbox::Nsga2CheckpointWriter checkpoint("run/nsga2.ckpt");
///   options.observers.push_back(&checkpoint);
class Nsga2CheckpointWriter final : public solvers::Nsga2Observer {
 public:
  explicit Nsga2CheckpointWriter(std::filesystem::path path) : path_(std::move(path)) {}
  solvers::ObserverAction OnGeneration(const solvers::Nsga2State& state) override;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

/// Reads a checkpoint written by Nsga2CheckpointWriter. Throws
/// std::runtime_error naming the file when it is missing, truncated, corrupt
/// or not a sera NSGA-II checkpoint.
solvers::Nsga2State ReadNsga2Checkpoint(const std::filesystem::path& path);

}  // namespace sera::toolbox
