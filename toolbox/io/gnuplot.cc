#include "sera/toolbox/io/gnuplot.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <vector>

#include "sera/toolbox/io/atomic_file.h"

namespace sera::toolbox {
namespace {

constexpr std::size_t kKeptErrorBytes = 2000;

bool IsControl(unsigned char c) { return c < 0x20 || c == 0x7f; }

// Starts argv[0] (looked up on PATH, as execvp looks) with stdin on
// `stdin_fd` (or /dev/null when < 0), stdout on /dev/null and stderr on
// `stderr_fd`, in a process group of its own when `own_group` (a Ctrl-C at
// the terminal then reaches sera, which finishes its plots, and not gnuplot);
// the child's pid, or -1 when it could not be started. posix_spawn, not
// fork: the parent may be large and run OpenMP threads, and a fork copies
// its page tables (milliseconds) just to exec.
pid_t SpawnWithoutShell(const std::vector<std::string>& argv, int stdin_fd, int stderr_fd, bool own_group) {
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawnattr_t attributes;
  if (::posix_spawn_file_actions_init(&actions) != 0) return -1;
  if (::posix_spawnattr_init(&attributes) != 0) {
    ::posix_spawn_file_actions_destroy(&actions);
    return -1;
  }
  bool ok = stdin_fd >= 0 ? ::posix_spawn_file_actions_adddup2(&actions, stdin_fd, 0) == 0
                          : ::posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0) == 0;
  ok = ok && ::posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0) == 0;
  ok = ok && ::posix_spawn_file_actions_adddup2(&actions, stderr_fd, 2) == 0;
  if (own_group) ok = ok && ::posix_spawnattr_setpgroup(&attributes, 0) == 0 &&
                      ::posix_spawnattr_setflags(&attributes, POSIX_SPAWN_SETPGROUP) == 0;
  pid_t pid = -1;
  if (ok && ::posix_spawnp(&pid, args[0], &actions, &attributes, args.data(), environ) != 0) pid = -1;
  ::posix_spawnattr_destroy(&attributes);
  ::posix_spawn_file_actions_destroy(&actions);
  return pid;
}

// Waits for the child; its wait status, or -1.
int WaitFor(pid_t pid) {
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) return -1;
  }
  return status;
}

// Keeps the end of a child's error output (what a failure reports).
void KeepErrorOutput(const char* bytes, std::size_t n, std::string* error_output) {
  error_output->append(bytes, n);
  if (error_output->size() > 4 * kKeptErrorBytes) error_output->erase(0, error_output->size() - kKeptErrorBytes);
}

// Runs argv[0] with stdin and stdout on /dev/null and stderr into
// *error_output; returns the wait status, or -1 when it could not be started.
int RunWithoutShell(const std::vector<std::string>& argv, std::string* error_output) {
  int pipe_fd[2];
  if (::pipe2(pipe_fd, O_CLOEXEC) != 0) return -1;
  const pid_t pid = SpawnWithoutShell(argv, -1, pipe_fd[1], false);
  ::close(pipe_fd[1]);
  if (pid < 0) {
    ::close(pipe_fd[0]);
    return -1;
  }
  char buffer[4096];
  for (;;) {
    const ssize_t n = ::read(pipe_fd[0], buffer, sizeof buffer);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    KeepErrorOutput(buffer, static_cast<std::size_t>(n), error_output);
  }
  ::close(pipe_fd[0]);
  return WaitFor(pid);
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

namespace {

// The .gp file next to png, and how to name it as gnuplot's argument.
std::filesystem::path ScriptPath(const std::filesystem::path& png) {
  std::filesystem::path gp = png;
  gp.replace_extension(".gp");
  return gp;
}

// Why a gnuplot run failed, from its wait status (-1: not started).
std::string Failure(int status, const std::filesystem::path& gp, const std::string& errors) {
  const std::string how = status < 0            ? "could not be started"
                          : WIFEXITED(status)   ? "exited with status " + std::to_string(WEXITSTATUS(status))
                          : WIFSIGNALED(status) ? "was killed by signal " + std::to_string(WTERMSIG(status))
                                                : "failed";
  return "gnuplot " + how + " on " + gp.string() + (errors.empty() ? "" : ": " + Tail(errors));
}

}  // namespace

bool RunGnuplot(const std::string& script, const std::filesystem::path& png, std::string* why) {
  if (!GnuplotAvailable()) {
    if (why != nullptr) *why = "gnuplot is not installed (apt-get install gnuplot-nox)";
    return false;
  }
  const std::filesystem::path gp = ScriptPath(png);
  ReplaceFileAtomically(gp, script);
  // A relative path starting with '-' would read as an option.
  const std::string gp_argument = gp.is_absolute() ? gp.string() : (std::filesystem::path(".") / gp).string();
  std::string errors;
  const int status = RunWithoutShell({"gnuplot", gp_argument}, &errors);
  const bool ok = status >= 0 && WIFEXITED(status) && WEXITSTATUS(status) == 0;
  if (why != nullptr) *why = ok ? Tail(errors) : Failure(status, gp, errors);
  return ok;
}

GnuplotSession::GnuplotSession() {
  if (!GnuplotAvailable()) return;
  int in[2], err[2];
  if (::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, in) != 0) return;
  if (::pipe2(err, O_CLOEXEC) != 0) {
    ::close(in[0]), ::close(in[1]);
    return;
  }
  pid_ = SpawnWithoutShell({"gnuplot"}, in[1], err[1], true);
  ::close(in[1]), ::close(err[1]);
  if (pid_ < 0) {
    ::close(in[0]), ::close(err[0]);
    return;
  }
  in_ = in[0], err_ = err[0];
  marker_ = "sera-gnuplot-done-" + std::to_string(::getpid()) + "-";
  // cairo's fonts load at the first text drawn: a picture of a few pixels
  // has them ready (its output is read, and dropped, by the first Draw).
  Send("set terminal pngcairo size 64,64 font ',10'\nset output '/dev/null'\nset xrange [0:1]\nset yrange [0:1]\n"
       "plot 0.5 title 'x'\nunset output\n" + Done());
}

