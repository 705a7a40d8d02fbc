// `sera simulate` end to end: exit codes, outputs, errors.
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tests/common/cli_run.h"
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

// Every integrator kind the library has is selectable from the command line,
// and they agree on the same 2 s flight (independent methods, one answer).
TEST(SeraSimulate, EveryIntegratorIsSelectableAndTheyAgree) {
  const std::string dir = ::testing::TempDir() + "/simulate_integrators_" + std::to_string(::getpid());
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  std::ofstream(dir + "/short.yaml") << "scenario: {duration_s: 2}\n";
  std::map<std::string, double> g1;
  for (const char* kind : {"dp54", "bs32", "rk4", "cvode-bdf", "cvode-adams", "arkode-dp745", "arkode-bs423"}) {
    const std::string out = dir + "/" + kind;
    const CliRun run = Sera("simulate --config " + dir + "/short.yaml --integrator " + kind + " --out " + out);
    ASSERT_EQ(run.exit_code, 0) << kind << ": " << run.output;
    const auto metrics = nlohmann::json::parse(std::ifstream(out + "/metrics.json"));
    ASSERT_EQ(metrics["status"], "completed") << kind;
    EXPECT_EQ(metrics["integrator"], kind);  // the option reached the simulator
    g1[kind] = metrics["g1"].get<double>();
  }
  for (const auto& [kind, value] : g1) EXPECT_NEAR(value / g1["rk4"], 1.0, 1e-4) << kind;
  const CliRun bad = Sera("simulate --config " + dir + "/short.yaml --integrator euler --out " + dir + "/euler");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.output.find("--integrator"), std::string::npos) << bad.output;
  EXPECT_NE(bad.output.find("arkode-bs423"), std::string::npos) << bad.output;
  std::filesystem::remove_all(dir);
}

size_t Warnings(const std::string& output) {
  size_t warnings = 0;
  for (size_t pos = output.find("warning:"); pos != std::string::npos; pos = output.find("warning:", pos + 1)) ++warnings;
  return warnings;
}

