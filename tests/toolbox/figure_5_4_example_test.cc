// Runs examples/figure_5_4.cc on a small budget so that it cannot rot, and
// checks what Figure 5.4 shows: a trade-off front of flying gain sets from A
// (least G1) to B (least G2), against a front read back from its pareto.csv.
#include <filesystem>
#include <algorithm>
#include <array>
#include <cstdio>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include "tests/common/cli_run.h"

TEST(Figure54Example, FrontRunsFromAToB) {
  const std::string out = ::testing::TempDir() + "/figure_5_4";
  std::filesystem::remove_all(out);  // a run of an earlier suite would be refused
  const sera::testing::CliRun run =
      sera::testing::RunShell(std::string(SERA_EXAMPLES_DIR) + "/example_figure_5_4 16 6 " + out);
  const std::string& output = run.output;
  ASSERT_EQ(run.exit_code, 0) << output;
  EXPECT_NE(output.find("every row flying: yes"), std::string::npos) << output;
  std::smatch a, b;
  ASSERT_TRUE(std::regex_search(output, a, std::regex("\nA +([0-9.e+]+) +([0-9.e+-]+)"))) << output;
  ASSERT_TRUE(std::regex_search(output, b, std::regex("\nB +([0-9.e+]+) +([0-9.e+-]+)"))) << output;
  EXPECT_LE(std::stod(a[1]), std::stod(b[1]));  // A: least G1
  EXPECT_GE(std::stod(a[2]), std::stod(b[2]));  // B: least G2
  // The front read back: its G1 minimum and G2 minimum are A's and B's.
  std::ifstream csv(out + "/pareto.csv");
  std::string header, line;
  std::getline(csv, header);
  std::vector<std::string> names;
  for (std::stringstream h(header); std::getline(h, line, ',');) names.push_back(line);
  const int g1 = std::find(names.begin(), names.end(), "g1") - names.begin();
  const int g2 = std::find(names.begin(), names.end(), "g2") - names.begin();
  double min_g1 = 1e300, min_g2 = 1e300;
  while (std::getline(csv, line)) {
    std::vector<std::string> cells;
    for (std::stringstream c(line); std::getline(c, header, ',');) cells.push_back(header);
    min_g1 = std::min(min_g1, std::stod(cells[g1]));
    min_g2 = std::min(min_g2, std::stod(cells[g2]));
  }
  EXPECT_NEAR(min_g1, std::stod(a[1]), 1e-5 * min_g1);
  EXPECT_NEAR(min_g2, std::stod(b[2]), 1e-5 * min_g2);
}