GnuplotSession::~GnuplotSession() { End(); }

bool GnuplotSession::running() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return pid_ > 0;
}

std::string GnuplotSession::Done() {
  // The output closed and the messages back on stderr whatever the script
  // did, then a line only this session prints, with the draw's error count.
  return "unset multiplot\nunset output\nset print\nprint '" + marker_ + std::to_string(++sent_) +
         "', GPVAL_ERRNO\n";
}

bool GnuplotSession::Send(const std::string& commands) {
  std::size_t sent = 0;
  while (sent < commands.size()) {
    // MSG_NOSIGNAL: a gnuplot that has ended is a failed draw, not a SIGPIPE.
    const ssize_t n = ::send(in_, commands.data() + sent, commands.size() - sent, MSG_NOSIGNAL);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    sent += static_cast<std::size_t>(n);
  }
  return true;
}

bool GnuplotSession::Await(long answer, std::string* output, long* errors) {
  const std::string line_start = marker_ + std::to_string(answer) + " ";
  for (;;) {
    // Whole lines only: the marker is a line of its own.
    for (std::size_t start = 0, end; (end = unread_.find('\n', start)) != std::string::npos; start = end + 1) {
      if (unread_.compare(start, line_start.size(), line_start) != 0) continue;
      *errors = std::strtol(unread_.c_str() + start + line_start.size(), nullptr, 10);
      output->append(unread_, 0, start);
      unread_.erase(0, end + 1);
      awaited_ = answer;
      return true;
    }
    // No marker yet: only the end of a long output is kept (a failure
    // reports its end; the marker line is shorter than what stays).
    if (unread_.size() > 4 * kKeptErrorBytes) unread_.erase(0, unread_.size() - kKeptErrorBytes);
    char buffer[4096];
    const ssize_t n = ::read(err_, buffer, sizeof buffer);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    unread_.append(buffer, static_cast<std::size_t>(n));
  }
}

bool GnuplotSession::Answer(const std::string& commands, std::string* output, long* errors) {
  // The warm-up's answer, not read yet, is read and dropped first.
  std::string dropped;
  long dropped_errors = 0;
  while (awaited_ < sent_)
    if (!Await(awaited_ + 1, &dropped, &dropped_errors)) return false;
  return Send(commands + Done()) && Await(sent_, output, errors);
}

void GnuplotSession::End() {
  if (pid_ <= 0) return;
  ::close(in_);  // gnuplot ends at the end of its input
  ::close(err_);
  WaitFor(pid_);
  pid_ = -1, in_ = err_ = -1;
}

bool GnuplotSession::Draw(const std::string& script, const std::filesystem::path& png, std::string* why) {
  std::unique_lock<std::mutex> lock(mutex_);
  if (pid_ > 0) {
    const std::filesystem::path gp = ScriptPath(png);
    ReplaceFileAtomically(gp, script);
    std::string output;
    long errors = 0;
    // Every draw starts from gnuplot's defaults, as a gnuplot of its own would.
    if (Answer("reset session\nreset errors\nload " + GnuplotPath(gp) + "\n", &output, &errors)) {
      if (why != nullptr) *why = errors == 0 ? Tail(output) : "gnuplot failed on " + gp.string() + ": " + Tail(output);
      return errors == 0;
    }
    // The process ended (killed, say): this draw and the later ones run a
    // gnuplot of their own, as without a session.
    End();
  }
  lock.unlock();
  return RunGnuplot(script, png, why);
}

}  // namespace sera::toolbox
