// `sera tune` end to end: outputs, thread-count independence, resume, and the
// default case's front against the seed's expert set 4.
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "cli_run.h"
#include <nlohmann/json.hpp>

namespace {

using sera::testing::CliRun;
using sera::testing::Sera;

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A short scenario keeps these runs to a second or two.
std::string ShortConfig() {
  const std::string path = ::testing::TempDir() + "/tune_short.yaml";
  std::ofstream(path) << "scenario:\n  duration_s: 4\ntuning:\n  population: 12\n  generations: 4\n";
  return path;
}

TEST(SeraTune, WritesFrontSummaryAndPlots) {
  const std::string out = ::testing::TempDir() + "/tune_outputs";
  std::filesystem::remove_all(out);
  const CliRun run = Sera("tune --config " + ShortConfig() + " --quiet --threads 1 --out " + out);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  std::ifstream csv(out + "/pareto.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header.rfind("kp_x,ki_x,kd_x,kp_y,", 0), 0u) << header;
  EXPECT_NE(header.find("kd_eta3,g1,g2,"), std::string::npos) << header;
  EXPECT_NE(header.find(",status"), std::string::npos) << header;
  int rows = 0;
  for (std::string line; std::getline(csv, line);) ++rows;
  EXPECT_GE(rows, 1);
  const auto summary = nlohmann::json::parse(std::ifstream(out + "/summary.json"));
  for (const char* key : {"settings", "seed", "evaluations", "diverged_evaluations", "wall_time_s", "history",
                          "hypervolume_reference_point", "point_a_min_g1", "point_b_min_g2", "knee",
                          "manual_set1", "manual_set4", "front_indices_dominating_set4_in_g1_and_g2"})
    EXPECT_TRUE(summary.contains(key)) << key;
  EXPECT_EQ(summary["evaluations"], 12 * 5);
  EXPECT_EQ(summary["history"].size(), 5u);
  EXPECT_EQ(summary["manual_set1"]["metrics"]["status"], "diverged");
  EXPECT_TRUE(std::filesystem::exists(out + "/pareto.png"));
  EXPECT_TRUE(std::filesystem::exists(out + "/responses.png"));
  // Any row of the front flies again with sera simulate.
  const CliRun fly = Sera("simulate --gains " + out + "/pareto.csv --row 0");
  EXPECT_EQ(fly.exit_code, 0) << fly.output;
}

TEST(SeraTune, FrontIsIdenticalForOneAndTwoThreads) {
  const std::string one = ::testing::TempDir() + "/tune_t1", two = ::testing::TempDir() + "/tune_t2";
  ASSERT_EQ(Sera("tune --config " + ShortConfig() + " --quiet --threads 1 --seed 7 --out " + one).exit_code, 0);
  ASSERT_EQ(Sera("tune --config " + ShortConfig() + " --quiet --threads 2 --seed 7 --out " + two).exit_code, 0);
  EXPECT_EQ(ReadFile(one + "/pareto.csv"), ReadFile(two + "/pareto.csv"));
  const std::string other = ::testing::TempDir() + "/tune_s8";
  ASSERT_EQ(Sera("tune --config " + ShortConfig() + " --quiet --threads 2 --seed 8 --out " + other).exit_code, 0);
  EXPECT_NE(ReadFile(one + "/pareto.csv"), ReadFile(other + "/pareto.csv"));
}

TEST(SeraTune, ResumedRunEndsWithTheUninterruptedFront) {
  const std::string dir = ::testing::TempDir();
  const std::string checkpoint = dir + "/tune.ckpt";
  std::filesystem::remove(checkpoint);
  ASSERT_EQ(Sera("tune --config " + ShortConfig() + " --quiet --generations 2 --checkpoint " + checkpoint +
                 " --out " + dir + "/tune_part").exit_code, 0);
  const CliRun resumed = Sera("tune --config " + ShortConfig() + " --quiet --generations 4 --checkpoint " +
                              checkpoint + " --resume --out " + dir + "/tune_resumed");
  ASSERT_EQ(resumed.exit_code, 0) << resumed.output;
  ASSERT_EQ(Sera("tune --config " + ShortConfig() + " --quiet --generations 4 --out " + dir + "/tune_whole").exit_code, 0);
  EXPECT_EQ(ReadFile(dir + "/tune_resumed/pareto.csv"), ReadFile(dir + "/tune_whole/pareto.csv"));
}

TEST(SeraTune, BadInputExitsWithTwo) {
  CliRun run = Sera("tune --population 2");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.output.find("--population"), std::string::npos) << run.output;
  run = Sera("tune --objectives g1");
  EXPECT_EQ(run.exit_code, 2);
  run = Sera("tune --resume");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.output.find("--checkpoint"), std::string::npos) << run.output;
  const std::string bad = ::testing::TempDir() + "/tune_bad.yaml";
  std::ofstream(bad) << "tuning:\n  mutation_probability: 2\n";
  run = Sera("tune --config " + bad);
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.output.find("tuning.mutation_probability"), std::string::npos) << run.output;
}

// The acceptance check on the seed's own case (Table 5.1, §5.5,
// Table 5.2 settings): the front holds gain sets better than the expert's
// manual set 4 in both objectives. This is the full default run.
TEST(SeraTune, DefaultCaseFrontDominatesManualSet4) {
  const std::string out = ::testing::TempDir() + "/tune_default";
  const CliRun run = Sera("tune --quiet --threads 0 --out " + out);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const auto summary = nlohmann::json::parse(std::ifstream(out + "/summary.json"));
  EXPECT_EQ(summary["evaluations"], 60 * 51);
  EXPECT_GE(summary["front_indices_dominating_set4_in_g1_and_g2"].size(), 1u) << run.output;
  const double set4_g1 = summary["manual_set4"]["objectives"]["g1"];
  const double set4_g2 = summary["manual_set4"]["objectives"]["g2"];
  EXPECT_LT(summary["knee"]["objectives"]["g1"].get<double>(), set4_g1);
  EXPECT_LT(summary["knee"]["objectives"]["g2"].get<double>(), set4_g2);
}

}  // namespace
