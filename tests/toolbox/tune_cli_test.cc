// `sera tune` end to end: outputs, thread-count independence, resume, and the
// default case's front against the seed's expert set 4.
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>
#include <algorithm>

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
  EXPECT_NE(header.find("kd_eta3,tracking,smoothness,max_position_deviation,tracking_start,overshoot,settling,"
                        "max_tilt,g1,g2,"),
            std::string::npos)
      << header;
  EXPECT_NE(header.find(",status"), std::string::npos) << header;
  int rows = 0;
  for (std::string line; std::getline(csv, line);) ++rows;
  EXPECT_GE(rows, 1);
  const auto summary = nlohmann::json::parse(std::ifstream(out + "/summary.json"));
  for (const char* key : {"settings", "seed", "evaluations", "diverged_evaluations", "wall_time_s", "history",
                          "hypervolume_reference_point", "point_a", "point_b", "knee", "goals", "plants",
                          "manual_set1", "manual_set4", "front_rows_better_than_set4_in_every_objective"})
    EXPECT_TRUE(summary.contains(key)) << key;
  EXPECT_EQ(summary["evaluations"], 12 * 5);
  EXPECT_EQ(summary["history"].size(), 5u);
  EXPECT_EQ(summary["manual_set1"]["metrics"]["status"], "diverged");
  EXPECT_EQ(summary["goals"].size(), 7u);
  EXPECT_TRUE(std::filesystem::exists(out + "/config.yaml"));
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
  run = Sera("tune --objectives g1,speed");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.output.find("speed"), std::string::npos) << run.output;
  run = Sera("tune --resume");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.output.find("--checkpoint"), std::string::npos) << run.output;
  const std::string bad = ::testing::TempDir() + "/tune_bad.yaml";
  std::ofstream(bad) << "tuning:\n  mutation_probability: 2\n";
  run = Sera("tune --config " + bad);
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.output.find("tuning.mutation_probability"), std::string::npos) << run.output;
  // Goals and plants: the field is named.
  const std::pair<const char*, const char*> cases[] = {
      {"tuning:\n  goals:\n    - {type: tracking}\n    - {type: wobble, hard: true}\n", "tuning.goals[1].type"},
      {"tuning:\n  goals:\n    - {type: tracking}\n    - {type: overshoot, max_deg: -5, hard: true}\n",
       "tuning.goals[1].max_deg"},
      {"tuning:\n  goals:\n    - {type: max_tilt, max_deg: 20, hard: true}\n", "tuning.goals"},
      {"tuning:\n  plants:\n    - {payload_kg: 0.1}\n    - {colour: red}\n", "tuning.plants[1].colour"},
      {"tuning:\n  plants:\n    - {payload_kg: -0.1}\n", "tuning.plants[0].payload_kg"},
  };
  for (const auto& [yaml, field] : cases) {
    std::ofstream(bad) << yaml;
    run = Sera("tune --config " + bad + " --quiet");
    EXPECT_EQ(run.exit_code, 2) << yaml << run.output;
    EXPECT_NE(run.output.find(field), std::string::npos) << field << ": " << run.output;
  }
  run = Sera("tune --payloads 0,-1 --quiet");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.output.find("--payloads"), std::string::npos) << run.output;
  run = Sera("tune --initial-population set9 --quiet");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.output.find("--initial-population"), std::string::npos) << run.output;
}

