// A run that diverges before its first sample (issue 13): `sera simulate`
// used to report G1 = G2 = 0 and overshoot 0, the best score for the worst
// run, and then crashed drawing an empty response (exit 139). Now the figures
// are null / n/a, the plot is skipped with a reason, and the run ends normally.
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/common/cli_run.h"

namespace {

namespace fs = std::filesystem;

TEST(ZeroSampleRun, SimulateReportsNoFiguresAndDoesNotCrash) {
  const fs::path base = fs::path(::testing::TempDir()) / "zero_sample_run";
  fs::remove_all(base);
  fs::create_directories(base);
  const fs::path config = base / "tilted.yaml";
  // 70 deg of roll at t = 0 against a 60 deg divergence limit.
  std::ofstream(config) << "scenario:\n  duration_s: 2\n  initial:\n    attitude_deg: [70, 0, 0]\n"
                           "simulation:\n  divergence:\n    max_tilt_deg: 60\n";
  const fs::path out = base / "out";
  const auto run = sera::testing::SeraArgv({"simulate", "--config", config.string(), "--out", out.string()});
  ASSERT_FALSE(run.signaled) << run.output;
  EXPECT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("diverged at t = 0.00 s"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("G1 (tracking error):        n/a (no sample flown)"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("plot skipped: 'config gains' has no sample to draw"), std::string::npos) << run.output;
  std::ifstream in(out / "metrics.json");
  const nlohmann::json metrics = nlohmann::json::parse(in);
  EXPECT_EQ(metrics["status"], "diverged");
  EXPECT_EQ(metrics["samples_completed"], 0);
  EXPECT_TRUE(metrics["g1"].is_null()) << metrics.dump();
  EXPECT_TRUE(metrics["g2"].is_null()) << metrics.dump();
  EXPECT_TRUE(metrics["max_tilt_deg"].is_null()) << metrics.dump();
  ASSERT_EQ(metrics["overshoot_deg"].size(), 3u);
  for (const auto& v : metrics["overshoot_deg"]) EXPECT_TRUE(v.is_null()) << metrics.dump();
}

}  // namespace
