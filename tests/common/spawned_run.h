#pragma once
// A `sera` run started in the background with its output in a log file, and
// the checkpoint watch that lets a test signal it mid-run: the end-to-end
// tests of the checkpoint guarantees (sera optimize, sera tune).
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "sera/toolbox/io/checkpoint.h"
#include "tests/common/test_files.h"

extern char** environ;

namespace sera::testing {

struct SpawnedResult {
  int exit_code = -1;  // 128 + the signal when a signal ended it
  std::string output;  // stdout and stderr
};

/// Starts `sera args...` with stdout and stderr going to log.
inline pid_t SpawnSera(const std::vector<std::string>& args, const std::filesystem::path& log) {
  std::vector<std::string> argv_strings = {SERA_BINARY};
  argv_strings.insert(argv_strings.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& s : argv_strings) argv.push_back(s.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, SERA_BINARY, &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  EXPECT_EQ(rc, 0) << "cannot start " << SERA_BINARY;
  return pid;
}

inline int WaitStatus(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return status;
}

inline SpawnedResult RunSeraLogged(const std::vector<std::string>& args, const std::filesystem::path& log) {
  const int status = WaitStatus(SpawnSera(args, log));
  SpawnedResult result;
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  result.output = ReadText(log);
  return result;
}

/// Waits until the checkpoint at path holds at least `generation` completed
/// generations. Reading it while the run replaces it also checks atomicity:
/// every read must see a whole, valid checkpoint.
inline bool WaitForGeneration(const std::filesystem::path& path, int generation, std::chrono::seconds limit) {
  const auto deadline = std::chrono::steady_clock::now() + limit;
  while (std::chrono::steady_clock::now() < deadline) {
    if (std::filesystem::exists(path)) {
      int seen = -1;
      EXPECT_NO_THROW(seen = sera::toolbox::ReadNsga2Checkpoint(path).state.generation);
      if (seen >= generation) return true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return false;
}

/// Starts the run, waits until its checkpoint has reached `generation`, then
/// sends signal_number at once (at whatever point of the next generation or
/// checkpoint write the run is). Returns the wait status.
inline int InterruptAt(const std::vector<std::string>& args, const std::filesystem::path& checkpoint,
                       const std::filesystem::path& log, int generation, int signal_number) {
  const pid_t pid = SpawnSera(args, log);
  const bool reached = WaitForGeneration(checkpoint, generation, std::chrono::seconds(120));
  kill(pid, signal_number);
  const int status = WaitStatus(pid);
  EXPECT_TRUE(reached) << ReadText(log);
  return status;
}

}  // namespace sera::testing
