// `sera tune` end to end: outputs, thread-count independence, resume, and the
// default case's front against the seed's expert set 4.
#include <array>
#include <cstdio>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>
#include <algorithm>
#include <cmath>
#include <map>

#include <gtest/gtest.h>

#include "tests/common/cli_run.h"
#include <nlohmann/json.hpp>
#include "tests/common/test_files.h"

namespace {

using sera::testing::ReadText;

// A scratch path of this process: suites running at once (two checkouts, a
// developer beside CI) never share a run folder or its lock.
std::string Scratch(const std::string& name) {
  return sera::testing::ProcessDir() + "/" + name;
}

using sera::testing::CliRun;
using sera::testing::Sera;

// A short scenario keeps these runs to a second or two.
std::string ShortConfig() {
  const std::string path = Scratch("tune_short.yaml");
  std::ofstream(path) << "scenario:\n  duration_s: 4\ntuning:\n  population: 12\n  generations: 4\n";
  return path;
}

TEST(SeraTune, WritesFrontSummaryAndPlots) {
  const std::string out = Scratch("tune_outputs");
  std::filesystem::remove_all(out);
  const CliRun run = Sera("tune --config " + ShortConfig() + " --quiet --threads 1 --out " + out);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  std::ifstream csv(out + "/pareto.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header.rfind("kp_x,ki_x,kd_x,kp_y,", 0), 0u) << header;
  EXPECT_NE(header.find("kd_eta3,tracking,smoothness,smoothness_limit,max_position_deviation,tracking_start,overshoot,settling,"
                        "max_tilt,saturation_time,min_altitude,rotor_forces,poles,g1,g2,"),
            std::string::npos)
      << header;
  // Every row states its actuator feasibility and its misses.
  for (const char* column : {",min_applied_rotor_force_n,max_applied_rotor_force_n,saturation_time_s,within_rotor_limits,",
                             ",peak_torque1_nm,", ",min_altitude_m,status,constraint_violation,hard_goals_missed"})
    EXPECT_NE(header.find(column), std::string::npos) << column << "\n" << header;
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
  // Where the session's time went. The selection part is the solver's wall
  // time less the two measured parts, so the check that can fail is that
  // those two, timed inside the run, fit in the run's own time.
  const auto& spent = summary["wall_time_breakdown_s"];
  EXPECT_GT(spent["nsga2_evaluations"].get<double>(), 0.0);
  EXPECT_GT(spent["reference_and_manual_set_flights"].get<double>(), 0.0);
  EXPECT_GT(spent["front_rows_and_knee_flight"].get<double>(), 0.0);
  EXPECT_LE(spent["nsga2_evaluations"].get<double>() + spent["nsga2_observers_progress_checkpoints"].get<double>(),
            summary["wall_time_s"].get<double>());
  EXPECT_GE(spent["nsga2_selection_sorting_variation"].get<double>(), 0.0);
  EXPECT_EQ(spent["threads_waiting_in_nsga2_evaluations_thread_s"].get<double>(), 0.0);  // one thread: no other
  EXPECT_TRUE(summary["manual_set1"]["metrics"]["status"].is_string());
  EXPECT_TRUE(summary["knee"]["feasibility"]["within_rotor_limits"].is_boolean());
  EXPECT_TRUE(summary["knee"]["hard_goals_missed"].is_array());
  EXPECT_EQ(summary["goals"].size(), 12u);  // 2 soft, 10 hard (3 on the actuators, 1 on the linearised loop)
  EXPECT_TRUE(std::filesystem::exists(out + "/config.yaml"));
  EXPECT_TRUE(std::filesystem::exists(out + "/pareto.png"));
  EXPECT_TRUE(std::filesystem::exists(out + "/responses.png"));
  // Any row of the front flies again with sera simulate.
  const CliRun fly = Sera("simulate --gains " + out + "/pareto.csv --row 0");
  EXPECT_EQ(fly.exit_code, 0) << fly.output;
}

// The commands sera prints for a user to copy name sera as it was started
// (here the build's path, not a bare "sera" that is on no PATH), and run as
// printed; the "wrote" line names every file the folder holds.
TEST(SeraTune, PrintedCommandsRunAsPrintedAndTheFileListIsWhole) {
  const std::string out = Scratch("tune_printed");
  std::filesystem::remove_all(out);
  const CliRun run = Sera("tune --config " + ShortConfig() + " --threads 1 --out " + out);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const std::string fly = "fly the knee with: ";
  const size_t at = run.output.find(fly);
  ASSERT_NE(at, std::string::npos) << run.output;
  const std::string command = run.output.substr(at + fly.size(), run.output.find('\n', at) - at - fly.size());
  EXPECT_EQ(command, std::string(SERA_BINARY) + " simulate --run " + out + " --row knee");
  const CliRun flown = sera::testing::RunShell(command);
  EXPECT_EQ(flown.exit_code, 0) << command << "\n" << flown.output;
  EXPECT_NE(run.output.find("(" + std::string(SERA_BINARY) + " validate --run " + out + " shows each)"),
            std::string::npos)
      << run.output;
  const std::string wrote = "wrote " + out + "/{";
  const size_t list = run.output.find(wrote);
  ASSERT_NE(list, std::string::npos) << run.output;
  std::istringstream names(run.output.substr(list + wrote.size(), run.output.find('}', list) - list - wrote.size()));
  std::vector<std::string> listed;
  for (std::string name; std::getline(names, name, ',');) listed.push_back(name);
  std::vector<std::string> held;
  for (const auto& entry : std::filesystem::directory_iterator(out)) held.push_back(entry.path().filename().string());
  std::sort(listed.begin(), listed.end());
  std::sort(held.begin(), held.end());
  EXPECT_EQ(listed, held);
}

// A bad option and a refused folder are said before any work is announced.
TEST(SeraTune, RefusesBeforeItCountsItsFlights) {
  CliRun run = Sera("tune --threads -1 --out " + Scratch("tune_threads_bad"));
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.output.find("sera tune: error: --threads: expected an integer in [0, 4096]"), std::string::npos)
      << run.output;
  EXPECT_EQ(run.output.find("flights to fly"), std::string::npos) << run.output;
  EXPECT_FALSE(std::filesystem::exists(Scratch("tune_threads_bad")));
  const std::string taken = Scratch("tune_taken");
  std::filesystem::create_directories(taken);
  std::ofstream(taken + "/mine.txt") << "keep\n";
  run = Sera("tune --config " + ShortConfig() + " --out " + taken);
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.output.find("--overwrite"), std::string::npos) << run.output;
  EXPECT_EQ(run.output.find("flights to fly"), std::string::npos) << run.output;
  EXPECT_EQ(ReadText(taken + "/mine.txt"), "keep\n");
  // CLI11's own errors in sera's form, with where to look.
  run = Sera("tune --generations abc");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_EQ(run.output.rfind("sera tune: error: ", 0), 0u) << run.output;
  EXPECT_NE(run.output.find("--generations"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("sera tune --help"), std::string::npos) << run.output;
}

// An arm of unequal links is recorded link by link, not as its first link.
TEST(SeraTune, SummaryRecordsEveryLinkOfTheArm) {
  const std::string config = Scratch("tune_links.yaml"), out = Scratch("tune_links");
  std::filesystem::remove_all(out);
  std::ofstream(config) << "scenario:\n  duration_s: 2\ntuning:\n  population: 4\n  generations: 0\nplant:\n  links:\n"
                           "    - {length_m: 0.1, mass_kg: 0.1}\n    - {length_m: 0.15, mass_kg: 0.12}\n"
                           "    - {length_m: 0.2, mass_kg: 0.14}\n";
  const CliRun run = Sera("tune --config " + config + " --quiet --threads 1 --out " + out);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const auto plant = nlohmann::json::parse(std::ifstream(out + "/summary.json"))["plant"];
  EXPECT_EQ(plant["links"], 3);
  EXPECT_EQ(plant["link_lengths_m"], nlohmann::json({0.1, 0.15, 0.2}));
  EXPECT_EQ(plant["link_masses_kg"], nlohmann::json({0.1, 0.12, 0.14}));
}

// summary.json without what depends on the machine or the thread count: the
// timings and the thread count itself.
nlohmann::json WithoutTimings(nlohmann::json json) {
  if (json.is_array()) {
    for (auto& v : json) v = WithoutTimings(v);
  } else if (json.is_object()) {
    nlohmann::json kept = nlohmann::json::object();
    for (auto& [key, value] : json.items()) {
      const bool timing = key.find("wall_time") != std::string::npos || key == "threads" || key == "num_threads";
      if (!timing) kept[key] = WithoutTimings(value);
    }
    return kept;
  }
  return json;
}

TEST(SeraTune, FrontIsIdenticalForOneAndTwoThreads) {
  const std::string one = Scratch("tune_t1"), two = Scratch("tune_t2");
  ASSERT_EQ(Sera("tune --config " + ShortConfig() + " --quiet --threads 1 --seed 7 --out " + one).exit_code, 0);
  ASSERT_EQ(Sera("tune --config " + ShortConfig() + " --quiet --threads 2 --seed 7 --out " + two).exit_code, 0);
  EXPECT_EQ(ReadText(one + "/pareto.csv"), ReadText(two + "/pareto.csv"));
  // The rest of the summary too: the front's linearised stability, the
  // held-out check and the named sets are flown or analysed on every thread.
  const nlohmann::json summary_one = WithoutTimings(nlohmann::json::parse(ReadText(one + "/summary.json")));
  ASSERT_TRUE(summary_one.contains("front_rows_meeting_hard_goals"));
  const nlohmann::json summary_two = nlohmann::json::parse(ReadText(two + "/summary.json"));
  EXPECT_EQ(summary_one, WithoutTimings(summary_two));
  // Two threads' wait is part of their evaluations' time (thread-seconds of two threads).
  const auto& spent = summary_two["wall_time_breakdown_s"];
  const double waited = spent["threads_waiting_in_nsga2_evaluations_thread_s"].get<double>();
  EXPECT_GE(waited, 0.0);
  EXPECT_LE(waited, 2.0 * spent["nsga2_evaluations"].get<double>());
  const std::string other = Scratch("tune_s8");
  ASSERT_EQ(Sera("tune --config " + ShortConfig() + " --quiet --threads 2 --seed 8 --out " + other).exit_code, 0);
  EXPECT_NE(ReadText(one + "/pareto.csv"), ReadText(other + "/pareto.csv"));
}

TEST(SeraTune, FrontIsIdenticalInLanesAndOneAtATime) {
  const std::string lanes = Scratch("tune_lanes"), five = Scratch("tune_lanes5"), alone = Scratch("tune_alone");
  ASSERT_EQ(Sera("tune --config " + ShortConfig() + " --quiet --threads 2 --out " + lanes).exit_code, 0);
  ASSERT_EQ(Sera("tune --config " + ShortConfig() + " --quiet --threads 1 --lanes 5 --out " + five).exit_code, 0);
  ASSERT_EQ(Sera("tune --config " + ShortConfig() + " --quiet --threads 2 --lanes 0 --out " + alone).exit_code, 0);
  EXPECT_EQ(ReadText(lanes + "/pareto.csv"), ReadText(alone + "/pareto.csv"));
  EXPECT_EQ(ReadText(five + "/pareto.csv"), ReadText(alone + "/pareto.csv"));
  const CliRun bad = Sera("tune --config " + ShortConfig() + " --quiet --lanes 65 --out " + Scratch("tune_lanes65"));
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
}

TEST(SeraTune, ResumedRunEndsWithTheUninterruptedFront) {
  const std::string dir = ::testing::TempDir();
  const std::string checkpoint = dir + "/tune.ckpt";
  std::filesystem::remove(checkpoint);
  for (const char* run : {"/tune_part", "/tune_resumed", "/tune_whole"}) std::filesystem::remove_all(dir + run);
  ASSERT_EQ(Sera("tune --config " + ShortConfig() + " --quiet --generations 2 --checkpoint " + checkpoint +
                 " --out " + dir + "/tune_part").exit_code, 0);
  const CliRun resumed = Sera("tune --config " + ShortConfig() + " --quiet --threads 2 --generations 4 --checkpoint " +
                              checkpoint + " --resume --out " + dir + "/tune_resumed");
  ASSERT_EQ(resumed.exit_code, 0) << resumed.output;
  EXPECT_NE(resumed.output.find("resumed from generation 2 of the checkpoint"), std::string::npos) << resumed.output;
  const auto summary = nlohmann::json::parse(std::ifstream(dir + "/tune_resumed/summary.json"));
  EXPECT_EQ(summary["resumed_from_generation"], 2);
  EXPECT_EQ(summary["threads"], 2);  // the threads it flew on
  ASSERT_EQ(Sera("tune --config " + ShortConfig() + " --quiet --generations 4 --out " + dir + "/tune_whole").exit_code, 0);
  EXPECT_EQ(ReadText(dir + "/tune_resumed/pareto.csv"), ReadText(dir + "/tune_whole/pareto.csv"));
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
  const std::string bad = Scratch("tune_bad.yaml");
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
  const std::string out = Scratch("tune_seed_objectives");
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
  const std::string out = Scratch("tune_reproduce");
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
  const std::string one = Scratch("tune_warm1"), two = Scratch("tune_warm2");
  for (const auto& out : {one, two})
    ASSERT_EQ(Sera("tune --config " + ShortConfig() + " --quiet --initial-population set4,set3 --out " + out).exit_code, 0);
  EXPECT_EQ(ReadText(one + "/pareto.csv"), ReadText(two + "/pareto.csv"));
  const auto summary = nlohmann::json::parse(std::ifstream(one + "/summary.json"));
  EXPECT_EQ(summary["initial_population"]["individuals"], 2);
  // A pareto.csv is a population too.
  const std::string three = Scratch("tune_warm3");
  const CliRun run = Sera("tune --config " + ShortConfig() + " --quiet --initial-population " + one + "/pareto.csv --out " + three);
  EXPECT_EQ(run.exit_code, 0) << run.output;
}

// Hypervolume of 2-D points (minimised) against a reference, by sweeping
// the points in order of the first objective: the textbook formula.
double Hypervolume2d(std::vector<std::pair<double, double>> p, double r1, double r2) {
  std::sort(p.begin(), p.end());
  double area = 0.0, best2 = r2;
  for (const auto& [a, b] : p) {
    if (a >= r1 || b >= best2) continue;
    area += (r1 - a) * (best2 - b);
    best2 = b;
  }
  return area;
}

// When no gain set of tuning.reference_gains flies (set 1 diverges at about
// 2.4 s), the hypervolume falls back to 10 x the front's worst flying objectives.
TEST(SeraTune, HypervolumeFallsBackWhenNoReferenceFlies) {
  const std::string config = Scratch("tune_no_reference.yaml");
  std::ofstream(config) << sera::testing::SeedCaseYaml(
      "  duration_s: 4\n", "tuning:\n  population: 8\n  generations: 2\n  reference_gains: [set1]\n");
  const std::string out = Scratch("tune_no_reference");
  std::filesystem::remove_all(out);
  const CliRun run = Sera("tune --config " + config + " --initial-population set4 --quiet --out " + out);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const auto summary = nlohmann::json::parse(std::ifstream(out + "/summary.json"));
  EXPECT_TRUE(summary["hypervolume_reference_is_fallback"].get<bool>());
  EXPECT_NE(summary["hypervolume_reference_rule"].get<std::string>().find("fallback"), std::string::npos);
  // The flying rows' (tracking, smoothness), read from pareto.csv.
  std::ifstream csv(out + "/pareto.csv");
  std::string line, cell;
  std::getline(csv, line);
  std::vector<std::string> names;
  for (std::stringstream c(line); std::getline(c, cell, ',');) names.push_back(cell);
  const auto column = [&](const std::string& name) {
    return static_cast<size_t>(std::find(names.begin(), names.end(), name) - names.begin());
  };
  std::vector<std::pair<double, double>> flying;
  double worst1 = 0.0, worst2 = 0.0;
  while (std::getline(csv, line)) {
    std::vector<std::string> cells;
    for (std::stringstream c(line); std::getline(c, cell, ',');) cells.push_back(cell);
    if (cells[column("status")] != "completed") continue;
    const double a = std::stod(cells[column("tracking")]), b = std::stod(cells[column("smoothness")]);
    flying.push_back({a, b});
    worst1 = std::max(worst1, a);
    worst2 = std::max(worst2, b);
  }
  ASSERT_FALSE(flying.empty()) << "set 4 opened the population and flies";
  const auto& reference = summary["hypervolume_reference_point"];
  ASSERT_EQ(reference.size(), 2u);
  EXPECT_NEAR(reference[0].get<double>(), 10.0 * worst1, 1e-9 * worst1);
  EXPECT_NEAR(reference[1].get<double>(), 10.0 * worst2, 1e-9 * worst2);
  const double expected = Hypervolume2d(flying, 10.0 * worst1, 10.0 * worst2);
  EXPECT_GT(expected, 0.0);
  EXPECT_NEAR(summary["hypervolume"].get<double>(), expected, 1e-6 * expected);
  // The per-generation history had no reference to measure against.
  EXPECT_TRUE(summary["history"].back()["hypervolume"].is_null()) << summary["history"].back().dump();
}

// A trajectory.csv as columns by name.
std::map<std::string, std::vector<double>> ReadTrajectory(const std::string& path) {
  std::ifstream csv(path);
  std::string line, cell;
  std::getline(csv, line);
  std::vector<std::string> names;
  for (std::stringstream c(line); std::getline(c, cell, ',');) names.push_back(cell);
  std::map<std::string, std::vector<double>> columns;
  while (std::getline(csv, line)) {
    size_t i = 0;
    for (std::stringstream c(line); std::getline(c, cell, ',') && i < names.size(); ++i) columns[names[i]].push_back(std::stod(cell));
  }
  return columns;
}

// The acceptance check of a tune folder: its knee meets every hard goal
// (the default set bounds smoothness: no chatter), and flown again from the
// run folder it keeps the position within 0.1 m and every joint within 2 deg
// (the joints' Bryson tolerance) of its reference from t = 10 s on.
void ExpectKneeFliesTheScenario(const std::string& out, const CliRun& run) {
  const auto summary = nlohmann::json::parse(std::ifstream(out + "/summary.json"));
  EXPECT_EQ(summary["evaluations"], 60 * 51);
  ASSERT_FALSE(summary["knee"].is_null()) << run.output;
  EXPECT_TRUE(summary["knee"]["meets_hard_goals"].get<bool>()) << run.output;
  bool bounds_smoothness = false;
  for (const auto& goal : summary["goals"]) {
    if (!goal["hard"].get<bool>()) continue;
    bounds_smoothness |= goal["type"] == "smoothness";
    EXPECT_LE(summary["knee"]["goals"][goal["name"].get<std::string>()].get<double>(), 1.0) << goal.dump();
  }
  EXPECT_TRUE(bounds_smoothness) << "no hard smoothness goal: " << summary["goals"].dump();
  const std::string fly = out + "/knee";
  ASSERT_EQ(Sera("simulate --run " + out + " --row knee --out " + fly).exit_code, 0);
  auto c = ReadTrajectory(fly + "/trajectory.csv");
  const int links = summary["plant"]["links"].get<int>();
  ASSERT_EQ(c["t"].size(), 1601u);
  double worst_position = 0.0;
  std::vector<double> worst_joint(links, 0.0);
  for (size_t k = 0; k < c["t"].size(); ++k) {
    if (c["t"][k] < 10.0) continue;
    worst_position = std::max(worst_position, std::hypot(c["x"][k] - c["x_ref"][k], c["y"][k] - c["y_ref"][k],
                                                         c["z"][k] - c["z_ref"][k]));
    for (int i = 0; i < links; ++i) {
      const std::string eta = "eta" + std::to_string(i + 1);
      worst_joint[i] = std::max(worst_joint[i], std::abs(c[eta][k] - c[eta + "_ref"][k]) * 180.0 / M_PI);
    }
  }
  EXPECT_LE(worst_position, 0.1);
  for (int i = 0; i < links; ++i) EXPECT_LE(worst_joint[i], 2.0) << "joint " << i + 1;
}

// The seed's own case (Table 5.1, §5.5, Table 5.2 settings, the default
// goals). This is the full default run.
// responses.png of the default tune: set 1 diverges (summary.json says when)
// and its key says so; the flights that completed set the altitude axis,
// so the knee is not squeezed into a line by set 1 falling to -10 m.
void ExpectResponsesFitTheCompletedFlights(const std::string& out) {
  const auto summary = nlohmann::json::parse(std::ifstream(out + "/summary.json"));
  ASSERT_EQ(summary["manual_set1"]["metrics"]["status"], "diverged");
  char when[64];
  std::snprintf(when, sizeof when, "'set 1 (diverged at %.1f s)'",
                summary["manual_set1"]["metrics"]["diverged_at_s"].get<double>());
  const std::string gp = ReadText(out + "/responses.gp");
  EXPECT_NE(gp.find(when), std::string::npos) << when;
  // Set 1 is the third block ($r2: the knee, set 4, set 1); column 3 is z.
  ASSERT_GE(summary["knee"]["front_row"].get<int>(), 0);
  const size_t block = gp.find("$r2 << EOD\n");
  ASSERT_NE(block, std::string::npos);
  std::istringstream lines(gp.substr(block + 11));
  double set1_lowest_z = 1e9;
  for (std::string line; std::getline(lines, line) && line != "EOD";) {
    std::istringstream row(line);
    double t = 0.0, error = 0.0, z = 0.0;
    row >> t >> error >> z;
    set1_lowest_z = std::min(set1_lowest_z, z);
  }
  const size_t title = gp.find("set title 'altitude z'");
  ASSERT_NE(title, std::string::npos);
  const size_t range = gp.find("set yrange [", title);
  ASSERT_NE(range, std::string::npos);
  const double lo = std::stod(gp.substr(range + 12));
  const double hi = std::stod(gp.substr(gp.find(':', range) + 1));
  EXPECT_GT(lo, 0.5) << gp.substr(range, 40);  // the knee and set 4 hover at 1 m after the 3 m start
  EXPECT_LT(hi, 3.5) << gp.substr(range, 40);
  EXPECT_LT(set1_lowest_z, lo);  // set 1 leaves the window instead of setting it
}

// pareto.png of the default tune: a marked set is filled where summary.json
// says it meets every hard goal and hollow where it misses one, as the
// front's points are (gnuplot: point type 13 the filled diamond, 12 hollow).
void ExpectMarkersFilledByTheirHardGoals(const std::string& out) {
  const auto summary = nlohmann::json::parse(std::ifstream(out + "/summary.json"));
  const std::string gp = ReadText(out + "/pareto.gp");
  auto point_type = [&](const std::string& title) {
    const size_t at = gp.find("title '" + title + "'");
    const size_t pt = gp.rfind(" pt ", at);
    return at == std::string::npos || pt == std::string::npos ? -1 : std::stoi(gp.substr(pt + 4));
  };
  ASSERT_TRUE(summary["config_gains"]["meets_hard_goals"].get<bool>());
  EXPECT_EQ(point_type("config gains (start)"), 13);
  ASSERT_FALSE(summary["manual_set4"]["meets_hard_goals"].get<bool>());
  EXPECT_EQ(point_type("manual set4"), 12);
  ASSERT_TRUE(summary["knee"]["meets_hard_goals"].get<bool>());
  EXPECT_EQ(point_type("knee"), 5);  // the filled square
}

TEST(SeraTune, DefaultCaseKneeMeetsEveryHardGoal) {
  const std::string out = Scratch("tune_default");
  std::filesystem::remove_all(out);
  const CliRun run = Sera("tune --quiet --threads 0 --out " + out);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  ExpectKneeFliesTheScenario(out, run);
  ExpectResponsesFitTheCompletedFlights(out);
  ExpectMarkersFilledByTheirHardGoals(out);
}

// The shipped two-link example with its 0.2 kg payload, full run.
TEST(SeraTune, TwoLinkPayloadExampleKneeMeetsEveryHardGoal) {
  const std::string out = Scratch("tune_two_link");
  std::filesystem::remove_all(out);
  const CliRun run = Sera("tune --quiet --threads 0 --config " + std::string(SERA_SOURCE_DIR) +
                          "/examples/configs/two_link_payload.yaml --out " + out);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  ExpectKneeFliesTheScenario(out, run);
}

}  // namespace