// The seed's objectives stay available: g1, g2 without hard goals (5.25).
TEST(SeraTune, SeedObjectivesKeepTheSeedColumns) {
  const std::string out = ::testing::TempDir() + "/tune_seed_objectives";
  const CliRun run = Sera("tune --config " + ShortConfig() + " --objectives g1,g2 --quiet --threads 1 --out " + out);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  std::ifstream csv(out + "/pareto.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_NE(header.find("kd_eta3,g1,g2,tracking,smoothness,overshoot1_deg"), std::string::npos) << header;
  const auto summary = nlohmann::json::parse(std::ifstream(out + "/summary.json"));
  EXPECT_EQ(summary["goals"].size(), 2u);
}

// A front row flown again from the run folder alone gives that row's goal
// values bit for bit: config.yaml holds every setting.
TEST(SeraTune, SimulateRunRowReproducesTheRowsGoals) {
  const std::string out = ::testing::TempDir() + "/tune_reproduce";
  ASSERT_EQ(Sera("tune --config " + ShortConfig() + " --quiet --threads 2 --out " + out).exit_code, 0);
  for (const char* row : {"0", "knee"}) {
    const std::string fly = out + "/fly_" + row;
    const CliRun run = Sera("simulate --run " + out + " --row " + row + " --out " + fly);
    ASSERT_EQ(run.exit_code, 0) << run.output;
    const auto metrics = nlohmann::json::parse(std::ifstream(fly + "/metrics.json"));
    const auto summary = nlohmann::json::parse(std::ifstream(out + "/summary.json"));
    const int index = std::string(row) == "knee" ? summary["knee"]["front_row"].get<int>() : 0;
    std::ifstream csv(out + "/pareto.csv");
    std::string header, line;
    std::getline(csv, header);
    for (int k = 0; k <= index; ++k) std::getline(csv, line);
    std::vector<std::string> names, cells;
    for (std::stringstream h(header); std::getline(h, line, ',');) names.push_back(line);
    csv.clear();
    csv.seekg(0);
    std::getline(csv, line);
    for (int k = 0; k <= index; ++k) std::getline(csv, line);
    for (std::stringstream c(line); std::getline(c, header, ',');) cells.push_back(header);
    int compared = 0;
    for (const auto& [goal, value] : metrics["goals"].items()) {
      const auto at = std::find(names.begin(), names.end(), goal);
      ASSERT_NE(at, names.end()) << goal;
      const std::string cell = cells[at - names.begin()];
      if (cell.empty()) continue;  // a diverged row
      EXPECT_EQ(std::stod(cell), value.get<double>()) << goal << " row " << row;
      ++compared;
    }
    EXPECT_GE(compared, 2);
  }
}

TEST(SeraTune, WarmStartIsDeterministicAndCounted) {
  const std::string one = ::testing::TempDir() + "/tune_warm1", two = ::testing::TempDir() + "/tune_warm2";
  for (const auto& out : {one, two})
    ASSERT_EQ(Sera("tune --config " + ShortConfig() + " --quiet --initial-population set4,set3 --out " + out).exit_code, 0);
  EXPECT_EQ(ReadFile(one + "/pareto.csv"), ReadFile(two + "/pareto.csv"));
  const auto summary = nlohmann::json::parse(std::ifstream(one + "/summary.json"));
  EXPECT_EQ(summary["initial_population"]["individuals"], 2);
  // A pareto.csv is a population too.
  const std::string three = ::testing::TempDir() + "/tune_warm3";
  const CliRun run = Sera("tune --config " + ShortConfig() + " --quiet --initial-population " + one + "/pareto.csv --out " + three);
  EXPECT_EQ(run.exit_code, 0) << run.output;
}

// The acceptance check on the seed's own case (Table 5.1, §5.5, Table 5.2
// settings, the default goals): the knee meets every default hard goal, and
// flown again from the run folder it keeps the position within 0.1 m after
// t = 10 s. This is the full default run.
TEST(SeraTune, DefaultCaseKneeMeetsEveryHardGoal) {
  const std::string out = ::testing::TempDir() + "/tune_default";
  const CliRun run = Sera("tune --quiet --threads 0 --out " + out);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const auto summary = nlohmann::json::parse(std::ifstream(out + "/summary.json"));
  EXPECT_EQ(summary["evaluations"], 60 * 51);
  ASSERT_FALSE(summary["knee"].is_null()) << run.output;
  EXPECT_TRUE(summary["knee"]["meets_hard_goals"].get<bool>()) << run.output;
  for (const auto& goal : summary["goals"])
    if (goal["hard"].get<bool>()) EXPECT_LE(summary["knee"]["goals"][goal["name"].get<std::string>()].get<double>(), 1.0);
  const std::string fly = out + "/knee";
  ASSERT_EQ(Sera("simulate --run " + out + " --row knee --out " + fly).exit_code, 0);
  std::ifstream csv(fly + "/trajectory.csv");
  std::string line;
  std::getline(csv, line);
  double worst = 0.0;
  while (std::getline(csv, line)) {
    std::vector<double> v;
    for (std::stringstream c(line); std::getline(c, line, ',');) v.push_back(std::stod(line));
    if (v[0] < 10.0) continue;
    worst = std::max(worst, std::hypot(v[1] - v[19], v[2] - v[20], v[3] - v[21]));
  }
  EXPECT_LE(worst, 0.1);
}

}  // namespace
