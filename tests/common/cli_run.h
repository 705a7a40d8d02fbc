#pragma once
// Runs the `sera` executable under test (or an example program) with
// arguments and collects its exit code and combined stdout/stderr, for the
// end-to-end tests.
//
// RunShell("prog args") runs a command line through the shell;
// Sera("tune --quiet") runs sera through the shell (arguments split by it);
// SeraArgv({"tune", "--out", "any 'text'"}) passes each argument as is, no
// shell; StartSera(...) runs one in the background (a RunningSera) for tests
// of concurrent runs and signals.

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <string>
#include <vector>

namespace sera::testing {

struct CliRun {
  /// The exit status, or 128 + the signal when a signal ended it (the
  /// shell's convention), so a crash never reads as exit 0.
  int exit_code;
  std::string output;
  bool signaled = false;
};

inline CliRun FromWaitStatus(int status, std::string output) {
  if (WIFEXITED(status)) return {WEXITSTATUS(status), std::move(output), false};
  if (WIFSIGNALED(status)) return {128 + WTERMSIG(status), std::move(output), true};
  return {-1, std::move(output), false};
}

/// A command line run through the shell, stderr joined to stdout.
inline CliRun RunShell(const std::string& command_line) {
  const std::string command = command_line + " 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return {-1, "popen failed: " + command, false};
  std::string output;
  std::array<char, 4096> buffer{};
  while (size_t n = fread(buffer.data(), 1, buffer.size(), pipe)) output.append(buffer.data(), n);
  // popen runs a shell, which reports a signal-killed child as 128 + signal.
  return FromWaitStatus(pclose(pipe), output);
}

inline CliRun Sera(const std::string& args) { return RunShell(std::string(SERA_BINARY) + " " + args); }

/// A sera process started in the background; Wait() collects it.
class RunningSera {
 public:
  explicit RunningSera(const std::vector<std::string>& args) : RunningSera(SERA_BINARY, args) {}
  /// Any program (found on PATH when it names no folder), no shell.
  RunningSera(const std::string& program, const std::vector<std::string>& args) {
    std::vector<std::string> argv = {program};
    argv.insert(argv.end(), args.begin(), args.end());
    std::vector<char*> raw;
    for (std::string& a : argv) raw.push_back(a.data());
    raw.push_back(nullptr);
    int fds[2];
    if (pipe(fds) != 0) return;
    pid_ = fork();
    if (pid_ == 0) {
      dup2(fds[1], 1);
      dup2(fds[1], 2);
      close(fds[0]);
      close(fds[1]);
      execvp(raw[0], raw.data());
      _exit(127);
    }
    close(fds[1]);
    fd_ = fds[0];
  }
  RunningSera(const RunningSera&) = delete;
  RunningSera& operator=(const RunningSera&) = delete;
  ~RunningSera() {
    if (pid_ > 0 && !waited_) {
      kill(pid_, SIGKILL);
      Wait();
    }
  }
  void Signal(int signal_number) const { kill(pid_, signal_number); }
  CliRun Wait() {
    std::string output;
    std::array<char, 4096> buffer{};
    ssize_t n;
    while ((n = read(fd_, buffer.data(), buffer.size())) > 0) output.append(buffer.data(), static_cast<size_t>(n));
    close(fd_);
    int status = 0;
    waitpid(pid_, &status, 0);
    waited_ = true;
    return FromWaitStatus(status, output);
  }

 private:
  pid_t pid_ = -1;
  int fd_ = -1;
  bool waited_ = false;
};

/// Runs sera with exactly these arguments (no shell) and waits.
inline CliRun SeraArgv(const std::vector<std::string>& args) { return RunningSera(args).Wait(); }

/// Runs any program with exactly these arguments (no shell) and waits.
inline CliRun ProgramArgv(const std::string& program, const std::vector<std::string>& args) {
  return RunningSera(program, args).Wait();
}

}  // namespace sera::testing
