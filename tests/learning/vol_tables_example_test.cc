// Runs examples/vol_tables.cc so that it cannot rot, and checks what its
// Table 3.1 says: the baselines' invariants (always learning decides to learn
// at all 100 steps and is never forced to, no learning never decides to), the
// accuracy of always learning equal to the share of steps that needed
// learning, and every claim's printed verdict recomputed from the printed
// means (within their printed precision).
#include <sys/wait.h>

#include <cmath>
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
  const std::filesystem::path exe = std::filesystem::path(SERA_EXAMPLES_DIR) / "example_vol_tables";
  if (!std::filesystem::exists(exe)) return {-1, "missing " + exe.string() + " (build the example_vol_tables target)"};
  return sera::testing::RunShell(exe.string() + " " + args);
}

struct MeanSd {
  double mean = NAN;
  double sd = NAN;
};

// Strategy label -> its cells (mean ± sd, a trailing % dropped), in column order,
// for the rows of the table whose header line starts with "strategy" after `title`.
std::map<std::string, std::vector<MeanSd>> ParseTable(const std::string& output, const std::string& title) {
  std::map<std::string, std::vector<MeanSd>> table;
  std::istringstream in(output);
  bool inside = false, header = false;
  const std::regex cell(R"(([0-9.]+)%? ± ([0-9.]+)%?)");
  for (std::string line; std::getline(in, line);) {
    if (!inside) {
      inside = line.find(title) != std::string::npos;
      continue;
    }
    if (!header) {
      header = line.rfind("strategy", 0) == 0;
      continue;
    }
    std::smatch first;
    // A blank line or the prose after a table ("... 29.1 ± 5.1 of 100 ...") ends it.
    if (line.empty() || line.rfind("Steps that", 0) == 0 || !std::regex_search(line, first, cell)) break;
    // The label is all before the first cell, less the padding.
    std::string label = line.substr(0, static_cast<std::size_t>(first.position(0)));
    label.erase(label.find_last_not_of(' ') + 1);
    std::vector<MeanSd> cells;
    for (auto it = std::sregex_iterator(line.begin(), line.end(), cell); it != std::sregex_iterator(); ++it) {
      cells.push_back({std::stod((*it)[1].str()), std::stod((*it)[2].str())});
    }
    table[label] = cells;
  }
  return table;
}

std::string Verdict(const std::string& output, const std::string& claim) {
  const std::regex line(R"(\[(holds|DOES NOT HOLD)\] )" + claim);
  std::smatch m;
  return std::regex_search(output, m, line) ? m[1].str() : "missing";
}

std::string Expected(bool holds) { return holds ? "holds" : "DOES NOT HOLD"; }

// Means are printed with one decimal: a comparison closer than that is not decided here.
constexpr double kPrinted = 0.05 + 1e-9;
bool Decided(double a, double b) { return std::abs(a - b) > kPrinted; }

constexpr int kDecisions = 0, kAccuracy = 1, kFailures = 2;
constexpr int kForced = 1;  // second table: accuracy (failure label), forced learnings, episodes

