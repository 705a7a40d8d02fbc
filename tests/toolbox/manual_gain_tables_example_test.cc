// Runs examples/manual_gain_tables.cc so that it cannot rot, and checks what
// its tables must show: sets 1 and 2 (Routh-unstable cascade) diverge, 3 and 4 fly.
#include <array>
#include <cstdio>
#include <regex>
#include <string>

#include <gtest/gtest.h>
#include "tests/common/cli_run.h"

TEST(ManualGainTablesExample, RunsAndShowsWhichSetsFly) {
  const sera::testing::CliRun run = sera::testing::RunShell(std::string(SERA_EXAMPLES_DIR) + "/example_manual_gain_tables");
  const std::string& output = run.output;
  ASSERT_EQ(run.exit_code, 0) << output;
  for (const char* set : {"set1", "set2"}) {
    EXPECT_TRUE(std::regex_search(output, std::regex(std::string("\n") + set + " +diverged"))) << output;
    EXPECT_TRUE(std::regex_search(output, std::regex(std::string(set) + ":.*unstable"))) << output;
  }
  for (const char* set : {"set3", "set4"}) {
    EXPECT_TRUE(std::regex_search(output, std::regex(std::string("\n") + set + " +completed"))) << output;
    EXPECT_TRUE(std::regex_search(output, std::regex(std::string(set) + ":.*-> stable"))) << output;
  }
}
