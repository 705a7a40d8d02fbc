// config.yaml of a run folder reads back to the same configuration: written
// again, it is the same text, and every number round-trips exactly.
#include "sera/toolbox/config/resolved_config.h"

#include <cstdio>
#include <fstream>
#include <string>

#include <unistd.h>

#include <gtest/gtest.h>

namespace sera::toolbox {
namespace {

void ExpectRoundTrip(const SimulationConfig& c) {
  const std::string once = ResolvedConfigYaml(c);
  const SimulationConfig again = ParseSimulationConfig(once, "config.yaml");
  EXPECT_EQ(ResolvedConfigYaml(again), once);
  EXPECT_EQ(again.gains.ToVector(), c.gains.ToVector());
  EXPECT_EQ(again.scenario.initial_q, c.scenario.initial_q);
  EXPECT_EQ(again.scenario.joint_reference_rad, c.scenario.joint_reference_rad);
  EXPECT_EQ(again.plant.links.size(), c.plant.links.size());
  EXPECT_EQ(again.plant.payload_kg, c.plant.payload_kg);
  const auto goals = ResolveGoals(c.tuning, c.plant, c.plant_options);
  const auto goals_again = ResolveGoals(again.tuning, again.plant, again.plant_options);
  ASSERT_EQ(goals.size(), goals_again.size());
  for (size_t i = 0; i < goals.size(); ++i) {
    EXPECT_EQ(goals[i].limit, goals_again[i].limit) << i;
    EXPECT_EQ(goals[i].hard, goals_again[i].hard) << i;
  }
  const auto s = ResolveScales(c.tuning.scales, c.plant, c.plant_options);
  const auto s_again = ResolveScales(again.tuning.scales, again.plant, again.plant_options);
  EXPECT_EQ(s.error, s_again.error);
  EXPECT_EQ(s.rate, s_again.rate);
}

TEST(ResolvedConfig, SeedCaseRoundTrips) { ExpectRoundTrip(SeedCaseConfig()); }
TEST(ResolvedConfig, EmbeddedDefaultRoundTrips) { ExpectRoundTrip(DefaultSimulationConfig()); }

// A run folder's file sets every key, so it reads the same over either base;
// a file from before the physical default (no approach, tilt or allocation
// keys) gets the seed case's values it was written under.
TEST(ResolvedConfig, RunFolderFilesReadOverTheSeedCase) {
  const std::string path = ::testing::TempDir() + "/resolved_" + std::to_string(::getpid()) + ".yaml";
  std::ofstream(path) << ResolvedConfigYaml(DefaultSimulationConfig());
  const SimulationConfig now = LoadResolvedConfig(path);
  EXPECT_EQ(now.scenario.approach_s, 5.0);
  EXPECT_TRUE(now.controller_options.tilt_limit_rad.has_value());
  EXPECT_TRUE(now.controller_options.rotor_band.has_value());
  EXPECT_TRUE(now.controller_options.reference_acceleration_feedforward);
  EXPECT_EQ(ResolvedConfigYaml(now), ResolvedConfigYaml(DefaultSimulationConfig()));
  std::ofstream(path) << ResolvedConfigYaml(SeedCaseConfig());
  EXPECT_EQ(ResolvedConfigYaml(LoadResolvedConfig(path)), ResolvedConfigYaml(SeedCaseConfig()));
  // An older file: no approach_s, tilt_limit_deg or allocation keys, no max_n.
  std::ofstream(path) << "plant:\n  rotor_force_limits: {enabled: false, min_n: 0}\ncontroller:\n  gains: set4\n";
  const SimulationConfig old = LoadResolvedConfig(path);
  EXPECT_EQ(old.scenario.approach_s, 0.0);
  EXPECT_FALSE(old.controller_options.tilt_limit_rad.has_value());
  EXPECT_FALSE(old.plant_options.rotor_limits.max_n.has_value());
  EXPECT_DOUBLE_EQ(old.plant.body_inertia_diag_kgm2[0], 1.24);
  std::remove(path.c_str());
}

TEST(ResolvedConfig, ExampleConfigurationsRoundTrip) {
  for (const char* path : {SERA_SOURCE_DIR "/examples/configs/two_link_payload.yaml",
                           SERA_SOURCE_DIR "/examples/configs/realistic_airframe.yaml"}) {
    SCOPED_TRACE(path);
    ExpectRoundTrip(LoadSimulationConfig(path));
  }
}

TEST(ResolvedConfig, RobustPlantsRoundTrip) {
  SimulationConfig c = ParseSimulationConfig(
      "tuning:\n  plants:\n    - {payload_kg: 0.1}\n    - {payload_kg: 0.3, payload_known: true, link_mass_kg: 0.2}\n",
      "test");
  ExpectRoundTrip(c);
  const SimulationConfig again = ParseSimulationConfig(ResolvedConfigYaml(c), "again");
  ASSERT_EQ(again.tuning.plants.size(), 2u);
  EXPECT_TRUE(again.tuning.plants[1].payload_known);
  EXPECT_EQ(*again.tuning.plants[1].link_mass_kg, 0.2);
}

}  // namespace
}  // namespace sera::toolbox
