#pragma once
// Runs the `sera` executable under test with arguments and collects its exit
// code and combined stdout/stderr, for the end-to-end CLI tests.

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace sera::testing {

struct CliRun {
  int exit_code;
  std::string output;
};

inline CliRun Sera(const std::string& args) {
  const std::string command = std::string(SERA_BINARY) + " " + args + " 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  std::string output;
  std::array<char, 4096> buffer{};
  while (size_t n = fread(buffer.data(), 1, buffer.size(), pipe)) output.append(buffer.data(), n);
  return {WEXITSTATUS(pclose(pipe)), output};
}

}  // namespace sera::testing
