// config.yaml of a run folder reads back to the same configuration: written
// again, it is the same text, and every number round-trips exactly.
#include "sera/toolbox/config/resolved_config.h"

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

TEST(ResolvedConfig, DefaultConfigurationRoundTrips) { ExpectRoundTrip(SimulationConfig{}); }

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
