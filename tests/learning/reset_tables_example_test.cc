// Runs examples/reset_tables.cc so that it cannot rot: it must print the four
// tables beside the seed's numbers and find every checked claim holding.
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace {

using ::testing::HasSubstr;
using ::testing::Not;

struct Result {
  int code = -1;
  std::string output;
};

Result RunExample(const std::string& args) {
  // Examples are built into <build>/examples/, next to <build>/sera.
  const std::filesystem::path exe =
      std::filesystem::path(SERA_BINARY).parent_path() / "examples" / "example_reset_tables";
  Result r;
  if (!std::filesystem::exists(exe)) {
    r.output = "missing " + exe.string() + " (build the example_reset_tables target)";
    return r;
  }
  FILE* pipe = popen((exe.string() + " " + args + " 2>&1").c_str(), "r");
  if (pipe == nullptr) return r;
  char buffer[4096];
  while (std::fgets(buffer, sizeof buffer, pipe) != nullptr) r.output += buffer;
  const int status = pclose(pipe);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

TEST(ResetTablesExample, PrintsTables41To44AndTheClaimsHold) {
  for (const char* args : {"", "--boundary stay"}) {
    const Result r = RunExample(args);
    ASSERT_EQ(r.code, 0) << r.output;
    for (const char* table : {"Table 4.1", "Tables 4.2 and 4.3: 4x4", "Tables 4.2 and 4.3: 11x11",
                              "Table 4.4"}) {
      EXPECT_THAT(r.output, HasSubstr(table));
    }
    // The seed's numbers are read from examples/seed_tables/ and printed in brackets.
    EXPECT_THAT(r.output, HasSubstr("(6200)"));
    EXPECT_THAT(r.output, HasSubstr("(345.5)"));
    EXPECT_THAT(r.output, HasSubstr("(2294)"));
    EXPECT_THAT(r.output, HasSubstr("All checked claims hold."));
    EXPECT_THAT(r.output, Not(HasSubstr("DOES NOT HOLD")));
  }
  EXPECT_EQ(RunExample("--bogus").code, 2);
}

}  // namespace
