#include "sera/toolbox/io/run_folder.h"

#include <fstream>
#include <iterator>

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "sera/solvers/checksum.h"
#include "sera/toolbox/io/atomic_file.h"

namespace sera::toolbox {
namespace {

std::string SystemError(int error) { return std::strerror(error); }

std::string HolderDescription() {
  std::string command = "sera";
  if (FILE* f = std::fopen("/proc/self/cmdline", "rb")) {
    char buffer[512];
    const std::size_t n = std::fread(buffer, 1, sizeof buffer - 1, f);
    std::fclose(f);
    command.clear();
    for (std::size_t k = 0; k < n; ++k) {
      const char c = buffer[k];
      command += c == '\0' ? ' ' : (static_cast<unsigned char>(c) < 0x20 ? '?' : c);
    }
    while (!command.empty() && command.back() == ' ') command.pop_back();
  }
  return "pid " + std::to_string(::getpid()) + ", '" + command + "', started " + Timestamp();
}

}  // namespace

std::string Timestamp() {
  const std::time_t now = std::time(nullptr);
  std::tm local{};
  localtime_r(&now, &local);
  char buffer[32];
  std::strftime(buffer, sizeof buffer, "%Y%m%d-%H%M%S", &local);
  return buffer;
}

FileLock::FileLock(const std::filesystem::path& lock_path, const std::string& what) : path_(lock_path) {
  // Lock, then check that the path still names the locked file: a holder
  // that released (and removed) it in between would otherwise leave two
  // processes "holding" different files.
  for (int attempt = 0; attempt < 100; ++attempt) {
    fd_ = ::open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) {
      throw std::invalid_argument(what + ": cannot create the lock file '" + path_.string() +
                                  "': " + SystemError(errno));
    }
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      const int error = errno;
      char buffer[600] = {};
      const ssize_t n = ::pread(fd_, buffer, sizeof buffer - 1, 0);
      ::close(fd_);
      fd_ = -1;
      if (error != EWOULDBLOCK) {
        throw std::invalid_argument(what + ": cannot lock '" + path_.string() + "': " + SystemError(error));
      }
      std::string holder = n > 0 ? std::string(buffer, static_cast<std::size_t>(n)) : "holder unknown";
      while (!holder.empty() && holder.back() == '\n') holder.pop_back();
      throw std::invalid_argument(what + " is in use by another sera run (" + holder + "; lock file " +
                                  path_.string() + ")");
    }
    struct stat by_fd {}, by_path {};
    if (::fstat(fd_, &by_fd) == 0 && ::stat(path_.c_str(), &by_path) == 0 && by_fd.st_ino == by_path.st_ino &&
        by_fd.st_dev == by_path.st_dev) {
      const std::string holder = HolderDescription() + "\n";
      if (::ftruncate(fd_, 0) == 0) {
        [[maybe_unused]] const ssize_t written = ::pwrite(fd_, holder.data(), holder.size(), 0);
      }
      return;
    }
    ::close(fd_);
    fd_ = -1;
  }
  throw std::invalid_argument(what + ": could not lock '" + path_.string() + "' (it keeps being replaced)");
}

FileLock::~FileLock() {
  if (fd_ < 0) return;
  ::unlink(path_.c_str());  // while still locked: a waiting run re-checks the inode
  ::close(fd_);
}

void CheckWritableFile(const std::filesystem::path& file, const std::string& option) {
  std::error_code ec;
  if (std::filesystem::is_directory(file, ec)) {
    throw std::invalid_argument(option + ": '" + file.string() + "' is a folder, expected a file name");
  }
  std::filesystem::path folder = file.parent_path();
  if (folder.empty()) folder = ".";
  if (!std::filesystem::is_directory(folder, ec)) {
    throw std::invalid_argument(option + ": folder '" + folder.string() + "' of '" + file.string() +
                                "' does not exist");
  }
  if (::access(folder.c_str(), W_OK | X_OK) != 0) {
    throw std::invalid_argument(option + ": folder '" + folder.string() + "' is not writable (" +
                                SystemError(errno) + ")");
  }
  // Permission bits, not access(2): root may write anything, but a file the
  // user made read-only is a file the user wants kept.
  struct stat st {};
  if (::stat(file.c_str(), &st) == 0 && (st.st_mode & 0222) == 0) {
    throw std::invalid_argument(option + ": '" + file.string() + "' is read-only; make it writable or choose another file");
  }
}

std::string FileDigest(std::string_view bytes) {
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(solvers::Fnv1a64(bytes)));
  return std::string("fnv1a64:") + hex;
}

