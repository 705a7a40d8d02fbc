// Choosing a front row by specification, on a hand-made front whose answer
// is worked out by hand; `sera select` end to end on the same front.
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "tests/common/cli_run.h"
#include "sera/toolbox/jobs/front_selection.h"
#include "sera/toolbox/config/simulation_config.h"

namespace sera::toolbox {
namespace {

using sera::testing::CliRun;
using sera::testing::Sera;

// Five rows: (tracking, smoothness, overshoot1_deg, max_position_deviation_m, status).
//   row 0: 1.0, 9.0, 2.0, 0.05   completed
//   row 1: 2.0, 4.0, 8.0, 0.05   completed   (overshoot too large for <= 5)
//   row 2: 3.0, 3.0, 4.0, 0.08   completed
//   row 3: 9.0, 1.0, 3.0, 0.20   completed   (position deviation too large)
//   row 4: 0.1, 0.1, 0.0, 0.00   diverged    (never qualifies)
std::string MakeFront(const std::string& name) {
  const std::string dir = ::testing::TempDir() + "/" + name;
  std::filesystem::remove_all(dir);  // a run of an earlier suite would be refused
  std::filesystem::create_directories(dir);
  std::ofstream csv(dir + "/pareto.csv");
  for (const auto& g : tuning::PidGains::GainNames(3)) csv << g << ",";
  csv << "tracking,smoothness,overshoot1_deg,max_position_deviation_m,status\n";
  const double rows[5][4] = {{1, 9, 2, 0.05}, {2, 4, 8, 0.05}, {3, 3, 4, 0.08}, {9, 1, 3, 0.2}, {0.1, 0.1, 0, 0}};
  for (int r = 0; r < 5; ++r) {
    for (int g = 0; g < 27; ++g) csv << (r + 1) * 0.5 + g * 0.01 << ",";
    for (double v : rows[r]) csv << v << ",";
    csv << (r == 4 ? "diverged" : "completed") << "\n";
  }
  std::ofstream(dir + "/summary.json") << "{\"objectives\": [\"tracking\", \"smoothness\"]}\n";
  std::ofstream(dir + "/config.yaml") << "scenario:\n  duration_s: 2\n";
  return dir;
}

TEST(FrontSelection, MinimisesAmongTheRowsThatQualify) {
  const FrontTable front = ReadFrontTable(MakeFront("select_lib") + "/pareto.csv");
  const std::vector<Requirement> req = {ParseRequirement("overshoot1_deg<=5"),
                                        ParseRequirement("max_position_deviation_m<=0.1")};
  FrontSelection s = SelectFrontRow(front, req, "smoothness", {});
  EXPECT_EQ(s.qualifying_rows, (std::vector<int>{0, 2}));
  EXPECT_EQ(s.row, 2);  // smoothness 3 < 9
  s = SelectFrontRow(front, req, "tracking", {});
  EXPECT_EQ(s.row, 0);
  // Without requirements the diverged row 4 still never qualifies.
  s = SelectFrontRow(front, {}, "tracking", {});
  EXPECT_EQ(s.row, 0);
}

TEST(FrontSelection, NearestRowNamesWhatItMisses) {
  const FrontTable front = ReadFrontTable(MakeFront("select_near") + "/pareto.csv");
  // tracking <= 1.5 and smoothness <= 3.5: row 0 misses smoothness by
  // 5.5/3.5 = 1.57, row 1 both by 0.5/1.5 + 0.5/3.5 = 0.48, row 2 tracking by
  // 1.5/1.5 = 1: row 1 is nearest, missing both.
  const FrontSelection s =
      SelectFrontRow(front, {ParseRequirement("tracking<=1.5"), ParseRequirement("smoothness<=3.5")}, "", {"tracking", "smoothness"});
  EXPECT_EQ(s.row, -1);
  EXPECT_EQ(s.nearest_row, 1);
  ASSERT_EQ(s.nearest_misses.size(), 2u);
  EXPECT_EQ(s.nearest_misses[0].requirement.column, "tracking");
  EXPECT_EQ(*s.nearest_misses[1].value, 4.0);
}

TEST(FrontSelection, UnknownColumnsAndBadRequirementsThrow) {
  const FrontTable front = ReadFrontTable(MakeFront("select_bad") + "/pareto.csv");
  EXPECT_THROW(SelectFrontRow(front, {ParseRequirement("speed<=1")}, "", {}), std::invalid_argument);
  EXPECT_THROW(SelectFrontRow(front, {}, "speed", {}), std::invalid_argument);
  EXPECT_THROW(ParseRequirement("tracking=1"), std::invalid_argument);
  EXPECT_THROW(ParseRequirement("tracking<=abc"), std::invalid_argument);
}

TEST(SeraSelect, WritesASelectionSimulateFlies) {
  const std::string dir = MakeFront("select_cli");
  CliRun run = Sera("select --run " + dir + " --require 'overshoot1_deg<=5' --require 'max_position_deviation_m<=0.1' "
                    "--minimise smoothness");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("row 2"), std::string::npos) << run.output;
  const SimulationConfig selected = LoadSimulationConfig(dir + "/selected.yaml");
  EXPECT_DOUBLE_EQ(selected.gains.ToVector()[0], 1.5);  // row 2's kp_x
  EXPECT_DOUBLE_EQ(selected.scenario.duration_s, 2.0);  // the run's own scenario
  run = Sera("simulate --config " + dir + "/selected.yaml");
  EXPECT_EQ(run.exit_code, 0) << run.output;
  // Nothing qualifies: exit 1 naming the nearest row and what it misses.
  run = Sera("select --run " + dir + " --require 'tracking<=1.5' --require 'smoothness<=3.5'");
  EXPECT_EQ(run.exit_code, 1) << run.output;
  EXPECT_NE(run.output.find("nearest is row 1"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("tracking<=1.5"), std::string::npos) << run.output;
  // An unknown column: exit 2 naming it.
  run = Sera("select --run " + dir + " --require 'speed_mps<=1'");
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_NE(run.output.find("speed_mps"), std::string::npos) << run.output;
}

}  // namespace
}  // namespace sera::toolbox
