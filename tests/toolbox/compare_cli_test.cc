// `sera compare` end to end on a short scenario: every method, outputs, errors.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "tests/common/cli_run.h"
#include "tests/common/test_files.h"
#include <nlohmann/json.hpp>

namespace {

using sera::testing::CliRun;
using sera::testing::Sera;

// The seed's case, where set 1 diverges.
std::string ShortConfig() {
  const std::string path = ::testing::TempDir() + "/compare_short.yaml";
  std::ofstream(path) << sera::testing::SeedCaseYaml("  duration_s: 6\n", "tuning:\n  population: 8\n  generations: 2\n");
  return path;
}

// A sample time of 10 us leaves no solve of the MPC (about a millisecond
// each) in real time: every solve is counted over it, and the run says so.
TEST(SeraCompare, AnMpcSolveOverTheSampleTimeIsFlagged) {
  const std::string config = ::testing::TempDir() + "/compare_fast_sampling.yaml";
  const std::string out = ::testing::TempDir() + "/compare_fast_sampling";
  std::filesystem::remove_all(out);
  std::ofstream(config) << "scenario:\n  duration_s: 0.002\n  sample_time_s: 0.00001\n";
  const CliRun run = Sera("compare --config " + config + " --methods mpc --quiet --out " + out);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("OVER T_s"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("solves took longer than the 0.01 ms sample time"), std::string::npos) << run.output;
  const auto real_time = nlohmann::json::parse(std::ifstream(out + "/compare.json"))["methods"]["mpc"]["real_time"];
  EXPECT_EQ(real_time["real_time"], false);
  EXPECT_GT(real_time["solves"].get<int>(), 0);
  EXPECT_EQ(real_time["solves_over_sample_time"], real_time["solves"]);
  EXPECT_NE(sera::testing::ReadText(out + "/compare.csv").find(",mpc_solves_over_sample_time"), std::string::npos);
}

// A missed goal is shown as missed, never as a blank: on the default
// airframe set 4's joints keep oscillating and never settle, so its
// settling times read "never" in the table and label bars.png's panels.
TEST(SeraCompare, AJointThatNeverSettlesIsShownAsNever) {
  const std::string out = ::testing::TempDir() + "/compare_never";
  std::filesystem::remove_all(out);
  const CliRun run = Sera("compare --methods set4 --quiet --out " + out);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const auto metrics = nlohmann::json::parse(std::ifstream(out + "/compare.json"))["methods"]["set4"]["metrics"];
  ASSERT_EQ(metrics["status"], "completed") << metrics.dump();
  ASSERT_TRUE(metrics["settling_time_s"][0].is_null()) << metrics.dump();  // the premise
  EXPECT_NE(run.output.find("never"), std::string::npos) << run.output;
  const std::string bars = sera::testing::ReadText(out + "/bars_plot.dat");
  EXPECT_NE(bars.find("\"set4\""), std::string::npos) << bars;
  EXPECT_NE(bars.find(" never "), std::string::npos) << bars;
  EXPECT_EQ(bars.find(" n/a"), std::string::npos) << bars;  // n/a is for a flight that diverged
}

TEST(SeraCompare, EveryMethodRunsAndIsReported) {
  const std::string out = ::testing::TempDir() + "/compare_all";
  std::filesystem::remove_all(out);
  const CliRun run = Sera("compare --config " + ShortConfig() + " --budget 40 --quiet --out " + out);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  for (const char* method : {"set1", "set4", "nsga2", "nlopt", "ipopt", "mpc"})
    EXPECT_NE(run.output.find(std::string("\n") + method), std::string::npos) << method << "\n" << run.output;
  const auto json = nlohmann::json::parse(std::ifstream(out + "/compare.json"));
  ASSERT_EQ(json["methods"].size(), 6u);
  EXPECT_EQ(json["methods"]["set1"]["metrics"]["status"], "diverged");
  EXPECT_TRUE(json["methods"]["mpc"]["solve_time_ms"]["median"].is_number());
  EXPECT_EQ(json["methods"]["mpc"]["failed_samples"], 0);
  EXPECT_LE(json["methods"]["nlopt"]["simulations_spent"].get<int>(), 40);
  EXPECT_LE(json["methods"]["ipopt"]["simulations_spent"].get<int>(), 40);
  EXPECT_EQ(json["methods"]["nsga2"]["simulations_spent"], 8 * 3);
  // BOBYQA starts from set 4 and keeps the best point: never worse than set 4.
  const double ws_set4 = 1.0;  // set 4 scores 0.5 + 0.5 on its own normalisation
  const auto& nlopt = json["methods"]["nlopt"];
  const double ws = 0.5 * nlopt["metrics"]["g1"].get<double>() / nlopt["scales"]["g1"].get<double>() +
                    0.5 * nlopt["metrics"]["g2"].get<double>() / nlopt["scales"]["g2"].get<double>();
  EXPECT_LE(ws, ws_set4 + 1e-12);
  std::ifstream csv(out + "/compare.csv");
  int lines = 0;
  for (std::string line; std::getline(csv, line);) ++lines;
  EXPECT_EQ(lines, 7);
  for (const char* png : {"links.png", "trajectory.png", "bars.png"})
    EXPECT_TRUE(std::filesystem::exists(out + "/" + png)) << png;
}

TEST(SeraCompare, FrontsSpendTheBudgetAndSayWhatWasSkipped) {
  const std::string out = ::testing::TempDir() + "/compare_fronts";
  std::filesystem::remove_all(out);
  const CliRun run =
      Sera("compare --config " + ShortConfig() + " --methods set4 --fronts --budget 200 --quiet --out " + out);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const auto json = nlohmann::json::parse(std::ifstream(out + "/compare.json"));
  const auto& fronts = json["fronts"];
  // NLopt's epsilon-solves take the constraint (COBYLA) and spend the budget:
  // more than the 6 re-simulations of the solves' results alone (BOBYQA
  // refused the constraint and spent nothing).
  const auto& nlopt = fronts["nlopt_epsilon_sweep"];
  EXPECT_EQ(nlopt["algorithm"], "LN_COBYLA");
  EXPECT_GT(nlopt["simulations"].get<int>(), 100) << nlopt.dump();
  EXPECT_LE(nlopt["simulations"].get<int>(), 200) << nlopt.dump();
  // Starting from set 4, inside the reference box (10 x set 4): a point that flies has a positive hypervolume.
  EXPECT_GE(nlopt["points"].get<int>(), 1) << nlopt.dump();
  EXPECT_GT(nlopt["hypervolume"].get<double>(), 0.0) << nlopt.dump();
  // 200 / 6 solves - 1 = 32 simulations per solve, below Ipopt's 2 * 27 + 1 = 55-simulation stencil.
  const auto& ipopt = fronts["ipopt_epsilon_sweep"];
  ASSERT_TRUE(ipopt.contains("skipped")) << ipopt.dump();
  EXPECT_NE(ipopt["skipped"].get<std::string>().find("2n + 1 = 55"), std::string::npos) << ipopt.dump();
  EXPECT_NE(run.output.find("warning: ipopt_epsilon_sweep skipped"), std::string::npos) << run.output;
  // NSGA-II with the table's settings (population 8, 2 generations: 24 simulations).
  EXPECT_EQ(fronts["nsga2"]["simulations"], 24);
  EXPECT_EQ(fronts["nsga2"]["settings"]["population_size"], 8);
  EXPECT_NE(run.output.find("hypervolume"), std::string::npos) << run.output;
  EXPECT_TRUE(std::filesystem::exists(out + "/fronts.png"));
}

// With nsga2 in the table, the fronts reuse that very run.
TEST(SeraCompare, FrontsReuseTheTablesNsga2Run) {
  const std::string out = ::testing::TempDir() + "/compare_fronts_table";
  std::filesystem::remove_all(out);
  const CliRun run = Sera("compare --config " + ShortConfig() + " --methods nsga2 --fronts --budget 24 --quiet --out " + out);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const auto json = nlohmann::json::parse(std::ifstream(out + "/compare.json"));
  EXPECT_EQ(json["fronts"]["nsga2"]["source"], "the nsga2 row of the table");
  EXPECT_EQ(json["fronts"]["nsga2"]["simulations"], json["methods"]["nsga2"]["simulations_spent"]);
}

// No gain set of tuning.reference_gains flies (set 1 diverges at about
// 2.4 s): the tuners run on unit scales and the hypervolume reference falls
// back to 10 x the largest (G1, G2) over the fronts compared, not an exit.
TEST(SeraCompare, FrontsFallBackWhenNoReferenceFlies) {
  const std::string config = ::testing::TempDir() + "/compare_no_reference.yaml";
  std::ofstream(config) << sera::testing::SeedCaseYaml(
      "  duration_s: 3\n", "tuning:\n  population: 8\n  generations: 2\n  reference_gains: [set1]\n");
  const std::string out = ::testing::TempDir() + "/compare_no_reference";
  std::filesystem::remove_all(out);
  const CliRun run = Sera("compare --config " + config + " --methods nsga2 --fronts --budget 24 --quiet --out " + out);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const auto fronts = nlohmann::json::parse(std::ifstream(out + "/compare.json"))["fronts"];
  EXPECT_EQ(fronts["hypervolume_reference_rule"].get<std::string>().rfind("fallback", 0), 0u)
      << fronts["hypervolume_reference_rule"];
  // Every front point as plotted (6 significant digits).
  std::ifstream dat(out + "/fronts_plot.dat");
  double worst1 = 0.0, worst2 = 0.0;
  int points = 0;
  for (std::string line; std::getline(dat, line);) {
    std::istringstream in(line);
    double a = 0.0, b = 0.0;
    if (line.empty() || line[0] == '#' || !(in >> a >> b) || std::isnan(a)) continue;
    worst1 = std::max(worst1, a);
    worst2 = std::max(worst2, b);
    ++points;
  }
  ASSERT_GT(points, 0);
  EXPECT_NEAR(fronts["hypervolume_reference_point"][0].get<double>(), 10.0 * worst1, 1e-5 * 10.0 * worst1);
  EXPECT_NEAR(fronts["hypervolume_reference_point"][1].get<double>(), 10.0 * worst2, 1e-5 * 10.0 * worst2);
  EXPECT_GT(fronts["nsga2"]["hypervolume"].get<double>(), 0.0);
}

TEST(SeraCompare, KneeFromATuneFolderAndBadInput) {
  const std::string tune = ::testing::TempDir() + "/compare_tune";
  std::filesystem::remove_all(tune);
  // Set 4 opens the population so that the short tune's front has a knee that
  // flies (8 random gain sets over 2 generations may have none).
  ASSERT_EQ(Sera("tune --config " + ShortConfig() + " --initial-population set4 --quiet --out " + tune).exit_code, 0);
  const std::string out = ::testing::TempDir() + "/compare_knee";
  std::filesystem::remove_all(out);  // a run of an earlier suite would be refused
  const CliRun run = Sera("compare --config " + ShortConfig() + " --front " + tune + " --methods nsga2 --quiet --out " + out);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const auto json = nlohmann::json::parse(std::ifstream(out + "/compare.json"));
  const auto summary = nlohmann::json::parse(std::ifstream(tune + "/summary.json"));
  EXPECT_EQ(json["methods"]["nsga2"]["gains"], summary["knee"]["gains"]);
  EXPECT_DOUBLE_EQ(json["methods"]["nsga2"]["metrics"]["g1"].get<double>(),
                   summary["knee"]["metrics"]["g1"].get<double>());
  // A tune folder whose front has no flying row has "knee": null: said so,
  // not reported as a missing gain.
  const std::string no_knee = ::testing::TempDir() + "/compare_tune_no_knee";
  std::filesystem::remove_all(no_knee);
  std::filesystem::copy(tune, no_knee, std::filesystem::copy_options::recursive);
  auto nulled = summary;
  nulled["knee"] = nullptr;
  std::ofstream(no_knee + "/summary.json") << nulled.dump();
  const CliRun null_knee = Sera("compare --config " + ShortConfig() + " --front " + no_knee +
                                " --methods nsga2 --quiet --out " + out + "_null");
  EXPECT_EQ(null_knee.exit_code, 2) << null_knee.output;
  EXPECT_NE(null_knee.output.find("has no knee (its \"knee\" is null"), std::string::npos) << null_knee.output;
  EXPECT_EQ(null_knee.output.find("kp_x"), std::string::npos) << null_knee.output;
  CliRun bad = Sera("compare --methods set4,lqr");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.output.find("lqr"), std::string::npos);
  bad = Sera("compare --front /nonexistent --methods nsga2");
  EXPECT_EQ(bad.exit_code, 2);
  bad = Sera("compare --budget 3");
  EXPECT_EQ(bad.exit_code, 2);
  for (const char* list : {"set1,,set4", "set1,", ",set4"}) {
    bad = Sera(std::string("compare --methods ") + list);
    EXPECT_EQ(bad.exit_code, 2) << list;
    EXPECT_NE(bad.output.find("--methods: an empty entry"), std::string::npos) << bad.output;
  }
}

}  // namespace
