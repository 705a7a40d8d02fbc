// `sera tune` over several maneuvers with gusts, noise and noise
// realisations gives a byte-identical front on 1 and 2 threads and in lanes
// and one at a time; `sera validate` flies a run's rows on held-out
// maneuvers, writes validation.csv with one line per (row, scenario), and
// refuses bad input with exit 2 naming the option or field; `sera tune` says
// how many rows hold up on the built-in held-out set.
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/common/cli_run.h"
#include "tests/common/test_files.h"

namespace {

using sera::testing::CliRun;
using sera::testing::ReadText;
using sera::testing::Sera;

std::string ValidateScratch(const std::string& name) {
  return sera::testing::ProcessDir() + "/" + name;
}

// Two short maneuvers, one with a gust and noise, 3 realisations, a small NSGA-II.
std::string NoisyManeuversConfig() {
  const std::string path = ValidateScratch("maneuvers_short.yaml");
  std::ofstream(path) << R"(scenario:
  duration_s: 4
tuning:
  population: 8
  generations: 2
  noise_realisations: 3
  noise_statistic: p90
  scenarios:
    - name: circle
    - name: gusty fast circle
      reference:
        x: {frequency_rad_s: 0.6}
        y: {frequency_rad_s: 0.6}
      disturbance: {type: gust, gust_force_std_n: [0.3, 0.3, 0.1], gust_time_constant_s: 0.5}
      sensor_noise: {position_m: 0.005, attitude_deg: 0.3, joint_rates_deg_s: 1}
)";
  return path;
}

TEST(SeraManeuvers, NoisyMultiScenarioFrontIsTheSameOnAnyThreadAndLaneCount) {
  const std::string one = ValidateScratch("man_t1"), two = ValidateScratch("man_t2"), alone = ValidateScratch("man_l0");
  const std::string config = NoisyManeuversConfig();
  const CliRun a = Sera("tune --config " + config + " --quiet --threads 1 --out " + one);
  ASSERT_EQ(a.exit_code, 0) << a.output;
  ASSERT_EQ(Sera("tune --config " + config + " --quiet --threads 2 --out " + two).exit_code, 0);
  ASSERT_EQ(Sera("tune --config " + config + " --quiet --threads 2 --lanes 0 --out " + alone).exit_code, 0);
  const std::string front = ReadText(one + "/pareto.csv");
  EXPECT_FALSE(front.empty());
  EXPECT_EQ(front, ReadText(two + "/pareto.csv"));
  EXPECT_EQ(front, ReadText(alone + "/pareto.csv"));
  // Another noise seed draws other realisations: another front.
  const std::string other_config = ValidateScratch("maneuvers_seed2.yaml");
  std::ofstream(other_config) << ReadText(config) << "  noise_seed: 2\n";
  const std::string other = ValidateScratch("man_seed2");
  ASSERT_EQ(Sera("tune --config " + other_config + " --quiet --threads 2 --out " + other).exit_code, 0);
  EXPECT_NE(front, ReadText(other + "/pareto.csv"));
  // The tune reports the held-out check in one line.
  EXPECT_NE(a.output.find("held out: "), std::string::npos) << a.output;
  EXPECT_NE(a.output.find("built-in held-out maneuvers"), std::string::npos) << a.output;
  // ... and names where the rows that miss dropped out, as summary.json does.
  const nlohmann::json held_out = nlohmann::json::parse(ReadText(one + "/summary.json"))["held_out"];
  const std::string said = a.output.substr(a.output.find("held out: "));
  for (const auto& m : held_out["missed_first"]) {
    if (m["rows"].get<int>() == 0) continue;
    EXPECT_NE(said.find(std::to_string(m["rows"].get<int>()) + " m"), std::string::npos) << said;
    EXPECT_NE(said.find("the " + m["maneuver"].get<std::string>()), std::string::npos) << said;
  }
}

// A small tuned run to validate (made once per process).
const std::string& ValidatedRun() {
  static const std::string run = [] {
    const std::string dir = ValidateScratch("validate_run");
    const std::string config = ValidateScratch("validate_run.yaml");
    std::ofstream(config) << "scenario:\n  duration_s: 4\ntuning:\n  population: 8\n  generations: 1\n";
    const CliRun r = Sera("tune --config " + config + " --quiet --threads 2 --out " + dir);
    EXPECT_EQ(r.exit_code, 0) << r.output;
    return dir;
  }();
  return run;
}

int CountLines(const std::string& text) {
  int lines = 0;
  for (char c : text) lines += c == '\n';
  return lines;
}