void CheckRunFolderDigests(const std::filesystem::path& dir, bool accept, const std::string& accept_option,
                           std::ostream& warnings) {
  const nlohmann::json summary = ReadJsonFile(dir / "summary.json");
  if (!summary.is_object() || !summary.contains("digests") || !summary["digests"].is_object()) {
    warnings << "warning: " << (dir / "summary.json").string()
             << " records no digests (written by an older sera): its files are not checked\n";
    return;
  }
  for (const auto& [name, digest] : summary["digests"].items()) {
    const std::filesystem::path file = dir / name;
    std::string why;
    if (!digest.is_string()) {
      why = "its digest in summary.json is not a string";
    } else {
      try {
        if (FileDigest(ReadWholeFile(file)) != digest.get<std::string>())
          why = "it was changed after sera wrote it (its digest differs from summary.json's)";
      } catch (const std::exception& e) {
        why = e.what();
      }
    }
    if (why.empty()) continue;
    if (!accept)
      throw std::invalid_argument("--run: '" + file.string() + "': " + why + "; pass " + accept_option +
                                  " to use it anyway");
    warnings << "warning: --run: '" << file.string() << "': " << why << " (used as it is: " << accept_option << ")\n";
  }
}

void CheckNewFile(const std::filesystem::path& file, const std::string& option, bool overwrite) {
  std::error_code ec;
  if (!overwrite && std::filesystem::exists(std::filesystem::symlink_status(file, ec))) {
    throw std::invalid_argument(option + ": '" + file.string() +
                                "' exists; pass --overwrite to replace it, or choose another file");
  }
  CheckWritableFile(file, option);
}

namespace {

// sera's own bookkeeping in a run folder: the lock file (a stale one is
// harmless) and the checkpoint mark, or the temporary file of a mark whose
// writing was killed (alone, they are a run that wrote nothing).
bool IsBookkeeping(const std::filesystem::path& name) {
  return name == kRunFolderLockName || name == kCheckpointMarkName ||
         name == std::string(kCheckpointMarkName) + ".tmp";
}

// The entries of `folder` other than sera's bookkeeping.
int CountEntries(const std::filesystem::path& folder) {
  int n = 0;
  std::error_code ec;
  for (std::filesystem::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec)) {
    if (!IsBookkeeping(it->path().filename())) ++n;
  }
  return n;
}

}  // namespace

bool HoldsFiles(const std::filesystem::path& folder) { return CountEntries(folder) > 0; }

void MarkCheckpointRun(const std::filesystem::path& folder, const std::string& checkpoint, bool resume,
                       const std::string& option) {
  std::error_code ec;
  const std::string mark = std::filesystem::weakly_canonical(std::filesystem::absolute(checkpoint), ec).string() + "\n";
  const std::filesystem::path mark_path = folder / kCheckpointMarkName;
  if (resume && HoldsFiles(folder)) {
    std::ifstream in(mark_path, std::ios::binary);
    const std::string stored((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (stored != mark)
      throw std::invalid_argument(option + ": folder '" + folder.string() + "' holds files that are not the run of --checkpoint " +
                                  checkpoint + (stored.empty() ? "" : " (they belong to " + stored.substr(0, stored.size() - 1) + ")") +
                                  "; resume into the folder that run wrote, or into an empty one");
  }
  ReplaceFileAtomically(mark_path, mark);
}

RunFolder ClaimRunFolder(const std::string& out, const std::string& prefix, const std::string& option,
                         ExistingOutput existing) {
  RunFolder folder;
  std::error_code ec;
  if (out.empty()) {
    std::filesystem::create_directories("runs", ec);
    if (ec) throw std::invalid_argument(option + ": cannot create 'runs': " + ec.message());
    const std::string base = "runs/" + prefix + "-" + Timestamp();
    for (int k = 1;; ++k) {
      const std::string name = k == 1 ? base : base + "-" + std::to_string(k);
      if (::mkdir(name.c_str(), 0755) == 0) {
        folder.path_ = name;
        break;
      }
      if (errno != EEXIST || k > 100000) {
        throw std::invalid_argument(option + ": cannot create '" + name + "': " + SystemError(errno));
      }
    }
  } else {
    folder.path_ = out;
    if (std::filesystem::exists(folder.path_, ec) && !std::filesystem::is_directory(folder.path_, ec)) {
      throw std::invalid_argument(option + ": '" + out + "' exists and is not a folder");
    }
    std::filesystem::create_directories(folder.path_, ec);
    if (ec) throw std::invalid_argument(option + ": cannot create folder '" + out + "': " + ec.message());
  }
  if (::access(folder.path_.c_str(), W_OK | X_OK) != 0) {
    throw std::invalid_argument(option + ": folder '" + folder.path_.string() + "' is not writable (" +
                                SystemError(errno) + ")");
  }
  folder.lock_ = std::make_shared<FileLock>(folder.path_ / kRunFolderLockName,
                                            option + " folder '" + folder.path_.string() + "'");
  // Checked under the lock, so that two runs racing for a new folder cannot
  // both find it empty.
  if (existing == ExistingOutput::kRefuse && !out.empty()) {
    const int n = CountEntries(folder.path_);
    if (n > 0) {
      throw std::invalid_argument(option + ": folder '" + out + "' already holds " + std::to_string(n) +
                                  " file(s) of another run; pass --overwrite to replace them, or choose another folder");
    }
  }
  return folder;
}

}  // namespace sera::toolbox