namespace {

// The seed's idealised rotors: the reported rows' demand leaves [0, m g],
// and tune and select say so on a warning line naming the row and forces.
TEST(SeraTune, IdealisedRotorsWarnNamingTheRowAndItsForces) {
  const std::string config = Scratch("tune_idealised.yaml");
  std::ofstream(config) << sera::testing::SeedCaseYaml("  duration_s: 4\n", "tuning:\n  population: 8\n  generations: 1\n");
  const std::string out = Scratch("tune_idealised");
  std::filesystem::remove_all(out);
  const CliRun run = Sera("tune --config " + config + " --quiet --threads 1 --out " + out);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const auto summary = nlohmann::json::parse(std::ifstream(out + "/summary.json"));
  ASSERT_TRUE(summary["knee"].is_object()) << run.output;
  const bool knee_outside = !summary["knee"]["feasibility"]["within_rotor_limits"].get<bool>();
  ASSERT_TRUE(knee_outside) << "the seed case's knee was expected to leave the band";
  const std::string row = std::to_string(summary["knee"]["front_row"].get<int>());
  EXPECT_NE(run.output.find("sera tune: warning: row " + row + " ("), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("knee) demanded rotor forces "), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("a real airframe cannot fly these gains"), std::string::npos) << run.output;
  // Its misses are named in the report, with their numbers.
  EXPECT_NE(run.output.find("- rotor_forces: demanded "), std::string::npos) << run.output;
  const CliRun select = Sera("select --run " + out);
  ASSERT_EQ(select.exit_code, 0) << select.output;
  EXPECT_NE(select.output.find("sera select: warning: row "), std::string::npos) << select.output;
  EXPECT_NE(select.output.find("(within the rotor band: false)"), std::string::npos) << select.output;
}

// Every evaluation diverges (a 1 cm position bound against a 2 m approach):
// no plot, no gnuplot message, a note in its place.
TEST(SeraTune, AllDivergedRunWritesANoteInsteadOfPlots) {
  const std::string config = Scratch("tune_all_diverged.yaml");
  std::ofstream(config) << "scenario:\n  duration_s: 4\nsimulation:\n  divergence: {max_position_m: 0.01}\n"
                           "tuning:\n  population: 8\n  generations: 1\n";
  const std::string out = Scratch("tune_all_diverged");
  std::filesystem::remove_all(out);
  const CliRun run = Sera("tune --config " + config + " --quiet --threads 1 --out " + out);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("no front row flies"), std::string::npos) << run.output;
  EXPECT_EQ(run.output.find("range is invalid"), std::string::npos) << run.output;
  EXPECT_EQ(run.output.find("gnuplot"), std::string::npos) << run.output;
  EXPECT_FALSE(std::filesystem::exists(out + "/pareto.png"));
  EXPECT_NE(ReadText(out + "/plots_skipped.txt").find("every evaluation diverged"), std::string::npos);
}

}  // namespace