// The baselines' invariants and every claim's verdict from the printed means.
void ExpectTable31HoldsTogether(const sera::testing::CliRun& r) {
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto table = ParseTable(r.output, "Table 3.1");
  const auto second = ParseTable(r.output, "The same runs with the other label");
  ASSERT_EQ(table.size(), 11u) << r.output;
  ASSERT_EQ(second.size(), 11u) << r.output;
  for (const auto& [label, cells] : table) ASSERT_EQ(cells.size(), 3u) << label << "\n" << r.output;

  // The baselines, by definition: 100 steps.
  const auto& always = table.at("Always Learning");
  const auto& never = table.at("No Learning");
  EXPECT_EQ(always[kDecisions].mean, 100.0);
  EXPECT_EQ(always[kDecisions].sd, 0.0);
  EXPECT_EQ(never[kDecisions].mean, 0.0);
  EXPECT_EQ(never[kDecisions].sd, 0.0);
  EXPECT_EQ(second.at("Always Learning")[kForced].mean, 0.0) << "always learning is never forced to learn";
  EXPECT_GT(second.at("No Learning")[kForced].mean, 0.0) << "no learning is forced to learn after failures";
  // Deciding "learn" at every step is right exactly at the steps that needed it.
  std::smatch needed;
  ASSERT_TRUE(std::regex_search(r.output, needed,
                                std::regex(R"(Steps that needed learning, under always learning: ([0-9.]+) ± ([0-9.]+) of 100)")))
      << r.output;
  EXPECT_NEAR(always[kAccuracy].mean, std::stod(needed[1].str()), kPrinted);
  EXPECT_NEAR(always[kAccuracy].sd, std::stod(needed[2].str()), kPrinted);
  for (const auto& [label, cells] : table) {
    EXPECT_GE(cells[kAccuracy].mean, 0.0) << label;
    EXPECT_LE(cells[kAccuracy].mean, 100.0) << label;
    EXPECT_LE(cells[kDecisions].mean, 100.0) << label;
  }

  // Each claim's verdict, from the printed means.
  bool most_failures = true, lowest_accuracy = true;
  for (const auto& [label, cells] : table) {
    most_failures = most_failures && cells[kFailures].mean <= always[kFailures].mean;
    lowest_accuracy = lowest_accuracy && cells[kAccuracy].mean >= always[kAccuracy].mean;
  }
  EXPECT_EQ(Verdict(r.output, "always learning has the most failures"), Expected(most_failures));
  EXPECT_EQ(Verdict(r.output, "always learning has the lowest decision accuracy"), Expected(lowest_accuracy));
  bool nn_fewer = true, nn_below_never = true, pessimistic_least = true, decided = true;
  for (const char* form : {"Optimistic", "Realistic", "Pessimistic"}) {
    const auto& nn = table.at(std::string(form) + " with NN (K=4)");
    const auto& mle = table.at(std::string(form) + " with MLE");
    decided = decided && Decided(nn[kFailures].mean, mle[kFailures].mean) &&
              Decided(nn[kDecisions].mean, mle[kDecisions].mean) &&
              Decided(nn[kFailures].mean, never[kFailures].mean);
    nn_fewer = nn_fewer && nn[kFailures].mean < mle[kFailures].mean && nn[kDecisions].mean < mle[kDecisions].mean;
    nn_below_never = nn_below_never && nn[kFailures].mean < never[kFailures].mean;
  }
  for (const char* model : {"MLE", "NN (K=4)", "Bayes"}) {
    const double p = table.at(std::string("Pessimistic with ") + model)[kDecisions].mean;
    pessimistic_least = pessimistic_least && p <= table.at(std::string("Optimistic with ") + model)[kDecisions].mean &&
                        p <= table.at(std::string("Realistic with ") + model)[kDecisions].mean;
  }
  if (decided) {
    EXPECT_EQ(Verdict(r.output, "NN-based VOL has fewer failures and fewer decisions to learn than MLE-based VOL"),
              Expected(nn_fewer));
    EXPECT_EQ(Verdict(r.output, "every VOL variant with the NN model has fewer failures than no learning"),
              Expected(nn_below_never));
  }
  EXPECT_EQ(Verdict(r.output, "the pessimistic strategy learns least"), Expected(pessimistic_least));
  // The closing count agrees with the verdicts printed.
  int not_holding = 0;
  for (std::size_t at = r.output.find("[DOES NOT HOLD]"); at != std::string::npos;
       at = r.output.find("[DOES NOT HOLD]", at + 1)) {
    ++not_holding;
  }
  EXPECT_THAT(r.output, HasSubstr(std::to_string(not_holding) + " of the seed's claims do not hold"));

  // The seed's numbers (dissertation Table 3.1) in brackets.
  EXPECT_THAT(r.output, HasSubstr("(253±59)"));
  EXPECT_THAT(r.output, HasSubstr("(84%±11%)"));
}

// The default reading is single, the one under which Figs. 3.5 and 3.6
// reproduce (docs/learning.md): 1 of the 4 first picks counted dangerous.
TEST(VolTablesExample, Table31KeepsTheBaselinesInvariantsAndVerdictsFollowTheNumbers) {
  const sera::testing::CliRun r = RunExample("");
  ExpectTable31HoldsTogether(r);
  EXPECT_THAT(r.output, HasSubstr("|a_d|/|A| read as single"));
  EXPECT_THAT(r.output, HasSubstr("(|a_d|/|A| = 0.25,"));
  EXPECT_EQ(RunExample("--bogus").exit_code, 2);
}

// The former default, the start state's share (3 of 4 first picks fail),
// re-checked the same way.
TEST(VolTablesExample, TheStartStateReadingIsCheckedTheSameWay) {
  const sera::testing::CliRun r = RunExample("--dangerous-share start");
  ExpectTable31HoldsTogether(r);
  EXPECT_THAT(r.output, HasSubstr("|a_d|/|A| read as start"));
  EXPECT_THAT(r.output, HasSubstr("(|a_d|/|A| = 0.75,"));
  const sera::testing::CliRun bad = RunExample("--dangerous-share everything");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_THAT(bad.output, HasSubstr("--dangerous-share: expected single, start or path"));
}

}  // namespace