TEST(SeraSimulate, SeedCaseWarnsOfItsLinksAndItsRotorDemand) {
  const CliRun run = Sera("simulate --config " SERA_SOURCE_DIR "/examples/configs/seed_case.yaml --gains set4");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_EQ(Warnings(run.output), 2u) << run.output;
  EXPECT_NE(run.output.find("triangle inequality"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("warning: set4 demanded rotor forces -18.5 ... 33.5 N, outside the band [0, 22.6] N"),
            std::string::npos)
      << run.output;
}

TEST(SeraSimulate, DefaultRunHasNoWarningAndWritesItsFiles) {
  const std::string out = ::testing::TempDir() + "/simulate_default";
  std::filesystem::remove_all(out);
  const CliRun run = Sera("simulate --out " + out);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_EQ(Warnings(run.output), 0u) << run.output;
  EXPECT_NE(run.output.find("(within the rotor band)"), std::string::npos) << run.output;
  EXPECT_EQ(run.output.find("nothing written"), std::string::npos) << run.output;
  // Without --out it writes nothing, and says so and how.
  const CliRun bare = Sera("simulate");
  ASSERT_EQ(bare.exit_code, 0) << bare.output;
  EXPECT_NE(bare.output.find("nothing written (--out DIR writes"), std::string::npos) << bare.output;
  std::ifstream csv(out + "/trajectory.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header,
            "t,x,y,z,phi,theta,psi,eta1,eta2,eta3,"
            "x_dot,y_dot,z_dot,phi_dot,theta_dot,psi_dot,eta1_dot,eta2_dot,eta3_dot,"
            "x_ref,y_ref,z_ref,phi_ref,theta_ref,psi_ref,eta1_ref,eta2_ref,eta3_ref,"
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

// responses.gp of `sera simulate --out` (the default flight), read from
// just after the first data block's header; empty when none was written.
std::string FirstResponsesBlock(const std::string& name) {
  const std::string out = ::testing::TempDir() + "/" + name + "_" + std::to_string(::getpid());
  std::filesystem::remove_all(out);
  const CliRun run = Sera("simulate --out " + out);
  EXPECT_EQ(run.exit_code, 0) << run.output;
  std::ifstream gp(out + "/responses.gp");
  std::stringstream text;
  text << gp.rdbuf();
  std::filesystem::remove_all(out);
  const std::string script = text.str();
  const size_t block = script.find("$r0 << EOD\n");
  return block == std::string::npos ? "" : script.substr(block + 11);
}

// responses.gp's data blocks hold each value as printf's %g writes it (six
// significant digits, the form std::ostream gives a double): every field,
// read back and written again with %g, is the same text.
TEST(SeraSimulate, ResponsesDataAreSixSignificantDigits) {
  if (std::system("command -v gnuplot > /dev/null 2>&1") != 0) GTEST_SKIP() << "gnuplot not installed";
  std::istringstream gp(FirstResponsesBlock("simulate_data_digits"));
  int fields = 0, longest = 0;
  for (std::string line; std::getline(gp, line) && line != "EOD";) {
    ASSERT_FALSE(line.empty());
    ASSERT_NE(line.back(), ' ') << line;
    std::istringstream row(line);
    for (std::string field; row >> field; ++fields) {
      char again[32];
      std::snprintf(again, sizeof again, "%g", std::stod(field));
      ASSERT_EQ(field, again) << line;
      longest = std::max(longest, static_cast<int>(field.size()));
    }
  }
  EXPECT_GT(fields, 1000);
  EXPECT_GE(longest, 8);  // e.g. -0.123456 or 1.23457e-05: six digits kept, not fewer
}

// The default flight tracks to within 0.1 mm for most of its 32 s: its
// position error panel (log scale) must reach below the smallest error it
// draws, or the curve sinks under the axis and the flight looks cut short.
TEST(SeraSimulate, PositionErrorAxisShowsTheWholeErrorCurve) {
  if (std::system("command -v gnuplot > /dev/null 2>&1") != 0) GTEST_SKIP() << "gnuplot not installed";
  std::istringstream gp(FirstResponsesBlock("simulate_error_axis"));
  std::string line;
  double smallest = 1.0;  // column 2 of each sample: |p_ref - p| (m)
  int samples = 0;
  while (std::getline(gp, line) && line != "EOD") {
    std::istringstream row(line);
    double t = 0.0, error = 0.0;
    row >> t >> error;
    if (error > 0.0) smallest = std::min(smallest, error);
    ++samples;
  }
  ASSERT_GT(samples, 100);
  ASSERT_LT(smallest, 1e-4);  // the case this guards: below the old fixed floor
  while (std::getline(gp, line) && line.find("set title 'position error") == std::string::npos) {
  }
  while (std::getline(gp, line) && line.rfind("set yrange [", 0) != 0) {
  }
  ASSERT_EQ(line.rfind("set yrange [", 0), 0u) << "no y range after the position error title";
  const double floor = std::stod(line.substr(std::string("set yrange [").size()));
  EXPECT_LE(floor, smallest) << line;
  EXPECT_GT(floor, smallest / 10.0) << line;  // a decade, not an empty axis
}

// The rates are the integrator's q', not a difference of the logged q: over
// each sample interval the input is held, so q is smooth there and the
// trapezoid rule q(k+1) - q(k) = T_s (q'(k) + q'(k+1)) / 2 holds to
// O(T_s^3 |q'''|); a rate column shifted by one sample misses it by
// O(T_s^2 |q''|).
TEST(SeraSimulate, TrajectoryRatesMatchFiniteDifferencesOfPositions) {
  const std::string out = ::testing::TempDir() + "/simulate_rates";
  std::filesystem::remove_all(out);  // a run of an earlier suite would be refused
  // The seed case: its slow body keeps the third derivative small.
  ASSERT_EQ(Sera("simulate --config " SERA_SOURCE_DIR "/examples/configs/seed_case.yaml --out " + out).exit_code, 0);
  std::ifstream csv(out + "/trajectory.csv");
  std::string line;
  std::getline(csv, line);
  std::vector<std::vector<double>> rows;
  while (std::getline(csv, line)) {
    std::vector<double> row;
    std::stringstream cells(line);
    for (std::string cell; std::getline(cells, cell, ',');) row.push_back(std::stod(cell));
    rows.push_back(row);
  }
  ASSERT_EQ(rows.size(), 1601u);
  const double h = 0.02;
  double worst = 0.0, shifted = 0.0;
  for (int c = 0; c < 9; ++c) {
    for (size_t k = 1; k + 2 < rows.size(); ++k) {
      const double dq = rows[k + 1][1 + c] - rows[k][1 + c];
      worst = std::max(worst, std::abs(dq - h * 0.5 * (rows[k][10 + c] + rows[k + 1][10 + c])));
      shifted = std::max(shifted, std::abs(dq - h * 0.5 * (rows[k + 1][10 + c] + rows[k + 2][10 + c])));
    }
  }
  // T_s^3 / 12 |q'''| with |q'''| up to ~1e2 in the first transient: ~7e-5.
  EXPECT_LT(worst, 1e-4);
  EXPECT_GT(shifted, 10 * worst);
}

TEST(SeraSimulate, DivergedRunIsMarkedNotCrashed) {
  const std::string out = ::testing::TempDir() + "/simulate_set1";
  std::filesystem::remove_all(out);  // a run of an earlier suite would be refused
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
  run = Sera("simulate --strict --config " SERA_SOURCE_DIR "/examples/configs/seed_case.yaml");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.output.find("triangle inequality"), std::string::npos);
}

TEST(SeraSimulate, FreeFallConfigFallsAndRealisticAirframeFlies) {
  const std::string root = SERA_SOURCE_DIR;
  const std::string out = ::testing::TempDir() + "/free_fall";
  std::filesystem::remove_all(out);  // a run of an earlier suite would be refused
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
  std::filesystem::remove_all(realistic);  // a run of an earlier suite would be refused
  run = Sera("simulate --config " + root + "/examples/configs/realistic_airframe.yaml --out " + realistic);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const auto metrics = nlohmann::json::parse(std::ifstream(realistic + "/metrics.json"));
  EXPECT_EQ(metrics["status"], "completed") << run.output;
  EXPECT_TRUE(metrics["tracking_starts_s"].is_number());
}

}  // namespace
