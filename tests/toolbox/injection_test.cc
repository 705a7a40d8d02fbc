// User input is data, never code (issue 13), end to end: every command that
// draws with gnuplot is run with an output folder, a config file and a maze
// file whose names hold quotes of both kinds, a statement separator, $() and
// backticks, spaces and a newline, and a config value that tries the same.
// Each must write its plots into the folder of exactly that name, and no
// command inside any name may run (no PWNED file anywhere).
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tests/common/cli_run.h"
#include "tests/common/test_files.h"

namespace {

namespace fs = std::filesystem;

// Each piece would run `touch PWNED...` if pasted into gnuplot or a shell.
const std::string kHostile = "o';system 'touch PWNED1';' \"q\" ; $(touch PWNED2) `touch PWNED3` bob's\nrun";
const char* const kMarkers[] = {"PWNED1", "PWNED2", "PWNED3", "PWNED4"};

struct Command {
  const char* name;
  std::vector<std::string> args;  // before --out; "@config" and "@maze" stand for the hostile files
  std::vector<const char*> plots;
};

std::vector<Command> Commands() {
  return {
      {"Compare", {"compare", "--config", "@config", "--methods", "set4,set3", "--quiet", "--threads", "1"},
       {"links.png", "trajectory.png", "bars.png"}},
      {"LearnVol",
       {"learn", "vol", "--runs", "2", "--steps", "10", "--threads", "1", "--model", "mle", "--strategy", "optimistic"},
       {"timeline.png"}},
      {"LearnVolSweep", {"learn", "vol-sweep", "--runs", "1", "--threads", "1"}, {"sweep_epsilon.png", "sweep_pe.png"}},
      {"LearnVolEstimate", {"learn", "vol-estimate", "--runs", "1", "--episodes", "10", "--threads", "1"},
       {"estimate.png"}},
      {"LearnResetTune",
       {"learn", "reset-tune", "--env", "@maze", "--runs", "2", "--population", "4", "--generations", "1",
        "--max-episodes", "20", "--recovery-limits", "1", "2", "--step-range", "10", "50", "--threads", "1"},
       {"front.png"}},
  };
}

class Injection : public ::testing::TestWithParam<Command> {};

TEST_P(Injection, HostileNamesAreData) {
  if (!sera::testing::GnuplotInstalled()) GTEST_SKIP() << "gnuplot not installed";
  const Command& c = GetParam();
  const fs::path base = fs::path(::testing::TempDir()) / (std::string("injection_") + c.name);
  fs::remove_all(base);
  fs::create_directories(base);
  const fs::path config = base / ("c'; $(touch PWNED4) \"x\".yaml");
  std::ofstream(config) << "scenario:\n  duration_s: 2\n";
  const fs::path maze = base / ("m';system 'touch PWNED1';'\n`touch PWNED3`.txt");
  std::ofstream(maze) << "S.G\n";
  const fs::path out = base / kHostile;
  std::vector<std::string> args;
  for (const std::string& a : c.args) args.push_back(a == "@config" ? config.string() : a == "@maze" ? maze.string() : a);
  args.push_back("--out");
  args.push_back(out.string());
  // Run from the base folder: a relative `touch` would land there.
  const fs::path cwd = fs::current_path();
  fs::current_path(base);
  const auto run = sera::testing::SeraArgv(args);
  fs::current_path(cwd);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_EQ(run.output.find("plots skipped"), std::string::npos) << run.output;
  EXPECT_EQ(run.output.find("gnuplot"), std::string::npos) << "no gnuplot complaint\n" << run.output;
  for (const char* plot : c.plots) {
    EXPECT_TRUE(fs::exists(out / plot)) << plot << "\n" << run.output;
    EXPECT_GT(fs::exists(out / plot) ? fs::file_size(out / plot) : 0u, 1000u) << plot;
  }
  for (const char* marker : kMarkers) {
    EXPECT_FALSE(fs::exists(base / marker)) << marker;
    EXPECT_FALSE(fs::exists(cwd / marker)) << marker;
    EXPECT_FALSE(fs::exists(out / marker)) << marker;
  }
  // Only the output folder beside the two input files.
  int entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(base)) ++entries;
  EXPECT_EQ(entries, 3);
}

INSTANTIATE_TEST_SUITE_P(EveryPlottingCommand, Injection, ::testing::ValuesIn(Commands()),
                         [](const ::testing::TestParamInfo<Command>& info) { return std::string(info.param.name); });

TEST(Injection, HostileConfigValueIsRefusedAsData) {
  // A string value where a gain set is named: refused, echoed, never run.
  const fs::path base = fs::path(::testing::TempDir()) / "injection_config_value";
  fs::remove_all(base);
  fs::create_directories(base);
  const fs::path config = base / "value.yaml";
  std::ofstream(config) << "controller:\n  gains: \"x';system 'touch PWNED1';' $(touch PWNED2)\"\n";
  const fs::path cwd = fs::current_path();
  fs::current_path(base);
  const auto run = sera::testing::SeraArgv({"simulate", "--config", config.string(), "--out", (base / "o").string()});
  fs::current_path(cwd);
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_NE(run.output.find("controller.gains"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("x';system 'touch PWNED1';' $(touch PWNED2)"), std::string::npos) << run.output;
  for (const char* marker : kMarkers) EXPECT_FALSE(fs::exists(base / marker)) << marker;
}

}  // namespace
