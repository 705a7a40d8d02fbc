#include "sera/toolbox/io/gnuplot.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "sera/toolbox/io/atomic_file.h"

namespace sera::toolbox {
namespace {

constexpr std::size_t kKeptErrorBytes = 2000;

bool IsControl(unsigned char c) { return c < 0x20 || c == 0x7f; }

// Runs argv[0] (looked up on PATH) with stdin and stdout on /dev/null and
// stderr into *error_output; returns the wait status, or -1 when it could
// not be started.
int RunWithoutShell(const std::vector<std::string>& argv, std::string* error_output) {
  // Everything the child needs is built before fork: only async-signal-safe
  // calls between fork and exec (the parent may run OpenMP threads).
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  int pipe_fd[2];
  if (::pipe2(pipe_fd, O_CLOEXEC) != 0) return -1;
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(pipe_fd[0]);
    ::close(pipe_fd[1]);
    return -1;
  }
  if (pid == 0) {
    const int null_fd = ::open("/dev/null", O_RDWR);
    if (null_fd >= 0) {
      ::dup2(null_fd, 0);
      ::dup2(null_fd, 1);
    }
    ::dup2(pipe_fd[1], 2);
    ::execvp(args[0], args.data());
    _exit(127);
  }
  ::close(pipe_fd[1]);
  char buffer[4096];
  for (;;) {
    const ssize_t n = ::read(pipe_fd[0], buffer, sizeof buffer);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    error_output->append(buffer, static_cast<std::size_t>(n));
    if (error_output->size() > 4 * kKeptErrorBytes) error_output->erase(0, error_output->size() - kKeptErrorBytes);
  }
  ::close(pipe_fd[0]);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) return -1;
  }
  return status;
}

std::string Tail(const std::string& text) {
  std::string t = text.size() > kKeptErrorBytes ? "..." + text.substr(text.size() - kKeptErrorBytes) : text;
  while (!t.empty() && (t.back() == '\n' || t.back() == ' ')) t.pop_back();
  return t;
}

}  // namespace

std::string GnuplotString(std::string_view text) {
  std::vector<std::string> parts;
  std::string run;
  bool in_run = false;
  for (const char ch : text) {
    const auto c = static_cast<unsigned char>(ch);
    // A single quote is a part of its own, "'": gnuplot reads a doubled
    // quote that opens a run as an empty string and a stray quote.
    if (IsControl(c) || ch == '\'') {
      if (in_run) parts.push_back("'" + run + "'");
      run.clear();
      in_run = false;
      if (ch == '\'') {
        parts.push_back("\"'\"");
        continue;
      }
      char escape[8];
      std::snprintf(escape, sizeof escape, "\"\\%03o\"", c);
      parts.push_back(escape);
      continue;
    }
    in_run = true;
    run += ch;
  }
  if (in_run || parts.empty()) parts.push_back("'" + run + "'");
  if (parts.size() == 1) return parts[0];
  std::string joined = "(";
  for (std::size_t k = 0; k < parts.size(); ++k) joined += (k ? "." : "") + parts[k];
  return joined + ")";
}

std::string GnuplotPath(const std::filesystem::path& path) {
  return GnuplotString(std::filesystem::absolute(path).lexically_normal().string());
}

std::string GnuplotDataLabel(std::string_view text) {
  std::string label = "\"";
  for (const char ch : text) {
    const auto c = static_cast<unsigned char>(ch);
    label += (IsControl(c) || ch == '"' || ch == '\\') ? '_' : ch;
  }
  return label + "\"";
}

bool GnuplotAvailable() {
  // Looked up on PATH as execvp looks (an empty entry is the current folder;
  // no PATH, its default), without starting gnuplot: a start costs a plot's
  // worth of CPU beside the run's last flights. A gnuplot found that does not
  // run is RunGnuplot's failure, with its status.
  static const bool available = [] {
    const char* path = std::getenv("PATH");
    const std::string dirs = path != nullptr ? path : "/bin:/usr/bin";
    std::size_t start = 0;
    for (;;) {
      const std::size_t colon = dirs.find(':', start);
      const std::string dir = dirs.substr(start, colon == std::string::npos ? std::string::npos : colon - start);
      const std::string file = (dir.empty() ? std::string(".") : dir) + "/gnuplot";
      struct stat st {};
      if (::stat(file.c_str(), &st) == 0 && S_ISREG(st.st_mode) && ::access(file.c_str(), X_OK) == 0) return true;
      if (colon == std::string::npos) return false;
      start = colon + 1;
    }
  }();
  return available;
}

bool RunGnuplot(const std::string& script, const std::filesystem::path& png, std::string* why) {
  if (!GnuplotAvailable()) {
    if (why != nullptr) *why = "gnuplot is not installed (apt-get install gnuplot-nox)";
    return false;
  }
  std::filesystem::path gp = png;
  gp.replace_extension(".gp");
  ReplaceFileAtomically(gp, script);
  // A relative path starting with '-' would read as an option.
  const std::string gp_argument = gp.is_absolute() ? gp.string() : (std::filesystem::path(".") / gp).string();
  std::string errors;
  const int status = RunWithoutShell({"gnuplot", gp_argument}, &errors);
  const bool ok = status >= 0 && WIFEXITED(status) && WEXITSTATUS(status) == 0;
  if (why != nullptr) {
    if (ok) {
      *why = Tail(errors);
    } else {
      std::string how = status < 0                ? "could not be started"
                        : WIFEXITED(status)       ? "exited with status " + std::to_string(WEXITSTATUS(status))
                        : WIFSIGNALED(status)     ? "was killed by signal " + std::to_string(WTERMSIG(status))
                                                  : "failed";
      *why = "gnuplot " + how + " on " + gp.string() + (errors.empty() ? "" : ": " + Tail(errors));
    }
  }
  return ok;
}

}  // namespace sera::toolbox
