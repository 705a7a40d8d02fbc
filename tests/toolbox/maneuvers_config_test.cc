// The configuration of maneuvers, disturbances and noise: tuning.scenarios
// (blocks over the base scenario, named), scenario.disturbance,
// scenario.sensor_noise, scenario.payload_events and tuning.noise_*: keys
// reach their fields in SI units, bad fields are named with their range, the
// plant cases are plants x scenarios x realisations with seeds from
// tuning.noise_seed and the realisation alone, the resolved config reads back
// to the same flights, and the shipped maneuvers.yaml loads.
#include <filesystem>
#include <numbers>

#include <gtest/gtest.h>

#include "sera/toolbox/config/resolved_config.h"
#include "sera/toolbox/config/simulation_config.h"

namespace sera::toolbox {
namespace {

constexpr double kDegree = std::numbers::pi / 180.0;

std::string ManeuverErrorOf(const std::string& yaml) {
  try {
    auto config = ParseSimulationConfig(yaml, "test.yaml");
    ValidateSimulationConfig(config);
    MakeTuningProblem(config);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

const char* kTwoManeuvers = R"(
scenario:
  duration_s: 4
  sensor_noise: {position_m: 0.01, attitude_deg: 0.5}
tuning:
  noise_realisations: 3
  noise_statistic: p90
  noise_seed: 7
  scenarios:
    - name: circle
    - name: pushed step
      duration_s: 2
      reference:
        x: {offset_m: 1, amplitude_m: 0}
      disturbance: {type: gust, force_n: [0.1, 0, 0], gust_force_std_n: [0.2, 0.2, 0], gust_time_constant_s: 0.5,
                    start_s: 0.5, end_s: 1.5}
      sensor_noise: {joints_deg: 1, joint_rates_deg_s: 2}
      payload_events: [{time_s: 1, payload_kg: 0.05}]
)";

TEST(ManeuversConfig, KeysReachTheirFieldsInSiUnits) {
  const SimulationConfig c = ParseSimulationConfig(kTwoManeuvers, "test.yaml");
  ValidateSimulationConfig(c);
  ASSERT_EQ(c.tuning.scenarios.size(), 2u);
  EXPECT_EQ(c.tuning.noise_realisations, 3);
  EXPECT_EQ(c.tuning.noise_statistic, tuning::NoiseStatistic::kP90);
  EXPECT_EQ(c.tuning.noise_seed, 7u);
  const tuning::Scenario& circle = c.tuning.scenarios[0];
  const tuning::Scenario& step = c.tuning.scenarios[1];
  EXPECT_EQ(circle.name, "circle");
  EXPECT_EQ(circle.duration_s, 4.0);  // the base's
  EXPECT_DOUBLE_EQ(circle.sensor_noise.attitude_rad, 0.5 * kDegree);  // inherited from the base
  EXPECT_EQ(step.duration_s, 2.0);
  EXPECT_EQ(step.position_reference[0].offset, 1.0);
  EXPECT_EQ(step.position_reference[0].amplitude, 0.0);
  EXPECT_EQ(step.position_reference[1].amplitude, 1.0);  // the base's y circle
  EXPECT_EQ(step.disturbance.type, tuning::DisturbanceType::kGust);
  EXPECT_EQ(step.disturbance.gust_force_std_n[1], 0.2);
  EXPECT_EQ(step.disturbance.end_s, 1.5);
  EXPECT_DOUBLE_EQ(step.sensor_noise.joints_rad, kDegree);
  EXPECT_DOUBLE_EQ(step.sensor_noise.joint_rates_rad_s, 2 * kDegree);
  EXPECT_EQ(step.sensor_noise.position_m, 0.01);  // the block applies over the base's noise
  ASSERT_EQ(step.payload_events.size(), 1u);
  EXPECT_EQ(step.payload_events[0].payload_kg, 0.05);
  // The base's approach (5 s in the default) is cut to the shorter flight.
  EXPECT_EQ(step.approach_s, 2.0);
}

TEST(ManeuversConfig, PlantCasesArePlantsTimesScenariosTimesRealisations) {
  SimulationConfig c = ParseSimulationConfig(kTwoManeuvers, "test.yaml");
  PlantOverride light, heavy;
  light.name = "light";
  light.payload_kg = 0.0;
  heavy.name = "heavy";
  heavy.payload_kg = 0.1;
  c.tuning.plants = {light, heavy};
  const auto cases = MakePlantCases(c);
  ASSERT_EQ(cases.size(), 2u * 2u * 3u);
  EXPECT_EQ(cases[0].name, "light on circle, realisation 0");
  EXPECT_EQ(cases[4].name, "light on pushed step, realisation 1");
  EXPECT_EQ(cases[6].name, "heavy on circle, realisation 0");
  EXPECT_EQ(cases[6].simulator.plant().payload_kg, 0.1);
  // Seeds: from the noise seed, the scenario and the realisation only, the
  // same for every plant (common random numbers across plants too).
  EXPECT_EQ(cases[1].simulator.scenario().seed, FlightSeed(7, 0, 1));
  EXPECT_EQ(cases[7].simulator.scenario().seed, FlightSeed(7, 0, 1));
  EXPECT_EQ(cases[5].simulator.scenario().seed, FlightSeed(7, 1, 2));
  EXPECT_NE(FlightSeed(7, 0, 1), FlightSeed(7, 0, 2));
  EXPECT_NE(FlightSeed(7, 0, 1), FlightSeed(8, 0, 1));
  const tuning::PidTuningProblem problem = MakeTuningProblem(c);
  EXPECT_EQ(problem.num_plants(), 12);
  EXPECT_EQ(problem.options().noise_realisations, 3);
}

TEST(ManeuversConfig, WithoutScenariosOrNoiseTheCasesAreThoseOfBefore) {
  const SimulationConfig c = DefaultSimulationConfig();
  const auto cases = MakePlantCases(c);
  ASSERT_EQ(cases.size(), 1u);
  EXPECT_EQ(cases[0].name, "nominal");
  EXPECT_FALSE(cases[0].simulator.scenario().perturbed());
  // The resolved default writes none of the new keys (the MPC's
  // disturbance_time_constant_s is another key).
  const std::string yaml = ResolvedConfigYaml(c);
  for (const char* key : {"disturbance:", "sensor_noise:", "payload_events:", "scenarios:", "noise_"})
    EXPECT_EQ(yaml.find(key), std::string::npos) << key;
}

TEST(ManeuversConfig, TheResolvedConfigReadsBackToTheSameFlights) {
  const SimulationConfig c = ParseSimulationConfig(kTwoManeuvers, "test.yaml");
  const std::string yaml = ResolvedConfigYaml(c);
  const SimulationConfig again = ParseSimulationConfig(yaml, "resolved.yaml");
  EXPECT_EQ(ResolvedConfigYaml(again), yaml);
  ASSERT_EQ(again.tuning.scenarios.size(), 2u);
  const tuning::Scenario& a = c.tuning.scenarios[1];
  const tuning::Scenario& b = again.tuning.scenarios[1];
  EXPECT_EQ(a.disturbance.gust_force_std_n, b.disturbance.gust_force_std_n);
  EXPECT_EQ(a.sensor_noise.joints_rad, b.sensor_noise.joints_rad);
  EXPECT_EQ(a.payload_events.size(), b.payload_events.size());
  // A scenario without a disturbance stays without one when the base has one.
  const SimulationConfig pushed_base = ParseSimulationConfig(R"(
scenario:
  disturbance: {type: step, force_n: [0.2, 0, 0]}
tuning:
  scenarios:
    - {name: calm, disturbance: {type: none}}
)",
                                                             "test.yaml");
  ASSERT_EQ(pushed_base.tuning.scenarios[0].disturbance.type, tuning::DisturbanceType::kNone);
  const SimulationConfig read = ParseSimulationConfig(ResolvedConfigYaml(pushed_base), "resolved.yaml");
  EXPECT_EQ(read.tuning.scenarios[0].disturbance.type, tuning::DisturbanceType::kNone);
  EXPECT_EQ(read.scenario.disturbance.type, tuning::DisturbanceType::kStep);
}

TEST(ManeuversConfig, EveryBadFieldIsNamedWithItsRange) {
  struct Case {
    const char* yaml;
    const char* expected;
  };
  const Case cases[] = {
      {"tuning:\n  scenarios:\n    - {name: a, duraton_s: 4}\n", "unknown key 'tuning.scenarios[0].duraton_s'"},
      {"tuning:\n  scenarios:\n    - {duration_s: 4}\n", "tuning.scenarios[0].name: missing"},
      {"tuning:\n  scenarios:\n    - {name: a}\n    - {name: a}\n", "tuning.scenarios[1].name: 'a' is also the name"},
      {"tuning:\n  scenarios: []\n", "tuning.scenarios: expected a list"},
      {"tuning:\n  scenarios:\n    - {name: a, sample_time_s: 0.01}\n", "tuning.scenarios[0].sample_time_s: expected the base"},
      {"tuning:\n  scenarios:\n    - {name: a, duration_s: 1.01}\n", "tuning.scenarios[0].duration_s"},
      {"tuning:\n  scenarios:\n    - {name: a, initial: {joints_deg: [1]}}\n", "tuning.scenarios[0].initial.joints_deg"},
      {"scenario:\n  sensor_noise: {position_m: -0.01}\n",
       "scenario.sensor_noise.position_m: expected a standard deviation 0..1 m, got -0.01"},
      {"scenario:\n  sensor_noise: {attitude_deg: .nan}\n", "scenario.sensor_noise.attitude_deg"},
      {"scenario:\n  sensor_noise: {pos_m: 1}\n", "unknown key 'scenario.sensor_noise.pos_m'"},
      {"tuning:\n  scenarios:\n    - {name: a, sensor_noise: {joints_deg: -1}}\n",
       "tuning.scenarios[0].sensor_noise.joints_deg: expected a standard deviation 0..30 deg"},
      {"scenario:\n  disturbance: {force_n: [1, 0, 0]}\n", "scenario.disturbance.type: missing"},
      {"scenario:\n  disturbance: {type: wind}\n", "scenario.disturbance.type: expected none, step, sinusoid or gust"},
      {"scenario:\n  disturbance: {type: gust, gust_time_constant_s: 0}\n", "scenario.disturbance.gust_time_constant_s"},
      {"scenario:\n  disturbance: {type: step, force_n: [1, 2]}\n", "scenario.disturbance.force_n: expected 3 values"},
      {"scenario:\n  disturbance: {type: step, start_s: 3, end_s: 2}\n", "scenario.disturbance.end_s"},
      {"scenario:\n  payload_events: [{time_s: 0, payload_kg: 0.1}]\n", "scenario.payload_events[0].time_s"},
      {"scenario:\n  payload_events: [{time_s: 1, payload_kg: -0.1}]\n", "scenario.payload_events[0].payload_kg"},
      {"scenario:\n  payload_events: [{time_s: 1}]\n", "scenario.payload_events[0]: expected time_s and payload_kg"},
      {"tuning:\n  noise_realisations: 0\n", "tuning.noise_realisations: expected 1..100, got 0"},
      {"tuning:\n  noise_realisations: 101\n", "tuning.noise_realisations"},
      {"tuning:\n  noise_statistic: median\n", "tuning.noise_statistic: expected mean, p90 or max"},
  };
  for (const Case& c : cases) {
    const std::string error = ManeuverErrorOf(c.yaml);
    EXPECT_NE(error.find(c.expected), std::string::npos) << "yaml:\n" << c.yaml << "error: " << error;
  }
}

TEST(ManeuversConfig, TheShippedManeuversFileLoadsAndFliesItsScenarios) {
  const std::filesystem::path file = std::filesystem::path(SERA_SOURCE_DIR) / "examples/configs/maneuvers.yaml";
  const SimulationConfig c = LoadSimulationConfig(file.string());
  ValidateSimulationConfig(c);
  EXPECT_GE(c.tuning.scenarios.size(), 6u);
  const tuning::PidTuningProblem problem = MakeTuningProblem(c);
  EXPECT_EQ(problem.num_plants(), static_cast<int>(c.tuning.scenarios.size()));
  bool gust = false, pick_up = false;
  for (const auto& s : c.tuning.scenarios) {
    gust = gust || s.disturbance.type == tuning::DisturbanceType::kGust;
    pick_up = pick_up || !s.payload_events.empty();
  }
  EXPECT_TRUE(gust);
  EXPECT_TRUE(pick_up);
}

}  // namespace
}  // namespace sera::toolbox
