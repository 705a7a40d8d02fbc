// Runs examples/reset_tables.cc so that it cannot rot, and checks what its
// tables say, not only that they are printed: the invariants of the methods
// (standard Q-learning and FP reset at every failure, MSR and SRR recover
// instead), every claim's printed verdict recomputed from the printed table,
// the boundary option acting on the mazes only, and a reproducible output.
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include "tests/common/cli_run.h"

namespace {

using ::testing::HasSubstr;

sera::testing::CliRun RunExample(const std::string& args) {
  // Examples are built into <build>/examples/, next to <build>/sera.
  const std::filesystem::path exe =
      std::filesystem::path(SERA_BINARY).parent_path() / "examples" / "example_reset_tables";
  if (!std::filesystem::exists(exe)) return {-1, "missing " + exe.string() + " (build the example_reset_tables target)"};
  return sera::testing::RunShell(exe.string() + " " + args);
}

// One printed table: method -> the means of its cells, in column order.
using Table = std::map<std::string, std::vector<double>>;

// The lines after the title line starting with `title`, up to a blank line.
std::vector<std::string> TableLines(const std::string& output, const std::string& title) {
  std::vector<std::string> lines;
  std::istringstream in(output);
  bool inside = false;
  for (std::string line; std::getline(in, line);) {
    if (!inside) {
      inside = line.rfind(title, 0) == 0;
      continue;
    }
    if (line.empty()) break;
    lines.push_back(line);
  }
  return lines;
}

Table ParseTable(const std::string& output, const std::string& title) {
  Table table;
  const std::regex cell(R"(([0-9.]+)(?: ± [0-9.]+)? \([0-9.]+\))");
  const std::vector<std::string> lines = TableLines(output, title);
  for (std::size_t k = 1; k < lines.size(); ++k) {  // lines[0] is the header
    const std::string& line = lines[k];
    const std::string method = line.substr(0, line.find(' '));
    std::vector<double> means;
    for (auto it = std::sregex_iterator(line.begin(), line.end(), cell); it != std::sregex_iterator(); ++it) {
      means.push_back(std::stod((*it)[1].str()));
    }
    table[method] = means;
  }
  return table;
}

// The printed verdict of the claim whose text starts with `claim`.
std::string Verdict(const std::string& output, const std::string& claim) {
  const std::regex line(R"(\[(holds|DOES NOT HOLD)\] )" + claim);
  std::smatch m;
  return std::regex_search(output, m, line) ? m[1].str() : "missing";
}

std::string Expected(bool holds) { return holds ? "holds" : "DOES NOT HOLD"; }

// Columns: mazes (resets, episodes, total steps, failures); blocks (resets, failures, episodes, total steps).
constexpr int kMazeResets = 0, kMazeFailures = 3, kBlockResets = 0, kBlockFailures = 1;

void CheckTables(const std::string& output) {
  const Table maze4 = ParseTable(output, "Tables 4.2 and 4.3: 4x4");
  const Table maze11 = ParseTable(output, "Tables 4.2 and 4.3: 11x11");
  const Table blocks = ParseTable(output, "Table 4.4");
  for (const Table* t : {&maze4, &maze11, &blocks}) {
    ASSERT_EQ(t->size(), 4u) << output;
    for (const auto& [method, cells] : *t) ASSERT_EQ(cells.size(), 4u) << method << "\n" << output;
  }
  // Standard Q-learning and FP have no recovery: on a maze every failure is one reset.
  for (const Table* t : {&maze4, &maze11}) {
    for (const char* method : {"standard", "fp"}) {
      EXPECT_DOUBLE_EQ(t->at(method)[kMazeResets], t->at(method)[kMazeFailures]) << method << "\n" << output;
    }
    // MSR and SRR do fail, and recover instead of resetting.
    for (const char* method : {"msr", "srr"}) {
      EXPECT_GT(t->at(method)[kMazeFailures], 1.0) << method;
      EXPECT_LT(t->at(method)[kMazeResets], 1.0) << method;
    }
  }
  // The claims' verdicts, recomputed from the printed means.
  EXPECT_EQ(Verdict(output, "MSR and SRR need no reset on the 4x4 maze and on blocks"),
            Expected(maze4.at("msr")[kMazeResets] == 0.0 && maze4.at("srr")[kMazeResets] == 0.0 &&
                     blocks.at("msr")[kBlockResets] == 0.0 && blocks.at("srr")[kBlockResets] == 0.0));
  EXPECT_EQ(Verdict(output, "MSR and SRR need almost no reset on the 11x11 maze"),
            Expected(maze11.at("msr")[kMazeResets] < 1.0 && maze11.at("srr")[kMazeResets] < 1.0));
  bool fp_fewer = true, srr_fewer = true;
  for (const auto& [t, resets, failures] :
       {std::tuple{&maze4, kMazeResets, kMazeFailures}, std::tuple{&maze11, kMazeResets, kMazeFailures},
        std::tuple{&blocks, kBlockResets, kBlockFailures}}) {
    fp_fewer = fp_fewer && t->at("fp")[resets] < t->at("standard")[resets] &&
               t->at("fp")[failures] < t->at("standard")[failures];
    srr_fewer = srr_fewer && t->at("srr")[failures] < t->at("msr")[failures];
  }
  EXPECT_EQ(Verdict(output, "FP has fewer resets and failures than standard Q-learning"), Expected(fp_fewer));
  EXPECT_EQ(Verdict(output, "SRR has fewer failures than MSR"), Expected(srr_fewer));
  const Table table41 = ParseTable(output, "Table 4.1");
  ASSERT_EQ(table41.size(), 4u) << output;
  EXPECT_EQ(Verdict(output, "the reset-policy baseline needs more resets than MSR and SRR"),
            Expected(table41.at("reset-policy")[0] > table41.at("msr")[0] &&
                     table41.at("reset-policy")[0] > table41.at("srr")[0]));
  // The closing line agrees with the verdicts.
  const bool any_fails = output.find("[DOES NOT HOLD]") != std::string::npos;
  EXPECT_EQ(output.find("All checked claims hold.") != std::string::npos, !any_fails);
}

TEST(ResetTablesExample, TablesKeepTheMethodsInvariantsAndVerdictsFollowTheNumbers) {
  const sera::testing::CliRun r = RunExample("");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  CheckTables(r.output);
  // The seed's means (dissertation Tables 4.1, 4.2 and 4.4) in brackets.
  EXPECT_THAT(r.output, HasSubstr("(6200)"));
  EXPECT_THAT(r.output, HasSubstr("(345.5)"));
  EXPECT_THAT(r.output, HasSubstr("(2294)"));
  // Seeded: a second run prints the same text.
  EXPECT_EQ(RunExample("").output, r.output);
  EXPECT_EQ(RunExample("--bogus").exit_code, 2);
}

TEST(ResetTablesExample, BoundaryAsAWastedStepActsOnTheMazesOnly) {
  const sera::testing::CliRun failure = RunExample("");
  const sera::testing::CliRun stay = RunExample("--boundary stay");
  ASSERT_EQ(failure.exit_code, 0) << failure.output;
  ASSERT_EQ(stay.exit_code, 0) << stay.output;
  CheckTables(stay.output);
  // Fewer moves fail when the boundary is a wall no more, so standard Q-learning fails less.
  for (const char* title : {"Tables 4.2 and 4.3: 4x4", "Tables 4.2 and 4.3: 11x11"}) {
    EXPECT_LT(ParseTable(stay.output, title).at("standard")[kMazeFailures],
              ParseTable(failure.output, title).at("standard")[kMazeFailures])
        << title;
  }
  // Block stacking has no boundary: its table is the same line for line.
  EXPECT_EQ(TableLines(stay.output, "Table 4.4"), TableLines(failure.output, "Table 4.4"));
}

}  // namespace
