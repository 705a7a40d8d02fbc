// The YAML configuration: defaults, overrides and errors that name the field.
#include "sera/toolbox/config/simulation_config.h"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>

#include <gtest/gtest.h>

#include "sera/toolbox/io/gains_csv.h"

namespace sera::toolbox {
namespace {

std::string ErrorOf(const std::string& yaml) {
  try {
    auto config = ParseSimulationConfig(yaml, "test.yaml");
    ValidateSimulationConfig(config);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(SimulationConfig, EmptyConfigIsTheEmbeddedPhysicalDefault) {
  const SimulationConfig c = ParseSimulationConfig("", "empty");
  EXPECT_EQ(c.plant.num_links(), 3);
  EXPECT_DOUBLE_EQ(c.plant.body_mass_kg, 2.0);                 // PX4 x500, the seed's m_b
  EXPECT_DOUBLE_EQ(c.plant.body_inertia_diag_kgm2[0], 0.021667);
  EXPECT_DOUBLE_EQ(c.plant.rotor_arm_length_m, 0.246);
  EXPECT_TRUE(c.plant_options.rotor_limits.enabled);
  EXPECT_DOUBLE_EQ(*c.plant_options.rotor_limits.max_n, 8.54858);
  EXPECT_TRUE(c.plant.InertiaWarnings().empty());              // every body a rigid body can be
  ASSERT_TRUE(c.controller_options.rotor_band.has_value());    // the controller allocates to that band
  EXPECT_DOUBLE_EQ(c.controller_options.rotor_band->max_n, 8.54858);
  EXPECT_EQ(c.controller_options.allocation, models::AllocationMode::kPriority);
  EXPECT_NEAR(*c.controller_options.tilt_limit_rad, 25 * std::numbers::pi / 180, 1e-15);
  EXPECT_DOUBLE_EQ(c.scenario.approach_s, 5.0);
  EXPECT_EQ(c.scenario.num_samples(), 1600);
  EXPECT_NEAR(c.scenario.initial_q[6], -std::numbers::pi / 4, 1e-15);  // the seed's task
  EXPECT_EQ(c.gains_name, "config");
  EXPECT_EQ(ParseSimulationConfig("", "x").gains.ToVector(), DefaultSimulationConfig().gains.ToVector());
}

TEST(SimulationConfig, LinkWithoutInertiaIsARodOfItsOwnSize) {
  // 0.18 m, 0.12 kg, radius 1 cm: I_x = 0.12 * 1e-4 / 2, I_y = I_z = 0.12 (3e-4 + 0.0324) / 12.
  const SimulationConfig c =
      ParseSimulationConfig("plant:\n  links:\n    - {length_m: 0.18, mass_kg: 0.12}\n    - {length_m: 0.1}\n", "t");
  EXPECT_NEAR(c.plant.links[0].inertia_diag_kgm2[0], 6.0e-6, 1e-18);
  EXPECT_NEAR(c.plant.links[0].inertia_diag_kgm2[1], 3.27e-4, 1e-15);
  EXPECT_NEAR(c.plant.links[0].inertia_diag_kgm2[2], 3.27e-4, 1e-15);
  EXPECT_TRUE(c.plant.InertiaWarnings().empty());
  EXPECT_EQ(c.nominal_model.links[0].inertia_diag_kgm2, c.plant.links[0].inertia_diag_kgm2);
}

TEST(SimulationConfig, SeedCaseFileIsTheBuiltInSeedCase) {
  const SimulationConfig file = LoadSimulationConfig(SERA_SOURCE_DIR "/examples/configs/seed_case.yaml");
  const SimulationConfig seed = SeedCaseConfig();
  const auto& a = file.plant;
  const auto& b = seed.plant;
  EXPECT_EQ(a.body_mass_kg, b.body_mass_kg);
  EXPECT_EQ(a.body_inertia_diag_kgm2, b.body_inertia_diag_kgm2);
  EXPECT_EQ(a.rotor_arm_length_m, b.rotor_arm_length_m);
  EXPECT_EQ(a.thrust_factor, b.thrust_factor);
  EXPECT_EQ(a.drag_factor, b.drag_factor);
  ASSERT_EQ(a.num_links(), b.num_links());
  for (int i = 0; i < a.num_links(); ++i) {
    EXPECT_EQ(a.links[i].length_m, b.links[i].length_m);
    EXPECT_EQ(a.links[i].mass_kg, b.links[i].mass_kg);
    EXPECT_EQ(a.links[i].inertia_diag_kgm2, b.links[i].inertia_diag_kgm2);
  }
  EXPECT_EQ(a.payload_kg, 0.0);
  EXPECT_FALSE(file.plant_options.rotor_limits.enabled);
  EXPECT_FALSE(file.plant_options.rotor_limits.max_n.has_value());
  EXPECT_FALSE(file.controller_options.rotor_band.has_value());
  EXPECT_FALSE(file.controller_options.tilt_limit_rad.has_value());
  EXPECT_FALSE(file.controller_options.reference_acceleration_feedforward);
  EXPECT_EQ(file.scenario.approach_s, 0.0);
  EXPECT_EQ(file.gains.ToVector(), seed.gains.ToVector());
  EXPECT_EQ(file.scenario.initial_q, seed.scenario.initial_q);
}

TEST(SimulationConfig, SeedCaseSet4DemandsForcesNoRotorGives) {
  // The seed's own figures (G1, G2 of set 4) come from the seed case; the
  // band [0, m g] is not met, and the run says so.
  const SimulationConfig c = LoadSimulationConfig(SERA_SOURCE_DIR "/examples/configs/seed_case.yaml");
  auto controller = c.MakeController();
  const tuning::SimulationResult r = c.MakeSimulator().Run(*controller);
  ASSERT_TRUE(r.metrics.within_rotor_limits.has_value());
  EXPECT_FALSE(*r.metrics.within_rotor_limits);
  EXPECT_LT(*r.metrics.min_demanded_rotor_force_n, -18.0);
  EXPECT_GT(*r.metrics.max_demanded_rotor_force_n, 33.0);
}

TEST(SimulationConfig, DefaultGainsFlyTheDefaultInsideTheRotorBand) {
  const SimulationConfig c = DefaultSimulationConfig();
  auto controller = c.MakeController();
  const tuning::SimulationResult r = c.MakeSimulator().Run(*controller);
  ASSERT_EQ(r.status, tuning::SimulationStatus::kCompleted);
  EXPECT_TRUE(*r.metrics.within_rotor_limits);
  EXPECT_GT(*r.metrics.min_demanded_rotor_force_n, 0.0);
  EXPECT_LT(*r.metrics.max_demanded_rotor_force_n, 8.54858);
  EXPECT_GT(*r.metrics.min_altitude_m, 0.3);
  EXPECT_LT(*r.metrics.max_position_deviation_m, 0.1);
}

TEST(SimulationConfig, EveryBadFieldIsNamed) {
  struct Case {
    const char* yaml;
    const char* expected;
  };
  const Case cases[] = {
      {"plant:\n  bdy: {}\n", "unknown key 'plant.bdy' (line 2, column 3)"},
      {"plant:\n  body:\n    mass_kg: -2\n", "plant.body.mass_kg: expected a finite value > 0"},
      {"plant:\n  body:\n    mass_kg: heavy\n", "plant.body.mass_kg: expected a number (line 3"},
      {"plant:\n  body:\n    inertia_diag_kgm2: [1, 2]\n", "plant.body.inertia_diag_kgm2: expected 3 values"},
      {"plant:\n  links: []\n", "plant.links: expected a list of 1 to 6 links"},
      {"plant:\n  links:\n    - {length_m: 0}\n", "plant.links[0].length_m: expected a finite value > 0"},
      {"plant:\n  rotor_force_limits: {enabled: true, min_n: 5, max_n: 1}\n", "plant.rotor_force_limits.max_n"},
      {"plant:\n  actuator_lag: {rotor_time_constant_s: -1}\n", "plant.actuator_lag.rotor_time_constant_s"},
      {"controller:\n  type: mpc\n", "controller.type: expected cascaded_pid or none"},
      {"controller:\n  gains: set9\n", "unknown gain set 'set9'"},
      {"controller:\n  gains: {kp_x: 1}\n", "controller.gains.ki_x: missing"},
      {"controller:\n  gains: {kp_q: 1}\n", "unknown key 'controller.gains.kp_q'"},
      {"controller:\n  integral_limit: 0\n", "controller.integral_limit: expected > 0"},
      {"controller:\n  tilt_limit_deg: 95\n", "controller.tilt_limit_deg: expected 0 < value < 90"},
      {"plant:\n  rotor_force_limits: {max_n: 5}\n", "plant.rotor_force_limits.max_n: 4 x 5 N cannot lift the"},
      {"controller:\n  allocation: mixer\n", "controller.allocation: unknown allocation 'mixer'; expected priority or clip"},
      {"plant:\n  rotor_force_limits: {min_n: 9, max_n: 9}\n", "plant.rotor_force_limits.max_n: expected a finite value > min_n"},
      {"plant:\n  rotor_force_limits: {min_n: -1}\n", "plant.rotor_force_limits.min_n: expected a finite value >= 0"},
      {"plant:\n  rotor_force_limits: {max_n: .nan}\n", "plant.rotor_force_limits.max_n"},
      {"scenario:\n  reference: {approach_s: -1}\n", "scenario.reference.approach_s: expected 0 <= value <= scenario.duration_s"},
      {"scenario:\n  reference: {approach_s: 40}\n", "scenario.reference.approach_s: expected 0 <= value <= scenario.duration_s"},
      {"tuning:\n  goals: [{type: tracking}, {type: min_altitude, min_m: .nan}]\n", "tuning.goals[1].min_m"},
      {"controller:\n  nominal_model: {rotor_force_limits: {}}\n", "unknown key 'controller.nominal_model.rotor_force_limits'"},
      {"scenario:\n  duration_s: 0\n", "scenario.duration_s"},
      {"scenario:\n  initial: {joints_deg: [1, 2]}\n", "scenario.initial.joints_deg: expected 3 values"},
      {"scenario:\n  initial: {attitude_deg: [85, 0, 0]}\n", "scenario.initial.attitude_deg"},
      {"scenario:\n  reference: {x: {amplitude_deg: 1}}\n", "unknown key 'scenario.reference.x.amplitude_deg'"},
      {"simulation:\n  integrator: euler\n", "integrator: expected rk4|cvode-bdf|cvode-adams"},
      {"simulation:\n  rk4_steps_per_sample: 0\n", "simulation.rk4_steps_per_sample: expected 1..100000"},
      {"simulation:\n  embedded_relative_tolerance: 0\n", "simulation.embedded_relative_tolerance: expected a tolerance in (0, 0.1], got 0"},
      {"simulation:\n  arkode_absolute_tolerance: 0.5\n", "simulation.arkode_absolute_tolerance: expected a tolerance in (0, 0.1]"},
      {"simulation:\n  divergence: {max_tilt_deg: 100}\n", "max_tilt_deg: expected 0 < value < 90"},
      {"strict: true\nplant:\n  links: [{inertia_diag_kgm2: [0.0025, 0.0025, 0.0075]}]\n",
       "breaks the triangle inequality"},  // Table 5.1's link
      {"plant: [1, 2\n", "not valid YAML"},
  };
  for (const Case& c : cases) {
    const std::string error = ErrorOf(c.yaml);
    EXPECT_NE(error.find(c.expected), std::string::npos) << "yaml:\n" << c.yaml << "error: " << error;
    EXPECT_EQ(error.rfind("test.yaml", 0), 0u) << error;
  }
}

TEST(SimulationConfig, KeysSetTheirFields) {
  const SimulationConfig c = ParseSimulationConfig(R"(
plant:
  links:
    - {length_m: 0.2, mass_kg: 0.05, inertia_diag_kgm2: [1e-6, 2e-4, 2e-4]}
    - {length_m: 0.2, mass_kg: 0.05, inertia_diag_kgm2: [1e-6, 2e-4, 2e-4]}
  payload_kg: 0.1
  rotor_force_limits: {enabled: true, max_n: 9}
controller:
  nominal_model: {payload_kg: 0}
  gains: set2
  tilt_limit_deg: 30
scenario:
  duration_s: 5
  reference: {z: {offset_m: 2}, joints_deg: [10, 20]}
simulation: {integrator: cvode-adams, divergence: {max_tilt_deg: 60}}
)", "inline");
  EXPECT_EQ(c.plant.num_links(), 2);
  EXPECT_DOUBLE_EQ(c.plant.payload_kg, 0.1);
  EXPECT_DOUBLE_EQ(c.nominal_model.payload_kg, 0.0);
  EXPECT_TRUE(c.plant_options.rotor_limits.enabled);
  EXPECT_DOUBLE_EQ(*c.plant_options.rotor_limits.max_n, 9.0);
  EXPECT_EQ(c.gains.num_links(), 2);
  EXPECT_DOUBLE_EQ(c.gains[6].kp, 15.0);
  EXPECT_NEAR(*c.controller_options.tilt_limit_rad, std::numbers::pi / 6, 1e-15);
  EXPECT_EQ(c.scenario.num_samples(), 250);
  EXPECT_DOUBLE_EQ(c.scenario.position_reference[2].offset, 2.0);
  EXPECT_NEAR(c.scenario.joint_reference_rad[1], 20 * std::numbers::pi / 180, 1e-15);
  EXPECT_EQ(c.simulation.integrator, tuning::IntegratorKind::kCvodeAdams);
  EXPECT_TRUE(ValidateSimulationConfig(c).empty());
}

// The adaptive integrators' tolerances are configuration keys: they reach the
// simulator, and a tighter tolerance costs more right-hand sides for a G1
// that agrees with the default's.
TEST(SimulationConfig, IntegratorTolerancesReachTheSimulator) {
  const char* base = "scenario: {duration_s: 2}\n";
  const SimulationConfig defaults = ParseSimulationConfig(base, "inline");
  const SimulationConfig loose = ParseSimulationConfig(std::string(base) + R"(simulation:
  embedded_relative_tolerance: 1e-5
  embedded_absolute_tolerance: 1e-7
)", "inline");
  const SimulationConfig tight = ParseSimulationConfig(std::string(base) + R"(simulation:
  embedded_relative_tolerance: 1e-9
  embedded_absolute_tolerance: 1e-11
  arkode_relative_tolerance: 1e-8
  arkode_absolute_tolerance: 1e-10
)", "inline");
  EXPECT_DOUBLE_EQ(tight.simulation.embedded_rk.relative_tolerance, 1e-9);
  EXPECT_DOUBLE_EQ(tight.simulation.embedded_rk.absolute_tolerance, 1e-11);
  EXPECT_DOUBLE_EQ(tight.simulation.arkode.relative_tolerance, 1e-8);
  EXPECT_DOUBLE_EQ(tight.simulation.arkode.absolute_tolerance, 1e-10);
  // The documented default (docs/simulation.md, Integration).
  EXPECT_DOUBLE_EQ(defaults.simulation.embedded_rk.relative_tolerance, 1e-8);
  EXPECT_DOUBLE_EQ(defaults.simulation.embedded_rk.absolute_tolerance, 1e-10);
  const auto fly = [](const SimulationConfig& c) {
    auto controller = c.MakeController();
    return c.MakeSimulator().Run(*controller);
  };
  const tuning::SimulationResult a = fly(loose), b = fly(tight), d = fly(defaults);
  ASSERT_EQ(a.status, tuning::SimulationStatus::kCompleted);
  ASSERT_EQ(b.status, tuning::SimulationStatus::kCompleted);
  ASSERT_EQ(d.status, tuning::SimulationStatus::kCompleted);
  EXPECT_GT(b.derivative_evaluations, 2 * a.derivative_evaluations);
  EXPECT_NEAR(a.metrics.g1 / b.metrics.g1, 1.0, 1e-4);
  EXPECT_NEAR(d.metrics.g1 / b.metrics.g1, 1.0, 1e-6);
}

TEST(SimulationConfig, PayloadOverrideReachesThePlantOnly) {
  SimulationConfig c;
  ApplyArmOverrides(c, 0.05, 0.05, 0.2);
  EXPECT_DOUBLE_EQ(c.plant.payload_kg, 0.2);
  EXPECT_DOUBLE_EQ(c.nominal_model.payload_kg, 0.0);
  EXPECT_DOUBLE_EQ(c.plant.links[2].length_m, 0.05);
  EXPECT_DOUBLE_EQ(c.nominal_model.links[2].mass_kg, 0.05);
}

TEST(SimulationConfig, ShippedConfigsLoadAndValidate) {
  for (const char* name : {"free_fall.yaml", "realistic_airframe.yaml"}) {
    const auto c = LoadSimulationConfig(std::string(SERA_SOURCE_DIR) + "/examples/configs/" + name);
    EXPECT_TRUE(ValidateSimulationConfig(c).empty()) << name << ": consistent inertias expected";
  }
}

TEST(SimulationConfig, EveryShippedConfigLoads) {
  int loaded = 0;
  for (const auto& entry : std::filesystem::directory_iterator(std::string(SERA_SOURCE_DIR) + "/examples/configs")) {
    if (entry.path().extension() != ".yaml") continue;
    EXPECT_NO_THROW(LoadSimulationConfig(entry.path().string())) << entry.path();
    ++loaded;
  }
  EXPECT_GE(loaded, 5);
}

TEST(SimulationConfig, RobustPayloadConfigsDifferInWhatTheControllerKnows) {
  const std::string dir = std::string(SERA_SOURCE_DIR) + "/examples/configs/";
  const auto unknown = LoadSimulationConfig(dir + "robust_payloads.yaml");
  const auto known = LoadSimulationConfig(dir + "robust_payloads_known.yaml");
  ASSERT_EQ(unknown.tuning.plants.size(), 4u);
  ASSERT_EQ(known.tuning.plants.size(), 3u);  // 0 ... 0.2 kg: the x500 lifts 0.2 kg with T/W 1.39
  for (size_t i = 0; i < 4; ++i) {
    EXPECT_DOUBLE_EQ(*unknown.tuning.plants[i].payload_kg, 0.1 * static_cast<double>(i));
    EXPECT_FALSE(unknown.tuning.plants[i].payload_known);
    if (i >= 3) continue;
    EXPECT_DOUBLE_EQ(*known.tuning.plants[i].payload_kg, 0.1 * static_cast<double>(i));
    EXPECT_TRUE(known.tuning.plants[i].payload_known);
  }
  // The known-payload file keeps the default 10 deg overshoot; the unknown one states 40 deg.
  auto overshoot_limit_deg = [](const SimulationConfig& c) {
    for (const auto& g : c.tuning.goals)
      if (g.type == tuning::GoalType::kOvershoot && g.hard) return g.limit * 180.0 / std::numbers::pi;
    return -1.0;
  };
  EXPECT_NEAR(overshoot_limit_deg(known), 10.0, 1e-9);
  EXPECT_NEAR(overshoot_limit_deg(unknown), 40.0, 1e-9);
}

TEST(GainsCsv, ReadsTheNamedColumnsOfARow) {
  const std::string path = ::testing::TempDir() + "/gains.csv";
  {
    std::ofstream out(path);
    out << "g1,";
    const auto names = tuning::PidGains::GainNames(3);
    for (size_t i = 0; i < names.size(); ++i) out << names[i] << (i + 1 < names.size() ? "," : "\n");
    for (int row = 0; row < 2; ++row) {
      out << 123;
      for (size_t i = 0; i < names.size(); ++i) out << "," << row + 0.5 * i;
      out << "\n";
    }
  }
  const auto gains = ReadGainsCsv(path, 1, 3);
  EXPECT_DOUBLE_EQ(gains[0].kp, 1.0);
  EXPECT_DOUBLE_EQ(gains[8].kd, 1.0 + 0.5 * 26);
  EXPECT_THROW(ReadGainsCsv(path, 2, 3), std::invalid_argument);
  EXPECT_THROW(ReadGainsCsv(path, 0, 4), std::invalid_argument);  // no kp_eta4 column
}

}  // namespace
}  // namespace sera::toolbox
