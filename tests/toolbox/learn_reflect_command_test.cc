// `sera learn reflect` end to end with tiny episode budgets: the files,
// identical results for one and two threads, and bad input reported under
// the option's name with exit code 2.
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/common/cli_run.h"
#include "tests/common/test_files.h"

namespace sera {
namespace {

using sera::testing::ReadText;

using testing::Sera;

std::filesystem::path ReflectTempDir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("sera_reflect_test_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  return dir;
}

const char* kTiny =
    " --episode-scale 0.0005 --always-cap 30000 --weights 0.1 0.2 --duration 3 --runs 2 --retune-population 4"
    " --retune-generations 1 --retune-design 1 --retune-tunings 1 --retune-timeline 0.1 0.2 ";

TEST(LearnReflectCommand, WritesTheTablesAndIsIdenticalForAnyThreadCount) {
  const auto one = ReflectTempDir("t1"), two = ReflectTempDir("t2");
  const auto r1 = Sera(std::string("learn reflect --study all") + kTiny + "--threads 1 --out " + one.string());
  ASSERT_EQ(r1.exit_code, 0) << r1.output;
  const auto r2 = Sera(std::string("learn reflect --study all") + kTiny + "--threads 2 --out " + two.string());
  ASSERT_EQ(r2.exit_code, 0) << r2.output;
  for (const char* f : {"alpha.csv", "termination.csv", "costs.csv", "link1.csv", "performance.csv", "retune.csv",
                        "results.json", "learning.csv", "claims.csv"}) {
    ASSERT_TRUE(std::filesystem::exists(one / f)) << f;
    EXPECT_EQ(ReadText(one / f), ReadText(two / f)) << f;
  }
  EXPECT_NE(r1.output.find("Table 2.3"), std::string::npos);
  EXPECT_NE(r1.output.find("Table 2.4"), std::string::npos);
  EXPECT_NE(r1.output.find("Re-tuning as the learner"), std::string::npos);
  // A failed flight is named, never printed as an infinite score.
  EXPECT_EQ(r1.output.find("inf"), std::string::npos) << r1.output;
  // The header of Table 2.4's CSV names both methods.
  EXPECT_NE(ReadText(one / "costs.csv").find("always_episodes_mean"), std::string::npos);
}

// The TC survey and alpha against failure: their files, identical for any thread count.
TEST(LearnReflectCommand, SurveyAndRocAreIdenticalForAnyThreadCount) {
  for (const std::string study : {"tc-survey", "alpha-roc"}) {
    const auto one = ReflectTempDir(study + "1"), two = ReflectTempDir(study + "2");
    const std::string args = "learn reflect --study " + study +
                             " --flights 6 --runs 2 --episode-scale 0.0005 --duration 11 --out ";
    const auto r1 = Sera(args + one.string() + " --threads 1");
    ASSERT_EQ(r1.exit_code, 0) << r1.output;
    const auto r2 = Sera(args + two.string() + " --threads 2");
    ASSERT_EQ(r2.exit_code, 0) << r2.output;
    for (const char* f : {"tc_survey.csv", "alpha_roc.csv", "alpha_samples.csv"}) {
      if (!std::filesystem::exists(one / f)) continue;  // the other study's file
      EXPECT_EQ(ReadText(one / f), ReadText(two / f)) << study << " " << f;
    }
    EXPECT_TRUE(std::filesystem::exists(one / (study == "tc-survey" ? "tc_survey.csv" : "alpha_roc.csv"))) << study;
  }
}

TEST(LearnReflectCommand, SituationsThatAreNotNewCostNothing) {
  const auto dir = ReflectTempDir("notnew");
  // alpha_th 1: nothing is ever new, so no episode and no failure anywhere.
  const auto r = Sera(std::string("learn reflect --study mission --alpha-th 1") + kTiny + "--out " + dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // Every self-reflective change keeps its policy (always-RL learns and may finish).
  const nlohmann::json json = nlohmann::json::parse(ReadText(dir / "results.json"));
  ASSERT_FALSE(json["mission"]["changes"].empty());
  for (const auto& change : json["mission"]["changes"]) {
    EXPECT_EQ(change["reflective"]["status"], "not-new");
    EXPECT_EQ(change["reflective"]["episodes"], 0);
  }
  std::ifstream csv(dir / "costs.csv");
  std::string header, row;
  std::getline(csv, header);
  std::getline(csv, row);
  // reflective_failures_mean and reflective_episodes_mean are columns 9 and 11.
  std::stringstream cells(row);
  std::string cell;
  std::vector<std::string> v;
  while (std::getline(cells, cell, ',')) v.push_back(cell);
  ASSERT_GE(v.size(), 12u);
  EXPECT_EQ(v[8], "0");
  EXPECT_EQ(v[10], "0");
  // ... but every kept change still flies the monitor and the kept policy (issue 23, item 3).
  std::stringstream names(header);
  std::vector<std::string> h;
  while (std::getline(names, cell, ',')) h.push_back(cell);
  ASSERT_EQ(h.size(), v.size());
  auto at = [&](const std::string& column) {
    for (std::size_t i = 0; i < h.size(); ++i) {
      if (h[i] == column) return v[i];
    }
    return std::string("missing");
  };
  EXPECT_EQ(at("reflective_all_monitoring_flights_mean"), "1");
  EXPECT_EQ(at("reflective_all_flights_mean"), "2");
  EXPECT_EQ(at("reflective_all_episodes_mean"), "0");
}

void ExpectBadOption(const std::string& args, const std::string& option) {
  const auto r = Sera("learn reflect --study independent --episode-scale 0.0005 --duration 1 --out " +
                      ReflectTempDir("bad").string() + " " + args);
  EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.output;
  EXPECT_NE(r.output.find(option), std::string::npos) << args << "\n" << r.output;
}

// A duration that is not a whole number of the task's 0.02 s samples is
// refused before any flight, naming --duration and the lengths nearby.
TEST(LearnReflectCommand, ADurationOfPartSamplesIsRefusedBeforeAnyFlight) {
  const auto r = Sera("learn reflect --study independent --episode-scale 0.0005 --duration 15.01 --out " +
                      ReflectTempDir("part_samples").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--duration: 15.01 s is not a whole number of samples of 0.02 s"), std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("use 15 or 15.02"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("pre-training"), std::string::npos) << r.output;
}

TEST(LearnReflectCommand, BadInputNamesTheOption) {
  ExpectBadOption("--alpha-th 1.5", "--alpha-th");
  ExpectBadOption("--alpha-th -0.1", "--alpha-th");
  ExpectBadOption("--tc-th 0.99", "--tc-th");
  ExpectBadOption("--weights 0.2 0.1", "--weights");
  ExpectBadOption("--weights -0.1 0.2", "--weights");
  ExpectBadOption("--levels 0.2 0.1", "--levels");
  ExpectBadOption("--episode-scale 0", "--episode-scale");
  ExpectBadOption("--episode-scale -0.5", "--episode-scale");
  ExpectBadOption("--episode-scale nan", "--episode-scale");
  ExpectBadOption("--runs 0", "--runs");
  ExpectBadOption("--weights 0.1 -0.2", "--weights");
  ExpectBadOption("--levels -0.1 0.1", "--levels");
  ExpectBadOption("--settle-ramp -1", "--settle-ramp");
  const auto survey = Sera("learn reflect --study tc-survey --flights 0 --out " + ReflectTempDir("bad").string());
  EXPECT_EQ(survey.exit_code, 2) << survey.output;
  EXPECT_NE(survey.output.find("--flights"), std::string::npos) << survey.output;
  ExpectBadOption("--c1 -1", "--c1");
  ExpectBadOption("--normalisation n3", "--normalisation");
  ExpectBadOption("--tc-check-every 0", "--tc-check-every");
  ExpectBadOption("--gains nosuchset", "gains");
  ExpectBadOption("--weights", "--weights");
  ExpectBadOption("--tc-th 0.9 --tc-th-max 0.8", "--tc-th");
  ExpectBadOption("--retune-population 2", "--retune-population");
  ExpectBadOption("--retune-alpha-th 1.5", "--retune-alpha-th");
  ExpectBadOption("--retune-timeline 0.1", "--retune-timeline");
  ExpectBadOption("--retune-timeline 0.1 -0.2", "--retune-timeline");
  ExpectBadOption("--retune-margin 2", "--retune-margin");
  ExpectBadOption("--retune-dcq-e 0", "--retune-dcq-e");
  ExpectBadOption("--thresholds paper", "--thresholds");
  ExpectBadOption("--retune-tunings 0", "--retune-tunings");
}

}  // namespace
}  // namespace sera
