// Reproduces the seed's Tables 5.3 and 5.4: manual gain sets 1–4 flown on the
// §5.5 scenario with two arm configurations (0.1 m / 0.1 kg links and
// 0.05 m / 0.05 kg links), our figures printed beside the seed's.
//
// Also prints the Routh table's first column of the linearised horizontal
// cascade s^4 + Kd_a s^3 + (Kp_a + Kd_a Kd_x) s^2 + (Kp_a Kd_x + Kd_a Kp_x) s
// + Kp_a Kp_x, which predicts which sets can fly at all.
//
//   build/release/examples/example_manual_gain_tables [--seed-table PATH]
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "sera/toolbox/config/simulation_config.h"

using namespace sera;

namespace {

struct SeedRow {
  double overshoot[3], settling[3], position_deviation, attitude_deviation;
};

// table,arm_link_length_m,arm_link_mass_kg,method,overshoot_link1_deg,settling_link1_s,...
std::map<std::string, SeedRow> ReadSeedTable(const std::string& path) {
  std::map<std::string, SeedRow> rows;
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    std::vector<std::string> c;
    std::stringstream s(line);
    for (std::string cell; std::getline(s, cell, ',');) c.push_back(cell);
    if (c.size() < 12) continue;
    SeedRow r;
    for (int i = 0; i < 3; ++i) {
      r.overshoot[i] = std::stod(c[4 + 2 * i]);
      r.settling[i] = std::stod(c[5 + 2 * i]);
    }
    r.position_deviation = std::stod(c[10]);
    r.attitude_deviation = std::stod(c[11]);
    rows[c[1] + "/" + c[3]] = r;
  }
  return rows;
}

// First column of the Routh table of the linearised horizontal cascade.
std::vector<double> RouthFirstColumn(const tuning::PidGains& g) {
  const double kpx = g[0].kp, kdx = g[0].kd, kpa = g[4].kp, kda = g[4].kd;
  const double a0 = 1, a1 = kda, a2 = kpa + kda * kdx, a3 = kpa * kdx + kda * kpx, a4 = kpa * kpx;
  const double b1 = (a1 * a2 - a0 * a3) / a1;
  const double c1 = (b1 * a3 - a1 * a4) / b1;
  return {a0, a1, b1, c1, a4};
}

std::string Cell(const std::optional<double>& v, int precision) {
  if (!v) return "-";
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.*f", precision, *v);
  return buffer;
}

}  // namespace

int main(int argc, char** argv) {
  std::string seed_table = std::string(SERA_SOURCE_DIR) + "/examples/seed_tables/table_5_3_to_5_6_performance.csv";
  if (argc == 3 && std::string(argv[1]) == "--seed-table") seed_table = argv[2];
  const auto seed = ReadSeedTable(seed_table);
  if (seed.empty()) {
    std::cerr << "cannot read the seed's table at " << seed_table << "\n";
    return 1;
  }
  std::cout << "Seed Tables 5.3 (0.1 m / 0.1 kg links) and 5.4 (0.05 m / 0.05 kg links): ours | seed\n"
            << "overshoot (deg) and settling time (s) per link; deviations over the tracking phase\n"
            << "(from the first time the position error is below 0.1 m)\n\n";
  for (const double arm : {0.1, 0.05}) {
    std::printf("== seed case, arm links %.2f m, %.2f kg (Table %s)\n", arm, arm, arm == 0.1 ? "5.3" : "5.4");
    std::printf("%-5s %-9s %-13s %-13s %-13s %-13s %-13s %-13s %-12s %-12s %s\n", "set", "status",
                "os1", "ts1", "os2", "ts2", "os3", "ts3", "pos_dev_m", "att_dev_deg", "G1 / G2");
    for (const std::string set : {"set1", "set2", "set3", "set4"}) {
      // The seed case (examples/configs/seed_case.yaml), as Tables 5.3-5.4 fly it.
      toolbox::SimulationConfig config = toolbox::SeedCaseConfig();
      toolbox::ApplyArmOverrides(config, arm, arm, std::nullopt);
      config.gains = tuning::PidGains::Named(set, 3);
      const auto simulator = config.MakeSimulator();
      auto controller = config.MakeController();
      const auto r = simulator.Run(*controller);
      const auto& m = r.metrics;
      char key[32];
      std::snprintf(key, sizeof key, "%g/%s", arm, set.c_str());
      const SeedRow& s = seed.at(key);
      auto pair = [](const std::string& ours, double theirs) {
        char b[40];
        std::snprintf(b, sizeof b, "%s|%.4g", ours.c_str(), theirs);
        return std::string(b);
      };
      std::string status = tuning::ToString(r.status);
      if (r.diverged_at_s) status += "@" + Cell(r.diverged_at_s, 1) + "s";
      std::printf("%-5s %-9s", set.c_str(), status.c_str());
      for (int i = 0; i < 3; ++i) {
        std::printf(" %-13s", pair(Cell(m.overshoot_deg[i], 1), s.overshoot[i]).c_str());
        std::printf(" %-13s", pair(Cell(m.settling_time_s[i], 1), s.settling[i]).c_str());
      }
      std::printf(" %-12s %-12s %.4g / %.4g\n", pair(Cell(m.max_position_deviation_m, 3), s.position_deviation).c_str(),
                  pair(Cell(m.max_attitude_deviation_deg, 1), s.attitude_deviation).c_str(), m.g1, m.g2);
    }
    std::printf("\n");
  }
  std::cout << "Routh first column of the linearised horizontal cascade (all > 0 <=> stable):\n";
  for (const std::string set : {"set1", "set2", "set3", "set4"}) {
    const auto col = RouthFirstColumn(tuning::PidGains::Named(set, 3));
    bool stable = true;
    std::printf("  %s:", set.c_str());
    for (double v : col) {
      std::printf(" %8.3f", v);
      stable = stable && v > 0;
    }
    std::printf("  -> %s\n", stable ? "stable" : "unstable");
  }
  return 0;
}
