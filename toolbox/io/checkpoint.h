#pragma once
// NSGA-II checkpoints on disk: the file guard a command opens before any work
// (`--checkpoint FILE [--resume | --overwrite]`), the observer that writes the
// solver's state after every generation, atomically, and the reader.
//
// A checkpoint file is a text header, the problem's fingerprint and the
// solver's binary state:
//   "sera-checkpoint 1\n" "fingerprint <bytes>\n" <canonical JSON> "\n" <Nsga2State::Serialize()>
// The fingerprint is a JSON object of everything that defines the problem
// (plant, scenario, goals, bounds, objectives, integrator, divergence
// limits, solver settings...); a resume whose fingerprint differs is refused
// with the keys that changed, so a resumed run is always the same run.

#include <filesystem>
#include <future>
#include <memory>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "sera/solvers/nsga2.h"
#include "sera/toolbox/io/run_folder.h"

namespace sera::toolbox {

/// A checkpoint as read back: the fingerprint it was written with and the
/// solver state.
struct Nsga2Checkpoint {
  nlohmann::json fingerprint;
  solvers::Nsga2State state;
};

/// The bytes of a checkpoint file.
std::string SerializeNsga2Checkpoint(const nlohmann::json& fingerprint, const solvers::Nsga2State& state);

/// Parses checkpoint bytes; throws std::invalid_argument saying what is
/// wrong (not a checkpoint, an older format, truncated, corrupt).
Nsga2Checkpoint ParseNsga2Checkpoint(std::string_view bytes);

/// Reads a checkpoint file; throws std::invalid_argument naming the file
/// when it is missing, unreadable, truncated, corrupt or not a sera
/// checkpoint (a damaged checkpoint is bad input: exit 2).
Nsga2Checkpoint ReadNsga2Checkpoint(const std::filesystem::path& path);

/// The differences between two fingerprints, one "key: was X, now Y" per
/// leaf (keys as JSON pointers, e.g. "/plant/links/0/mass_kg"), empty when
/// equal. Numbers compare exactly (a fingerprint holds what the user gave).
std::vector<std::string> FingerprintDifferences(const nlohmann::json& stored, const nlohmann::json& current);

/// Nsga2CheckpointWriter is the Nsga2Observer behind `--checkpoint FILE`:
/// after each generation it serialises the fingerprint and
/// Nsga2State::Serialize() on the solver's thread and replaces FILE with
/// those bytes through ReplaceFileAtomically on a thread of its own, off the
/// solver's path (an fsync'd write per generation; slow on a network file
/// system). One write is in flight at a time, in generation order: the next
/// generation first waits for it. So a run killed at any moment (SIGKILL
/// included) leaves a whole checkpoint on disk, of the last completed
/// generation or, while that one is being written, of the one before; a run
/// that ends (finished, interrupted, failed) leaves the last one, because
/// failure() and the destructor wait for the write in flight. A failed write
/// does not end the process or lose the run: the writer records the error
/// and asks the solver to stop at the next generation (kStop), the command
/// writes the results it has and then reports the failure.
class Nsga2CheckpointWriter final : public solvers::Nsga2Observer {
 public:
  Nsga2CheckpointWriter(std::filesystem::path path, nlohmann::json fingerprint)
      : path_(std::move(path)), fingerprint_(std::move(fingerprint)) {}
  ~Nsga2CheckpointWriter() override;
  solvers::ObserverAction OnGeneration(const solvers::Nsga2State& state) override;
  const std::filesystem::path& path() const { return path_; }
  /// Waits for the write in flight; then empty while every write succeeded,
  /// else what went wrong and after which generation.
  const std::string& failure() const;

 private:
  /// Waits for the write in flight and keeps its error; true while none failed.
  bool FinishWrite() const;

  std::filesystem::path path_;
  nlohmann::json fingerprint_;
  mutable std::string failure_;
  mutable std::future<std::string> in_flight_;  // the write in flight: its error, empty when it succeeded
};

/// The `--checkpoint FILE [--resume] [--overwrite]` contract of a command,
/// checked before any work:
///  - --resume needs FILE, which must be a readable checkpoint whose
///    fingerprint equals `fingerprint` (else exit 2 naming the changed keys);
///  - without --resume an existing FILE is refused unless --overwrite (it
///    holds someone's results);
///  - FILE's folder must exist and be writable, a read-only FILE is refused;
///  - FILE is locked (FILE.lock) for the run, so a second run on the same
///    checkpoint exits 2 naming the first.
/// Every refusal is std::invalid_argument naming the option.
///
///   CheckpointGuard checkpoint(args.checkpoint, args.resume, args.overwrite, fingerprint);
///   if (checkpoint.resume_state()) options.resume_from = checkpoint.resume_state();
///   if (checkpoint.writer()) options.observers.push_back(checkpoint.writer());
///   ... Solve, write the results ...
///   checkpoint.ThrowIfWriteFailed(out_dir);
class CheckpointGuard {
 public:
  /// `path` empty: no checkpoint (then --resume / --overwrite are refused).
  CheckpointGuard(const std::string& path, bool resume, bool overwrite, nlohmann::json fingerprint);

  /// The state to resume from, or nullptr without --resume.
  const solvers::Nsga2State* resume_state() const { return resume_ ? &resume_->state : nullptr; }
  /// The observer to add to the solver, or nullptr without --checkpoint.
  Nsga2CheckpointWriter* writer() const { return writer_.get(); }
  /// Throws std::runtime_error (exit 1) when a checkpoint write failed,
  /// saying that the results were written to `results` all the same.
  void ThrowIfWriteFailed(const std::filesystem::path& results) const;

 private:
  std::optional<Nsga2Checkpoint> resume_;
  std::unique_ptr<FileLock> lock_;
  std::unique_ptr<Nsga2CheckpointWriter> writer_;
};

}  // namespace sera::toolbox
