// `sera simulate` end to end: exit codes, outputs, errors.
#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "cli_run.h"
#include <nlohmann/json.hpp>

namespace {

using sera::testing::CliRun;
using sera::testing::Sera;

TEST(SeraCli, VersionAndHelp) {
  EXPECT_EQ(Sera("--version").exit_code, 0);
  EXPECT_NE(Sera("--version").output.find("sera "), std::string::npos);
  const CliRun help = Sera("simulate --help");
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.output.find("--integrator"), std::string::npos);
  EXPECT_EQ(Sera("").exit_code, 2);
  EXPECT_EQ(Sera("fly").exit_code, 2);
}

TEST(SeraSimulate, DefaultRunWarnsOnceAndWritesItsFiles) {
  const std::string out = ::testing::TempDir() + "/simulate_default";
  std::filesystem::remove_all(out);
  const CliRun run = Sera("simulate --out " + out);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  size_t warnings = 0;
  for (size_t pos = run.output.find("warning:"); pos != std::string::npos; pos = run.output.find("warning:", pos + 1)) ++warnings;
  EXPECT_EQ(warnings, 1u) << run.output;
  std::ifstream csv(out + "/trajectory.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header,
            "t,x,y,z,phi,theta,psi,eta1,eta2,eta3,xd,yd,zd,phid,thetad,psid,eta1d,eta2d,eta3d,"
            "fz,mux,muy,muz,tau1,tau2,tau3,f1,f2,f3,f4");
  int rows = 0;
  for (std::string line; std::getline(csv, line);) ++rows;
  EXPECT_EQ(rows, 1601);
  const auto metrics = nlohmann::json::parse(std::ifstream(out + "/metrics.json"));
  EXPECT_EQ(metrics["status"], "completed");
  EXPECT_TRUE(metrics["diverged_at_s"].is_null());
  EXPECT_EQ(metrics["overshoot_deg"].size(), 3u);
  for (const char* key : {"settling_time_s", "tracking_starts_s", "max_position_deviation_m",
                          "max_attitude_deviation_deg", "g1", "g2", "wall_time_s"})
    EXPECT_TRUE(metrics.contains(key)) << key;
}

TEST(SeraSimulate, DivergedRunIsMarkedNotCrashed) {
  const std::string out = ::testing::TempDir() + "/simulate_set1";
  const CliRun run = Sera("simulate --gains set1 --out " + out);
  EXPECT_EQ(run.exit_code, 0) << run.output;
  const auto metrics = nlohmann::json::parse(std::ifstream(out + "/metrics.json"));
  EXPECT_EQ(metrics["status"], "diverged");
  EXPECT_TRUE(metrics["diverged_at_s"].is_number());
  EXPECT_EQ(run.output.find("nan"), std::string::npos);
}

TEST(SeraSimulate, BadInputExitsWithTwoAndNamesTheField) {
  CliRun run = Sera("simulate --link-mass -1");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.output.find("--link-mass"), std::string::npos);
  run = Sera("simulate --gains set7");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.output.find("set7"), std::string::npos);
  const std::string bad = ::testing::TempDir() + "/bad.yaml";
  std::ofstream(bad) << "plant:\n  body:\n    mas_kg: 2\n";
  run = Sera("simulate --config " + bad);
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.output.find("plant.body.mas_kg"), std::string::npos);
  EXPECT_NE(run.output.find("line 3"), std::string::npos);
  run = Sera("simulate --strict");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.output.find("triangle inequality"), std::string::npos);
}

TEST(SeraSimulate, FreeFallConfigFallsAndRealisticAirframeFlies) {
  const std::string root = SERA_SOURCE_DIR;
  const std::string out = ::testing::TempDir() + "/free_fall";
  CliRun run = Sera("simulate --config " + root + "/examples/configs/free_fall.yaml --out " + out);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_EQ(run.output.find("warning"), std::string::npos) << run.output;
  std::ifstream csv(out + "/trajectory.csv");
  std::string line, last;
  std::getline(csv, line);
  while (std::getline(csv, line)) last = line;
  std::stringstream cells(last);
  std::string t, x, y, z;
  std::getline(cells, t, ',');
  std::getline(cells, x, ',');
  std::getline(cells, y, ',');
  std::getline(cells, z, ',');
  EXPECT_LT(std::stod(z), 0.0);  // fell from 10 m for 2 s, tossed upwards at 1 m/s
  const std::string realistic = ::testing::TempDir() + "/realistic";
  run = Sera("simulate --config " + root + "/examples/configs/realistic_airframe.yaml --out " + realistic);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const auto metrics = nlohmann::json::parse(std::ifstream(realistic + "/metrics.json"));
  EXPECT_EQ(metrics["status"], "completed") << run.output;
  EXPECT_TRUE(metrics["tracking_starts_s"].is_number());
}

}  // namespace
