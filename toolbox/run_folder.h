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
#include <string>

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

/// An output folder claimed by ClaimRunFolder: created, writable, locked.
class RunFolder {
 public:
  const std::filesystem::path& path() const { return path_; }

 private:
  friend RunFolder ClaimRunFolder(const std::string&, const std::string&, const std::string&);
  std::filesystem::path path_;
  std::shared_ptr<FileLock> lock_;
};

/// Claims `out` when non-empty, else a new folder runs/<prefix>-<Timestamp()>
/// (with -2, -3, ... appended when that name exists): creates it, checks that
/// a file can be created in it, and locks it. Throws std::invalid_argument
/// naming `option` when the folder cannot be created or written (an existing
/// file, a read-only parent) or is locked by another run.
RunFolder ClaimRunFolder(const std::string& out, const std::string& prefix, const std::string& option = "--out");

/// Checks, before any work, that a file can be created at `file` (its folder
/// exists and is writable, and `file` is not a folder); throws
/// std::invalid_argument "<option>: ..." otherwise. Leaves nothing behind.
void CheckWritableFile(const std::filesystem::path& file, const std::string& option);

}  // namespace sera::toolbox
