// `sera analyze` end to end, and the margins and poles goals from a config.
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/common/cli_run.h"
#include "tests/common/test_files.h"

namespace {

using sera::testing::CliRun;
using sera::testing::FreshDir;
using sera::testing::ReadText;
using sera::testing::SeraArgv;

TEST(SeraAnalyze, DefaultGainsAnalysisAndFiles) {
  const auto dir = FreshDir("analyze_default");
  const CliRun run = SeraArgv({"analyze", "--out", (dir / "a").string()});
  ASSERT_EQ(run.exit_code, 0) << run.output;
  for (const char* loop : {"f_z", "mu_x", "tau_3", "phi_d", "theta_d"})
    EXPECT_NE(run.output.find(loop), std::string::npos) << loop;
  const auto json = nlohmann::json::parse(ReadText(dir / "a" / "analysis.json"));
  EXPECT_TRUE(json["closed_loop_stable"].get<bool>());
  EXPECT_LT(json["spectral_radius"].get<double>(), 1.0);
  ASSERT_EQ(json["loops"].size(), 9u);
  ASSERT_EQ(json["points"].size(), 4u);
  // The gains analysed are in the file: the embedded default's hand-tuned kp_x and kp_eta3.
  EXPECT_EQ(json["gain_values"]["kp_x"].get<double>(), 2.0);
  EXPECT_EQ(json["gain_values"]["kp_eta3"].get<double>(), 16.0);
  for (const auto& loop : json["loops"]) {
    // The disk margin guarantees gain and phase at once: never more than the classical ones.
    if (!loop["gain_margin_db"].is_null()) {
      EXPECT_LE(loop["disk_gain_margin_db"].get<double>(), std::abs(loop["gain_margin_db"].get<double>()) + 1e-9)
          << loop["name"];
    }
    EXPECT_TRUE(std::filesystem::exists(dir / "a" / "loops" / ("hover_" + loop["name"].get<std::string>() + ".txt")));
  }
  if (sera::testing::GnuplotInstalled()) {
    EXPECT_TRUE(std::filesystem::exists(dir / "a" / "analysis.png")) << run.output;
  }
  // The folder is a result: a second run does not replace it without --overwrite.
  const CliRun again = SeraArgv({"analyze", "--out", (dir / "a").string()});
  EXPECT_EQ(again.exit_code, 2) << again.output;
  EXPECT_NE(again.output.find("--overwrite"), std::string::npos) << again.output;
}

// The seed's sets 1 and 2 are unstable (Routh) and so, sampled at 20 ms, are
// 3 and 4, by a hair (tests/tuning/closed_loop_analysis_test.cc).
TEST(SeraAnalyze, SeedSetsAreUnstableAtTheSeedsSampleTime) {
  for (const char* set : {"set1", "set4"}) {
    const CliRun run = SeraArgv({"analyze", "--config", SERA_SOURCE_DIR "/examples/configs/seed_case.yaml", "--gains", set});
    ASSERT_EQ(run.exit_code, 0) << run.output;
    EXPECT_NE(run.output.find("UNSTABLE"), std::string::npos) << set << run.output;
  }
}

void ExpectGoalRefused(const std::string& goal, const std::string& field) {
  const auto dir = FreshDir("analyze_bad_goal");
  std::ofstream(dir / "c.yaml") << "tuning:\n  goals:\n    - {type: tracking}\n    - " << goal << "\n";
  const CliRun run = SeraArgv({"simulate", "--config", (dir / "c.yaml").string()});
  EXPECT_EQ(run.exit_code, 2) << goal << ": " << run.output;
  EXPECT_NE(run.output.find(field), std::string::npos) << goal << ": " << run.output;
}

TEST(SeraAnalyze, LoopGoalsRefuseBadValuesNamingTheField) {
  ExpectGoalRefused("{type: margins, gain_db: .nan}", "tuning.goals[1].gain_db");
  ExpectGoalRefused("{type: margins, gain_db: -6}", "tuning.goals[1].gain_db");
  ExpectGoalRefused("{type: margins, phase_deg: 90}", "tuning.goals[1].phase_deg");
  ExpectGoalRefused("{type: margins}", "tuning.goals[1]");
  ExpectGoalRefused("{type: margins, gain_db: 6, loops: [tau_9]}", "tuning.goals[1].loops[0]");
  ExpectGoalRefused("{type: margins, gain_db: 6, loop: [f_z]}", "loop");
  ExpectGoalRefused("{type: margins, gain_db: 41}", "tuning.goals[1].gain_db: expected 0 < gain_db <= 40");
  ExpectGoalRefused("{type: margins, gain_db: 6, loops: []}", "tuning.goals[1].loops: expected a non-empty list");
  ExpectGoalRefused("{type: margins, gain_db: 6, loops: [tau_1, tau_1]}", "tuning.goals[1].loops[1]");
  ExpectGoalRefused("{type: poles, max_spectral_radius: 1.2}", "tuning.goals[1].max_spectral_radius");
  ExpectGoalRefused("{type: poles, min_damping: .inf}", "tuning.goals[1].min_damping");
}

// A short tune with a hard margins goal scores it per row; sera analyze
// then reads the row, and refuses a row the front does not have.
TEST(SeraAnalyze, TuneWithMarginsGoalThenAnalyzeARow) {
  const auto dir = FreshDir("analyze_tune");
  std::ofstream(dir / "c.yaml") << "tuning:\n  goals:\n    - {type: tracking}\n    - {type: smoothness}\n"
                                   "    - {type: margins, hard: true, gain_db: 6, phase_deg: 40}\n"
                                   "    - {type: poles, hard: false, min_damping: 0.3}\n"
                                   "scenario: {duration_s: 4}\n";
  const CliRun tune = SeraArgv({"tune", "--config", (dir / "c.yaml").string(), "--population", "8", "--generations", "2",
                                "--quiet", "--out", (dir / "t").string()});
  ASSERT_EQ(tune.exit_code, 0) << tune.output;
  const std::string header = ReadText(dir / "t" / "pareto.csv").substr(0, 4000);
  EXPECT_NE(header.find("margins"), std::string::npos) << header;
  EXPECT_NE(header.find("poles"), std::string::npos) << header;
  const CliRun knee = SeraArgv({"analyze", "--run", (dir / "t").string(), "--row", "knee"});
  EXPECT_EQ(knee.exit_code, 0) << knee.output;
  const CliRun bad = SeraArgv({"analyze", "--run", (dir / "t").string(), "--row", "99"});
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_NE(bad.output.find("--row"), std::string::npos) << bad.output;
  // A real validation folder, then its report (its true/false columns are not numbers).
  const CliRun validate = SeraArgv({"validate", "--run", (dir / "t").string(), "--rows", "knee", "--out", (dir / "v").string()});
  ASSERT_EQ(validate.exit_code, 0) << validate.output;
  const CliRun report = SeraArgv({"report", (dir / "v").string()});
  EXPECT_EQ(report.exit_code, 0) << report.output;
  EXPECT_TRUE(std::filesystem::exists(dir / "v" / "report.html"));
}

// sera tune says which front rows are unstable as linearised, and
// summary.json records each reported row's spectral radius.
TEST(SeraAnalyze, TuneReportsTheLinearisedStabilityOfItsRows) {
  const auto dir = FreshDir("analyze_tune_stability");
  std::ofstream(dir / "c.yaml") << "scenario: {duration_s: 4}\n";
  const CliRun tune = SeraArgv({"tune", "--config", (dir / "c.yaml").string(), "--population", "8", "--generations", "2",
                                "--out", (dir / "t").string()});
  ASSERT_EQ(tune.exit_code, 0) << tune.output;
  EXPECT_NE(tune.output.find("linearised loop"), std::string::npos) << tune.output;
  const auto summary = nlohmann::json::parse(ReadText(dir / "t" / "summary.json"));
  bool found = false;
  for (const auto& [key, value] : summary.items())
    if (value.is_object() && value.contains("linearised_spectral_radius") && value["linearised_spectral_radius"].is_number()) {
      found = true;
      EXPECT_EQ(value["linearised_stable"].get<bool>(), value["linearised_spectral_radius"].get<double>() < 1.0) << key;
    }
  EXPECT_TRUE(found) << summary.dump().substr(0, 2000);
  // The unstable rows summary.json lists are the ones sera tune prints.
  const auto& unstable = summary["linearised_unstable_rows"];
  ASSERT_TRUE(unstable.is_array());
  std::string listed;
  for (const auto& k : unstable) listed += (listed.empty() ? "" : ", ") + std::to_string(k.get<int>());
  if (unstable.empty())
    EXPECT_EQ(tune.output.find("front rows are UNSTABLE"), std::string::npos) << tune.output;
  else
    EXPECT_NE(tune.output.find("front rows are UNSTABLE (rows " + listed + ")"), std::string::npos) << tune.output;
}

}  // namespace
