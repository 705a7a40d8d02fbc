// Runs examples/custom_problem.cc so that it cannot rot.

#include <cstdio>
#include <filesystem>
#include <regex>
#include <string>

#include <gtest/gtest.h>
#include "tests/common/cli_run.h"

namespace {

std::string ExampleBinary(const std::string& name) {
  return (std::filesystem::path(SERA_EXAMPLES_DIR) / ("example_" + name)).string();
}

TEST(CustomProblemExample, RunsAndFindsAFeasibleFront) {
  const std::string binary = ExampleBinary("custom_problem");
  ASSERT_TRUE(std::filesystem::exists(binary)) << binary << " is missing: build the example_custom_problem target";
  const sera::testing::CliRun run = sera::testing::RunShell(binary);
  const std::string& output = run.output;
  EXPECT_EQ(run.exit_code, 0) << output;
  EXPECT_NE(output.find("nsga2 on bnh: max_iterations"), std::string::npos) << output;
  EXPECT_NE(output.find("knee: x = ("), std::string::npos) << output;
  // Every point of the final front is feasible, and there are many.
  std::smatch match;
  ASSERT_TRUE(std::regex_search(output, match, std::regex(R"((\d+) solution\(s\), (\d+) feasible)"))) << output;
  EXPECT_EQ(match[1], match[2]) << output;
  EXPECT_GE(std::stoi(match[1]), 80) << output;
}

}  // namespace