TEST(SeraValidate, FliesEveryRowOnEveryHeldOutScenario) {
  const std::string out = ValidateScratch("validate_all");
  const CliRun r = Sera("validate --run " + ValidatedRun() + " --threads 2 --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string csv = ReadText(out + "/validation.csv");
  std::istringstream lines(csv);
  std::string header;
  std::getline(lines, header);
  EXPECT_EQ(header.rfind("row,scenario,goal_", 0), 0u) << header;
  EXPECT_NE(header.find(",meets_hard_goals,within_rotor_limits"), std::string::npos) << header;
  const std::string front = ReadText(ValidatedRun() + "/pareto.csv");
  const int rows = CountLines(front) - 1;
  ASSERT_GT(rows, 0);
  EXPECT_EQ(CountLines(csv) - 1, rows * 6) << csv;  // six built-in held-out scenarios
  for (const char* name : {"diagonal step", "figure eight", "yawed circle 0.4", "sideways push", "pick-up 0.05 kg",
                           "noisy circle"})
    EXPECT_NE(csv.find(name), std::string::npos) << name;
  const size_t said = r.output.find(" rows meet every hard goal on all 6 held-out scenarios");
  ASSERT_NE(said, std::string::npos) << r.output;
  // The tune's own held-out check counted the same rows, flying each only
  // until its first miss.
  const size_t line = r.output.rfind('\n', said) + 1;
  const int validated = std::stoi(r.output.substr(line, r.output.find(' ', line) - line));
  const nlohmann::json held_out = nlohmann::json::parse(ReadText(ValidatedRun() + "/summary.json"))["held_out"];
  EXPECT_EQ(held_out["rows_meeting_every_hard_goal_on_all"].get<int>(), validated) << r.output;
  EXPECT_EQ(held_out["rows"].get<int>(), rows);
  EXPECT_GE(held_out["row_maneuver_pairs_flown"].get<int>(), rows);
  EXPECT_LE(held_out["row_maneuver_pairs_flown"].get<int>(), rows * 6);
  int dropped = 0;
  for (const auto& m : held_out["missed_first"]) dropped += m["rows"].get<int>();
  EXPECT_EQ(dropped + validated, rows) << held_out.dump();
  // The picture, where gnuplot runs (the run says when it skipped it).
  if (r.output.find("plot skipped") == std::string::npos) {
    EXPECT_GT(std::filesystem::file_size(out + "/validation.png"), 1000u) << r.output;
    // The knee is named beside its row number on the row axis.
    const int knee = nlohmann::json::parse(ReadText(ValidatedRun() + "/summary.json"))["knee"]["front_row"].get<int>();
    const std::string gp = ReadText(out + "/validation.gp");
    const size_t tics = gp.find("set ytics (");
    ASSERT_NE(tics, std::string::npos) << gp;
    // Every row is flown in order, so the knee's tic sits at its own row number.
    const std::string tic = "'" + std::to_string(knee) + " (";
    const size_t at = gp.find(tic, tics);
    ASSERT_NE(at, std::string::npos) << gp.substr(tics, 300);
    const size_t close = gp.find('\'', at + 1);
    const std::string label = gp.substr(at + 1, close - at - 1);
    EXPECT_NE(label.find("knee"), std::string::npos) << label;
    EXPECT_EQ(std::stoi(gp.substr(close + 1)), knee) << gp.substr(at, 40);
  }
  // The same run validated on 1 thread: the same file.
  const std::string again = ValidateScratch("validate_all_t1");
  ASSERT_EQ(Sera("validate --run " + ValidatedRun() + " --threads 1 --out " + again).exit_code, 0);
  EXPECT_EQ(csv, ReadText(again + "/validation.csv"));
}

TEST(SeraValidate, FliesTheScenariosOfAFileAndOneRow) {
  const std::string file = ValidateScratch("held_out.yaml");
  std::ofstream(file) << "scenarios:\n  - name: slow circle\n    reference:\n      x: {frequency_rad_s: 0.1}\n"
                         "      y: {frequency_rad_s: 0.1}\n";
  const std::string out = ValidateScratch("validate_file");
  const CliRun r = Sera("validate --run " + ValidatedRun() + " --scenarios " + file + " --rows knee --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string csv = ReadText(out + "/validation.csv");
  EXPECT_EQ(CountLines(csv), 2) << csv;
  EXPECT_NE(csv.find("slow circle"), std::string::npos);
}

TEST(SeraValidate, RowsTakeACommaListInItsOrder) {
  const std::string run = ValidateScratch("validate_list_run"), config = ValidateScratch("validate_list_run.yaml");
  std::ofstream(config) << "scenario:\n  duration_s: 4\ntuning:\n  population: 16\n  generations: 4\n";
  ASSERT_EQ(Sera("tune --config " + config + " --quiet --threads 2 --out " + run).exit_code, 0);
  ASSERT_GE(CountLines(ReadText(run + "/pareto.csv")) - 1, 2) << "the run's front needs two rows";
  const int knee = nlohmann::json::parse(ReadText(run + "/summary.json"))["knee"]["front_row"].get<int>();
  const int other = knee == 0 ? 1 : 0;
  // Listed larger first, so a sorted list would read the other way round.
  const std::vector<int> listed = other > knee ? std::vector<int>{other, knee} : std::vector<int>{knee, other};
  const std::string names = listed[0] == knee ? "knee," + std::to_string(other) : std::to_string(other) + ",knee";
  const std::string file = ValidateScratch("held_out_list.yaml");
  std::ofstream(file) << "scenarios:\n  - name: slow circle\n    reference:\n      x: {frequency_rad_s: 0.1}\n"
                         "      y: {frequency_rad_s: 0.1}\n";
  const std::string out = ValidateScratch("validate_list");
  const CliRun r = Sera("validate --run " + run + " --scenarios " + file + " --rows " + names + " --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::istringstream lines(ReadText(out + "/validation.csv"));
  std::string line;
  std::getline(lines, line);  // the header
  std::vector<std::string> rows;
  while (std::getline(lines, line)) rows.push_back(line.substr(0, line.find(',')));
  EXPECT_EQ(rows, (std::vector<std::string>{std::to_string(listed[0]), std::to_string(listed[1])}));
}

// The noisy circle's tracking cell of a one-row validation.csv.
double NoisyTracking(const std::string& csv) {
  std::istringstream lines(csv);
  std::string line;
  while (std::getline(lines, line)) {
    if (line.find(",noisy circle,") == std::string::npos) continue;
    const size_t start = line.find(",noisy circle,") + 14;
    const std::string cell = line.substr(start, line.find(',', start) - start);
    if (cell.empty()) ADD_FAILURE() << "the noisy circle diverged:\n" << line;
    return cell.empty() ? 0.0 : std::stod(cell);
  }
  ADD_FAILURE() << "no noisy circle in\n" << csv;
  return 0.0;
}

TEST(SeraValidate, NoiseRealisationsAndTheirStatisticTakeEffect) {
  double tracking[3] = {};
  const char* options[3] = {"", "--noise-realisations 4 --noise-statistic mean",
                            "--noise-realisations 4 --noise-statistic max"};
  // Mild noise, which the short run's gains fly.
  const std::string file = ValidateScratch("held_out_noise.yaml");
  std::ofstream(file) << "scenarios:\n  - name: noisy circle\n    sensor_noise: {position_m: 0.002}\n";
  for (int i = 0; i < 3; ++i) {
    const std::string out = ValidateScratch("validate_noise" + std::to_string(i));
    const CliRun r =
        Sera("validate --run " + ValidatedRun() + " --rows knee --scenarios " + file + " " + options[i] + " --out " + out);
    ASSERT_EQ(r.exit_code, 0) << r.output;
    tracking[i] = NoisyTracking(ReadText(out + "/validation.csv"));
  }
  EXPECT_NE(tracking[0], tracking[1]);  // the mean of four is not the first realisation
  EXPECT_GT(tracking[2], tracking[1]);  // the worst of four above their mean
}

TEST(SeraValidate, HostileScenarioNamesAndFoldersAreData) {
  // A scenario name and an --out folder that would run `touch` if pasted into
  // gnuplot or a shell: the picture is drawn, nothing is run.
  const std::filesystem::path base = ValidateScratch("validate_hostile");
  std::filesystem::remove_all(base);
  std::filesystem::create_directories(base);
  const std::filesystem::path file = base / "held_out.yaml";
  std::ofstream(file) << "scenarios:\n  - name: \"o';system 'touch PWNED1';' `touch PWNED3` $(touch PWNED2)\"\n";
  const std::filesystem::path out = base / "v';system 'touch PWNED4';'";
  const std::filesystem::path cwd = std::filesystem::current_path();
  std::filesystem::current_path(base);
  const CliRun r = sera::testing::SeraArgv({"validate", "--run", ValidatedRun(), "--scenarios", file.string(), "--rows",
                                            "0", "--out", out.string()});
  std::filesystem::current_path(cwd);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  if (r.output.find("plot skipped") == std::string::npos) {
    EXPECT_GT(std::filesystem::file_size(out / "validation.png"), 1000u) << r.output;
  }
  for (const char* marker : {"PWNED1", "PWNED2", "PWNED3", "PWNED4"}) {
    EXPECT_FALSE(std::filesystem::exists(base / marker)) << marker;
    EXPECT_FALSE(std::filesystem::exists(out / marker)) << marker;
  }
  EXPECT_NE(ReadText(out / "validation.csv").find("touch PWNED3"), std::string::npos);  // the name, as data
}

TEST(SeraValidate, BadInputExitsWithTwoNamingTheField) {
  const std::string front = ReadText(ValidatedRun() + "/pareto.csv");
  const int rows = CountLines(front) - 1;
  struct Case {
    std::string args;
    std::string fragment;
  };
  const std::string unknown = ValidateScratch("held_out_unknown.yaml");
  std::ofstream(unknown) << "scenarios:\n  - {name: a, duraton_s: 4}\n";
  const std::string negative = ValidateScratch("held_out_negative.yaml");
  std::ofstream(negative) << "scenarios:\n  - {name: a, sensor_noise: {position_m: -1}}\n";
  const Case cases[] = {
      {"--rows 99", "--rows: the front has " + std::to_string(rows) + " rows"},
      {"--rows -1", "--rows: expected all or a comma list of knee, A, B and row numbers"},
      {"--rows first", "--rows: expected all or a comma list of knee, A, B and row numbers"},
      {"--rows knee,", "--rows: expected all or a comma list"},
      {"--rows 0,0", "--rows: row 0 is named twice"},
      {"--scenarios " + unknown, "unknown key 'scenarios[0].duraton_s'"},
      {"--scenarios " + negative, "scenarios[0].sensor_noise.position_m: expected a standard deviation 0..1 m"},
      {"--noise-realisations 0", "--noise-realisations"},
      {"--noise-realisations 101", "--noise-realisations"},
      {"--noise-statistic median", "--noise-statistic"},
  };
  int k = 0;
  for (const Case& c : cases) {
    const CliRun r = Sera("validate --run " + ValidatedRun() + " " + c.args + " --out " +
                          ValidateScratch("validate_bad" + std::to_string(k++)));
    EXPECT_EQ(r.exit_code, 2) << c.args << "\n" << r.output;
    EXPECT_NE(r.output.find(c.fragment), std::string::npos) << c.args << "\n" << r.output;
  }
  const CliRun missing = Sera("validate --run " + ValidateScratch("no_such_run") + " --out " + ValidateScratch("v_none"));
  EXPECT_EQ(missing.exit_code, 2) << missing.output;
  // The tuning's own bad input: realisations 0 and beyond the limit, a negative noise level.
  for (const std::string& yaml : {std::string("tuning:\n  noise_realisations: 0\n"),
                                  std::string("tuning:\n  noise_realisations: 101\n"),
                                  std::string("scenario:\n  sensor_noise: {joints_deg: -0.5}\n"),
                                  std::string("tuning:\n  scenarios:\n    - {name: a, refrence: {}}\n")}) {
    const std::string path = ValidateScratch("bad_tune" + std::to_string(k++) + ".yaml");
    std::ofstream(path) << yaml;
    const CliRun r = Sera("tune --quiet --config " + path + " --out " + ValidateScratch("bad_tune_out" + std::to_string(k)));
    EXPECT_EQ(r.exit_code, 2) << yaml << r.output;
    EXPECT_TRUE(r.output.find("noise_realisations") != std::string::npos ||
                r.output.find("sensor_noise.joints_deg") != std::string::npos ||
                r.output.find("tuning.scenarios[0].refrence") != std::string::npos)
        << yaml << r.output;
  }
}

// A base whose sample time does not divide the held-out hovers' 20 s (0.03
// s, 30 s flights: 19.98 s hovers): the tune writes its front and checks it on
// all six held-out maneuvers, and sera validate flies them too. Before the
// hovers kept whole samples, the tune flew its generations and then exited 2
// over a "scenario.duration_s: 20 s" no one wrote, without pareto.csv.
TEST(SeraValidate, ASampleTimeThatDoesNotDivideTwentySecondsIsFlownAndWritten) {
  const std::string config = ValidateScratch("dt003.yaml"), run = ValidateScratch("dt003_run");
  std::ofstream(config) << "scenario:\n  sample_time_s: 0.03\n  duration_s: 30\n"
                           "tuning:\n  population: 8\n  generations: 1\n";
  const CliRun t = Sera("tune --config " + config + " --quiet --threads 2 --out " + run);
  ASSERT_EQ(t.exit_code, 0) << t.output;
  EXPECT_TRUE(std::filesystem::exists(run + "/pareto.csv"));
  EXPECT_TRUE(std::filesystem::exists(run + "/summary.json"));
  EXPECT_NE(t.output.find("built-in held-out maneuvers"), std::string::npos) << t.output;
  const std::string out = ValidateScratch("dt003_validate");
  const CliRun v = Sera("validate --run " + run + " --rows knee --out " + out);
  ASSERT_EQ(v.exit_code, 0) << v.output;
  EXPECT_EQ(CountLines(ReadText(out + "/validation.csv")) - 1, 6);
}

}  // namespace
