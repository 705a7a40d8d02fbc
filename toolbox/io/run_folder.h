#pragma once
// Where a command writes, claimed before any work so that no result is lost:
// the default folder runs/<prefix>-<timestamp>[-k] is new for every run (made
// with an exclusive mkdir, so two runs started in the same second get two
// folders), a given --out is created and proven writable before the run, and
// an advisory lock (flock) held for the run's lifetime makes a second sera
// run on the same folder or checkpoint stop at once with exit 2, naming the
// first run.
//
//   const RunFolder folder = ClaimRunFolder(args.out, "tune");   // before the solve
//   ...
//   table.Write(folder.path() / "pareto.csv");

#include <filesystem>
#include <memory>
#include <ostream>
#include <string>
#include <string_view>

namespace sera::toolbox {

/// "YYYYmmdd-HHMMSS" in local time.
std::string Timestamp();

/// An exclusive advisory lock on a lock file, held until destruction (or the
/// process ends, SIGKILL included: the kernel drops flock locks, so a stale
/// lock file never blocks a later run). The lock file holds the holder's
/// description (pid, command, start time) and is removed on release.
class FileLock {
 public:
  /// Locks `lock_path` (created if missing) or throws std::invalid_argument
  /// "<what> is in use by another sera run (<holder>)" when another process
  /// holds it, std::invalid_argument naming the path when it cannot be
  /// created.
  FileLock(const std::filesystem::path& lock_path, const std::string& what);
  ~FileLock();
  FileLock(const FileLock&) = delete;
  FileLock& operator=(const FileLock&) = delete;

  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
  int fd_ = -1;
};

/// The name of the lock file FileLock puts in a claimed output folder.
inline constexpr const char* kRunFolderLockName = ".sera.lock";

/// What ClaimRunFolder does with a given --out that already holds files:
/// refuse it (the default: no run replaces another without being asked),
/// write into it (--overwrite: the files this run writes replace those of
/// the same name), or continue the run it holds (--resume).
enum class ExistingOutput { kRefuse, kOverwrite, kResume };

/// The policy for a command's --overwrite and --resume flags.
inline ExistingOutput ExistingOutputFor(bool overwrite, bool resume = false) {
  return resume ? ExistingOutput::kResume : overwrite ? ExistingOutput::kOverwrite : ExistingOutput::kRefuse;
}

/// An output folder claimed by ClaimRunFolder: created, writable, locked.
class RunFolder {
 public:
  const std::filesystem::path& path() const { return path_; }

 private:
  friend RunFolder ClaimRunFolder(const std::string&, const std::string&, const std::string&, ExistingOutput);
  std::filesystem::path path_;
  std::shared_ptr<FileLock> lock_;
};

/// Claims `out` when non-empty, else a new folder runs/<prefix>-<Timestamp()>
/// (with -2, -3, ... appended when that name exists): creates it, checks that
/// a file can be created in it, and locks it. Throws std::invalid_argument
/// naming `option` when the folder cannot be created or written (an existing
/// file, a read-only parent), is locked by another run, or already holds
/// files and `existing` is kRefuse ("... pass --overwrite to replace ...").
RunFolder ClaimRunFolder(const std::string& out, const std::string& prefix, const std::string& option = "--out",
                         ExistingOutput existing = ExistingOutput::kRefuse);

/// "fnv1a64:<16 hex digits>" of `bytes`: what summary.json records of the
/// files a run wrote, so that a later command can tell they were changed.
std::string FileDigest(std::string_view bytes);

/// Checks the files of run folder `dir` against the digests its
/// summary.json records ("digests": {"config.yaml": ..., "pareto.csv": ...}).
/// A changed or missing file throws std::invalid_argument naming it and
/// `accept_option`, unless `accept` is true: then a "warning:" line goes to
/// `warnings` instead. A summary.json without digests (an older sera) gives
/// a warning only.
void CheckRunFolderDigests(const std::filesystem::path& dir, bool accept, const std::string& accept_option,
                           std::ostream& warnings);

/// Whether `folder` holds any entry but sera's lock file (a missing folder
/// holds none).
bool HoldsFiles(const std::filesystem::path& folder);

/// The mark a checkpointed run leaves in its output folder: the absolute
/// path of its checkpoint. --resume writes into a folder that holds files
/// only when its mark names the same checkpoint, so that resuming can
/// continue the run it continues and overwrite no other.
inline constexpr const char* kCheckpointMarkName = ".sera-checkpoint";

/// For a run with a checkpoint, after ClaimRunFolder: with `resume`, throws
/// std::invalid_argument naming `option` when `folder` holds files but no
/// mark of `checkpoint` (another run's folder); then writes the mark.
void MarkCheckpointRun(const std::filesystem::path& folder, const std::string& checkpoint, bool resume,
                       const std::string& option = "--out");

/// Refuses (std::invalid_argument naming `option`) an existing `file` unless
/// `overwrite`, then checks that it can be written (CheckWritableFile).
void CheckNewFile(const std::filesystem::path& file, const std::string& option, bool overwrite);

/// Checks, before any work, that a file can be created at `file` (its folder
/// exists and is writable, and `file` is not a folder); throws
/// std::invalid_argument "<option>: ..." otherwise. Leaves nothing behind.
void CheckWritableFile(const std::filesystem::path& file, const std::string& option);

}  // namespace sera::toolbox
