#include "sera/toolbox/io/atomic_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace sera::toolbox {
namespace {

[[noreturn]] void Fail(const std::string& what, const std::filesystem::path& path, int error) {
  throw std::runtime_error(what + " '" + path.string() + "': " + std::strerror(error));
}

// Removes the temporary file on every failure path after it was created.
[[noreturn]] void FailAndRemove(const std::string& what, const std::filesystem::path& path, int error,
                                const std::filesystem::path& temporary) {
  ::unlink(temporary.c_str());
  Fail(what, path, error);
}

}  // namespace

void ReplaceFileAtomically(const std::filesystem::path& path, std::string_view bytes) {
  std::filesystem::path temporary = path;
  temporary += ".tmp";
  const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) Fail("cannot create", temporary, errno);
  std::size_t written = 0;
  while (written < bytes.size()) {
    const ssize_t count = ::write(fd, bytes.data() + written, bytes.size() - written);
    if (count < 0) {
      if (errno == EINTR) continue;
      const int error = errno;
      ::close(fd);
      FailAndRemove("cannot write", temporary, error, temporary);
    }
    written += static_cast<std::size_t>(count);
  }
  if (::fsync(fd) != 0) {
    const int error = errno;
    ::close(fd);
    FailAndRemove("cannot fsync", temporary, error, temporary);
  }
  if (::close(fd) != 0) FailAndRemove("cannot close", temporary, errno, temporary);
  if (std::rename(temporary.c_str(), path.c_str()) != 0) FailAndRemove("cannot rename onto", path, errno, temporary);
  std::filesystem::path folder = path.parent_path();
  if (folder.empty()) folder = ".";
  const int dir = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir < 0) Fail("cannot open folder", folder, errno);
  const int sync_result = ::fsync(dir);
  const int sync_error = errno;
  ::close(dir);
  if (sync_result != 0) Fail("cannot fsync folder", folder, sync_error);
}

std::string ReadWholeFile(const std::filesystem::path& path, std::size_t max_bytes) {
  // O_NONBLOCK: opening a FIFO with no writer must not wait for one.
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) Fail("cannot open", path, errno);
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    throw std::invalid_argument("'" + path.string() + "' is not a regular file (a folder, FIFO or device); expected a file");
  }
  if (static_cast<std::uintmax_t>(st.st_size) > max_bytes) {
    ::close(fd);
    throw std::invalid_argument("'" + path.string() + "' is larger than the " + std::to_string(max_bytes) + " bytes (" +
                                std::to_string(max_bytes >> 20) + " MiB) sera reads of such a file");
  }
  std::string content;
  char buffer[1 << 16];
  for (;;) {
    const ssize_t n = ::read(fd, buffer, sizeof buffer);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const int error = errno;
      ::close(fd);
      Fail("cannot read", path, error);
    }
    if (n == 0) break;
    content.append(buffer, static_cast<std::size_t>(n));
    if (content.size() > max_bytes) {  // a file that grows while read
      ::close(fd);
      throw std::invalid_argument("'" + path.string() + "' grew past the limit of " + std::to_string(max_bytes) + " bytes");
    }
  }
  ::close(fd);
  return content;
}

std::string ReadInputFile(const std::filesystem::path& path, const std::string& option, std::size_t max_bytes) {
  try {
    return ReadWholeFile(path, max_bytes);
  } catch (const std::exception& e) {
    throw std::invalid_argument((option.empty() ? std::string() : option + ": ") + e.what());
  }
}

nlohmann::json ReadJsonFile(const std::filesystem::path& path) {
  const std::string text = ReadInputFile(path, "");
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw std::invalid_argument("'" + path.string() + "': not valid JSON (" + e.what() + ")");
  }
}

}  // namespace sera::toolbox
