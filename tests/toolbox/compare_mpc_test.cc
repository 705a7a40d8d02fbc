// `sera compare`'s MPC method and the `mpc:` section: the section's keys and
// their errors, its round trip through config.yaml, the MPC's rotor forces in
// the PID's band on the x500, real-time flags, and mpc.tune within --budget,
// counted, and the same for any thread count.
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "sera/toolbox/config/mpc_settings.h"
#include "sera/toolbox/config/resolved_config.h"
#include "sera/toolbox/config/simulation_config.h"
#include "sera/toolbox/jobs/compare_mpc.h"
#include "tests/common/cli_run.h"

namespace sera::toolbox {
namespace {

// The message of ParseSimulationConfig's refusal of `yaml` (empty: accepted).
std::string Refusal(const std::string& yaml) {
  try {
    ParseSimulationConfig(yaml, "test.yaml");
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(MpcSettings, AnUnknownKeyIsRefusedNamingIt) {
  const std::string why = Refusal("mpc:\n  horizon: 12\n");
  EXPECT_NE(why.find("mpc.horizon"), std::string::npos) << why;
  EXPECT_NE(why.find("prediction_horizon"), std::string::npos) << "the allowed keys are listed: " << why;
  const std::string weight = Refusal("mpc:\n  weights: {altitude: 3}\n");
  EXPECT_NE(weight.find("mpc.weights.altitude"), std::string::npos) << weight;
}

TEST(MpcSettings, ANegativeWeightIsRefusedNamingTheFieldAndTheRange) {
  const std::string why = Refusal("mpc:\n  weights: {position: -1}\n");
  EXPECT_NE(why.find("mpc.weights.position: expected >= 0 (m^-2), got -1"), std::string::npos) << why;
  const std::string change = Refusal("mpc:\n  weights: {rotor_force_change: 0}\n");
  EXPECT_NE(change.find("mpc.weights.rotor_force_change: expected > 0"), std::string::npos) << change;
  EXPECT_NE(Refusal("mpc:\n  control_horizon: 12\n").find("mpc.control_horizon: expected 1 <= control_horizon <= "
                                                           "prediction_horizon (10), got 12"),
            std::string::npos);
  EXPECT_NE(Refusal("mpc:\n  max_solve_ms: -2\n").find("mpc.max_solve_ms: expected >= 0"), std::string::npos);
  EXPECT_NE(Refusal("mpc:\n  prediction_horizon: 0\n").find("mpc.prediction_horizon"), std::string::npos);
  EXPECT_EQ(Refusal("mpc:\n  weights: {tilt: 0}\n"), "") << "a state weight may be zero";
}

TEST(MpcSettings, TheEmbeddedDefaultIsTheCompiledOne) {
  const MpcSettings embedded = DefaultSimulationConfig().mpc;
  const MpcSettings compiled;
  EXPECT_EQ(tuning::MpcWeightsVector(embedded.options.weights), tuning::MpcWeightsVector(compiled.options.weights));
  EXPECT_EQ(embedded.options.prediction_horizon, compiled.options.prediction_horizon);
  EXPECT_EQ(embedded.options.control_horizon, compiled.options.control_horizon);
  EXPECT_EQ(embedded.options.offset_free, compiled.options.offset_free);
  EXPECT_EQ(embedded.options.disturbance_time_constant_s, compiled.options.disturbance_time_constant_s);
  EXPECT_EQ(embedded.options.relinearise_rad, compiled.options.relinearise_rad);
  EXPECT_EQ(embedded.options.max_solve_s, compiled.options.max_solve_s);
  EXPECT_EQ(embedded.tune, compiled.tune);
}

TEST(MpcSettings, ReadsBackFromConfigYamlBitForBit) {
  const SimulationConfig c = ParseSimulationConfig(
      "mpc:\n  prediction_horizon: 14\n  control_horizon: 5\n  weights: {position: 123.456, tilt: 0, "
      "joint_torque_change: 0.3}\n  terminal_cost: false\n  offset_free: false\n  disturbance_time_constant_s: 0.37\n"
      "  relinearise_deg: 1.7\n  max_solve_ms: 0.3\n  qp_max_iterations: 17\n  tune: true\n  tune_decades: 1.25\n",
      "test.yaml");
  const SimulationConfig again = ParseSimulationConfig(ResolvedConfigYaml(c), "config.yaml");
  const tuning::MpcOptions &a = c.mpc.options, &b = again.mpc.options;
  EXPECT_EQ(a.prediction_horizon, 14);
  EXPECT_EQ(a.control_horizon, 5);
  EXPECT_EQ(a.weights.position, 123.456);
  EXPECT_EQ(a.max_solve_s, 0.3 / 1e3);
  EXPECT_EQ(tuning::MpcWeightsVector(a.weights), tuning::MpcWeightsVector(b.weights));
  EXPECT_EQ(a.prediction_horizon, b.prediction_horizon);
  EXPECT_EQ(a.control_horizon, b.control_horizon);
  EXPECT_EQ(a.terminal_cost, b.terminal_cost);
  EXPECT_EQ(a.offset_free, b.offset_free);
  EXPECT_EQ(a.disturbance_time_constant_s, b.disturbance_time_constant_s);
  EXPECT_EQ(a.relinearise_rad, b.relinearise_rad);
  EXPECT_EQ(a.max_solve_s, b.max_solve_s);
  EXPECT_EQ(a.qp.max_iterations, b.qp.max_iterations);
  EXPECT_EQ(c.mpc.tune, again.mpc.tune);
  EXPECT_EQ(c.mpc.tune_decades, again.mpc.tune_decades);
}

TEST(MpcSettings, SeraExitsTwoNamingTheField) {
  const std::string config = ::testing::TempDir() + "/mpc_negative_weight.yaml";
  std::ofstream(config) << "mpc:\n  weights:\n    yaw: -4\n";
  const testing::CliRun run = testing::Sera("compare --config " + config + " --methods mpc --quiet --out " +
                                            ::testing::TempDir() + "/mpc_negative_weight_out");
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_NE(run.output.find("mpc.weights.yaw: expected >= 0"), std::string::npos) << run.output;
}

// The default airframe (x500: rotors push only, up to 8.55 N) on the first
// `seconds` of the default task.
SimulationConfig ShortDefault(double seconds) {
  SimulationConfig c = DefaultSimulationConfig();
  c.scenario.duration_s = seconds;
  c.scenario.approach_s = std::min(c.scenario.approach_s, seconds);
  return c;
}

TEST(CompareMpc, RotorForcesStayInThePidsBand) {
  SimulationConfig c = ShortDefault(8.0);
  ApplyArmOverrides(c, std::nullopt, std::nullopt, 0.2);  // a payload the MPC does not know
  ASSERT_TRUE(c.controller_options.rotor_band.has_value());
  const double f_max = c.controller_options.rotor_band->max_n;
  EXPECT_EQ(f_max, 8.54858);
  const MethodOutcome o = RunMpcMethod({c, "", 1, 1, false, std::nullopt});
  ASSERT_EQ(o.result.status, tuning::SimulationStatus::kCompleted) << o.result.divergence_reason;
  const tuning::Trajectory& t = o.result.trajectory;
  EXPECT_GE(t.rotor_forces.minCoeff(), 0.0);
  EXPECT_LE(t.rotor_forces.maxCoeff(), f_max);
  EXPECT_GE(t.demanded_rotor_forces.minCoeff(), -1e-9);
  EXPECT_LE(t.demanded_rotor_forces.maxCoeff(), f_max + 1e-9);
  EXPECT_EQ(o.details["actuation"]["allocation"], "priority");
  EXPECT_EQ(o.details["actuation"]["rotor_band_n"][1].get<double>(), f_max);
  EXPECT_EQ(o.simulations_spent, 1);
}

TEST(CompareMpc, ASolveForcedOverTheSampleTimeIsFlagged) {
  SimulationConfig c = ShortDefault(1.0);
  c.scenario.sample_time_s = 1e-5;  // 10 us
  c.scenario.duration_s = 2e-4;
  c.scenario.approach_s = 2e-4;
  // Linearised every sample, no solve fits 10 us (the linearisation alone
  // takes tenths of a millisecond), and every QP is capped on top.
  c.mpc.options.relinearise_rad = 0.0;
  c.mpc.options.max_solve_s = 1e-12;
  const MethodOutcome o = RunMpcMethod({c, "", 1, 1, false, std::nullopt});
  const nlohmann::json& rt = o.details["real_time"];
  ASSERT_GT(rt["solves"].get<int>(), 0);
  EXPECT_EQ(rt["solves_over_sample_time"], rt["solves"]);
  EXPECT_EQ(rt["real_time"], false);
  EXPECT_GT(rt["capped_solves"].get<int>(), 0);
  ASSERT_TRUE(o.mpc_solve_ms.has_value());
  EXPECT_EQ(o.mpc_solve_ms->over_sample_time, o.mpc_solve_ms->solves);
  // At the configured 20 ms the same machine keeps real time on this hover.
  const MethodOutcome normal = RunMpcMethod({ShortDefault(0.4), "", 1, 1, false, std::nullopt});
  EXPECT_EQ(normal.details["real_time"]["capped_solves"], 0);
}

TEST(CompareMpc, TuningStaysWithinTheBudgetCountedAtTheProblem) {
  SimulationConfig c = ShortDefault(1.0);
  c.mpc.tune = true;
  const int budget = 13;  // 4 x (2 generations + 1) = 12 evaluations, and the flight
  const MethodOutcome o = RunMpcMethod({c, "", budget, 2, false, std::nullopt});
  EXPECT_LE(o.simulations_spent, budget);
  EXPECT_EQ(o.simulations_spent, o.details["simulations"]["total"].get<std::int64_t>());
  EXPECT_EQ(o.details["simulations"]["tuner"].get<std::int64_t>(),
            o.details["tuning"]["budget_fit"]["evaluations"].get<std::int64_t>());
  EXPECT_EQ(o.details["weights_source"], "tuned (mpc.tune)");
  // Every tuned weight inside its box of +-2 decades.
  const tuning::MpcWeights configured;
  const Eigen::VectorXd w0 = tuning::MpcWeightsVector(configured);
  for (size_t i = 0; i < tuning::MpcWeightNames().size(); ++i) {
    const double w = o.details["weights"][tuning::MpcWeightNames()[i]].get<double>();
    EXPECT_GE(w, w0[static_cast<Eigen::Index>(i)] * 0.01 * (1 - 1e-12)) << tuning::MpcWeightNames()[i];
    EXPECT_LE(w, w0[static_cast<Eigen::Index>(i)] * 100 * (1 + 1e-12)) << tuning::MpcWeightNames()[i];
  }
}

TEST(CompareMpc, TunedWeightsDoNotDependOnTheThreadCount) {
  SimulationConfig c = ShortDefault(0.6);
  c.mpc.tune = true;
  const MethodOutcome one = RunMpcMethod({c, "", 13, 1, false, std::nullopt});
  const MethodOutcome two = RunMpcMethod({c, "", 13, 2, false, std::nullopt});
  EXPECT_EQ(one.details["weights"], two.details["weights"]);
  EXPECT_EQ(one.details["goals"], two.details["goals"]);
}

TEST(CompareMpc, ATunedMpcIsASeededMethodAndEachSeedTunesAfresh) {
  SimulationConfig c = ShortDefault(0.6);
  EXPECT_FALSE(IsSeededMethod("mpc", c));  // manual weights: one flight, nothing drawn
  c.mpc.tune = true;
  EXPECT_TRUE(IsSeededMethod("mpc", c));
  CompareContext first{c, "", 13, 2, false, std::nullopt}, again{c, "", 13, 1, false, std::nullopt},
      second{c, "", 13, 2, false, std::nullopt};
  first.seed = 7, again.seed = 7, second.seed = 8;
  const MethodOutcome a = RunMpcMethod(first), b = RunMpcMethod(again), other = RunMpcMethod(second);
  EXPECT_EQ(a.details["weights"], b.details["weights"]);  // the seed decides, not the threads
  EXPECT_NE(a.details["weights"], other.details["weights"]);
}

TEST(CompareMpc, ABudgetBelowTheTunedMinimumIsRefusedNamingIt) {
  SimulationConfig c = ShortDefault(0.4);
  c.mpc.tune = true;
  EXPECT_EQ(MpcMinimumBudget(c).simulations, 5);
  try {
    RunMpcMethod({c, "", 4, 1, false, std::nullopt});
    FAIL() << "a budget of 4 cannot tune";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("--budget: mpc (mpc.tune: true) needs at least 5 simulations"),
              std::string::npos)
        << e.what();
  }
  c.mpc.tune = false;
  EXPECT_EQ(MpcMinimumBudget(c).simulations, 1);
}

}  // namespace
}  // namespace sera::toolbox
