// Study files: grid and list expansion, case ids, resolved configurations,
// and bad files refused with the key named.
#include "sera/toolbox/study/study_file.h"

#include <filesystem>
#include <fstream>
#include <stdexcept>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "tests/common/cli_run.h"

namespace sera::toolbox {
namespace {

using ::testing::HasSubstr;

Study Parse(const std::string& text) { return ParseStudy(text, ".", "test.yaml"); }

std::string StudyErrorOf(const std::string& text) {
  try {
    Parse(text);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "(no error)";
}

const char* kGrid = R"(
name: arms
grid:
  link_length_m: [0.05, 0.1, 0.15]
  payload_kg: [0, 0.2]
methods:
  - nsga2: {population: 8, generations: 2}
  - nlopt: {epsilons: 2, start_spread: 0}
  - ipopt: {epsilons: 1, budget: 40}
  - mpc
seeds: [1, 2]
)";

TEST(StudyFile, GridExpandsSettingsTimesMethodsTimesSeeds) {
  const Study s = Parse(kGrid);
  EXPECT_EQ(s.name, "arms");
  ASSERT_EQ(s.groups.size(), 6u);
  ASSERT_EQ(s.varied_keys, (std::vector<std::string>{"link_length_m", "payload_kg"}));
  // Per group: nsga2 x 2 seeds, nlopt once (no spread: deterministic),
  // ipopt x 2 seeds (default spread), mpc once.
  ASSERT_EQ(s.cases.size(), 6u * (2 + 1 + 2 + 1));
  EXPECT_EQ(s.groups[0].id, "link_length_m=0.05__payload_kg=0");
  EXPECT_EQ(s.groups[1].id, "link_length_m=0.05__payload_kg=0.2");
  EXPECT_EQ(s.groups[5].id, "link_length_m=0.15__payload_kg=0.2");
  EXPECT_EQ(s.cases[0].id, "link_length_m=0.05__payload_kg=0__nsga2__seed=1");
  EXPECT_EQ(s.cases[1].id, "link_length_m=0.05__payload_kg=0__nsga2__seed=2");
  EXPECT_EQ(s.cases[2].id, "link_length_m=0.05__payload_kg=0__nlopt");
  EXPECT_EQ(s.cases[3].id, "link_length_m=0.05__payload_kg=0__ipopt__seed=1");
  EXPECT_EQ(s.cases[5].id, "link_length_m=0.05__payload_kg=0__mpc");
  EXPECT_EQ(s.cases[0].seed, 1u);
  EXPECT_EQ(s.cases[2].seed, 0u);
  EXPECT_EQ(s.cases[1].config.tuning.nsga2.seed, 2u);
  EXPECT_EQ(s.cases[0].config.tuning.nsga2.population_size, 8);
  EXPECT_EQ(s.cases[0].config.tuning.nsga2.generations, 2);
  // Budgets: NSGA-II 8 x 3, nlopt equal to it, ipopt its own, MPC one flight.
  EXPECT_EQ(s.method_budgets, (std::vector<std::int64_t>{24, 24, 40, 1}));
  EXPECT_EQ(s.cases[2].spec["simulation_budget"], 24);
}

TEST(StudyFile, ArmKeysActLikeTheTuneOptions) {
  const Study s = Parse(kGrid);
  const StudyCase& c = s.cases[s.cases.size() - 1];  // 0.15 m, 0.2 kg, mpc
  for (const auto& link : c.config.plant.links) EXPECT_DOUBLE_EQ(link.length_m, 0.15);
  for (const auto& link : c.config.nominal_model.links) EXPECT_DOUBLE_EQ(link.length_m, 0.15);
  // The payload is unknown to the controller: plant only.
  EXPECT_DOUBLE_EQ(c.config.plant.payload_kg, 0.2);
  EXPECT_DOUBLE_EQ(c.config.nominal_model.payload_kg, 0.0);
  EXPECT_EQ(c.spec["arm_overrides"]["link_length_m"], 0.15);
}

TEST(StudyFile, DottedConfigKeysAndListForm) {
  const Study s = Parse(R"(
overrides: {scenario.duration_s: 6}
cases:
  - {scenario.duration_s: 4, tuning.objectives: "g1,g2"}
  - {tuning.objectives: "g1,g2,overshoot1"}
methods: [nsga2]
)");
  ASSERT_EQ(s.groups.size(), 2u);
  EXPECT_EQ(s.name, "test");
  EXPECT_EQ(s.groups[0].id, "scenario.duration_s=4__tuning.objectives=g1-g2");
  // A key missing from a list entry keeps the base (the override here).
  EXPECT_EQ(s.groups[1].id, "tuning.objectives=g1-g2-overshoot1");
  EXPECT_DOUBLE_EQ(s.cases[0].config.scenario.duration_s, 4.0);
  EXPECT_DOUBLE_EQ(s.cases[1].config.scenario.duration_s, 6.0);
  EXPECT_EQ(s.cases[1].config.tuning.objectives, "g1,g2,overshoot1");
  EXPECT_EQ(s.cases[0].id, "scenario.duration_s=4__tuning.objectives=g1-g2__nsga2__seed=1");
}

TEST(StudyFile, NoGridIsOneBaseGroup) {
  const Study s = Parse("methods: [mpc]\n");
  ASSERT_EQ(s.cases.size(), 1u);
  EXPECT_EQ(s.cases[0].id, "base__mpc");
}

TEST(StudyFile, ChangedSettingsChangeTheSpec) {
  const Study a = Parse(kGrid);
  std::string text = kGrid;
  text.replace(text.find("generations: 2"), 14, "generations: 3");
  const Study b = Parse(text);
  EXPECT_NE(a.cases[0].spec, b.cases[0].spec);
  EXPECT_EQ(a.cases[3].spec, b.cases[3].spec);  // ipopt has its own budget: unchanged
}

TEST(StudyFile, NsgaWarmStartReachesTheCaseAndItsFingerprint) {
  const char* warm = "methods:\n  - nsga2: {population: 8, generations: 2, initial_population: 'set4,set3'}\n";
  const char* cold = "methods:\n  - nsga2: {population: 8, generations: 2}\n";
  const Study a = Parse(warm), b = Parse(cold);
  ASSERT_EQ(a.cases.size(), 1u);
  EXPECT_EQ(a.cases[0].config.tuning.initial_population, "set4,set3");
  EXPECT_EQ(b.cases[0].config.tuning.initial_population, "config");  // the default
  // A warm start changes the case: resuming it against a cold one must refuse.
  EXPECT_NE(a.cases[0].spec, b.cases[0].spec);
  EXPECT_EQ(a.cases[0].id, b.cases[0].id);
}

TEST(StudyFile, BadWarmStartsFailTheFileBeforeAnyCase) {
  EXPECT_THAT(StudyErrorOf("methods: [{nsga2: {initial_population: set9}}]\n"),
              HasSubstr("methods[0].nsga2.initial_population"));
  EXPECT_THAT(StudyErrorOf("methods: [{nsga2: {initial_population: ''}}]\n"),
              HasSubstr("methods[0].nsga2.initial_population"));
  EXPECT_THAT(StudyErrorOf("methods: [{nsga2: {population: 4, initial_population: 'set1,set2,set3,set4,set5'}}]\n"),
              HasSubstr("more than the population of 4"));
  EXPECT_THAT(StudyErrorOf("methods: [{nlopt: {initial_population: set4, budget: 50}}]\n"), HasSubstr("initial_population"));
}

TEST(StudyFile, BadFilesNameTheKey) {
  EXPECT_THAT(StudyErrorOf("methods: [nsga2]\ngird: {}\n"), HasSubstr("gird"));
  EXPECT_THAT(StudyErrorOf("grid: {payload_kg: 0.2}\nmethods: [nsga2]\n"), HasSubstr("grid.payload_kg"));
  EXPECT_THAT(StudyErrorOf("grid: {link_length_m: [-0.1]}\nmethods: [nsga2]\n"), HasSubstr("link_length_m"));
  EXPECT_THAT(StudyErrorOf("grid: {plant.foo: [1]}\nmethods: [nsga2]\n"), HasSubstr("foo"));
  EXPECT_THAT(StudyErrorOf("grid: {scenario.duration_s: [-1]}\nmethods: [nsga2]\n"), HasSubstr("duration_s"));
  EXPECT_THAT(StudyErrorOf("methods: [pso]\n"), HasSubstr("methods[0]"));
  EXPECT_THAT(StudyErrorOf("seeds: [1]\n"), HasSubstr("methods"));
  EXPECT_THAT(StudyErrorOf("methods: [nsga2]\nseeds: [1, 1]\n"), HasSubstr("seeds[1]"));
  EXPECT_THAT(StudyErrorOf("methods: [nsga2]\nseeds: [0]\n"), HasSubstr("seeds[0]"));
  EXPECT_THAT(StudyErrorOf("methods: [nlopt]\n"), HasSubstr("methods[0].nlopt.budget"));
  EXPECT_THAT(StudyErrorOf("methods: [{nlopt: {budget: 5, epsilons: 3}}]\n"), HasSubstr("budget"));
  EXPECT_THAT(StudyErrorOf("methods: [{nsga2: {population: 2}}]\n"), HasSubstr("methods[0].nsga2.population"));
  EXPECT_THAT(StudyErrorOf("methods: [{nsga2: {popsize: 20}}]\n"), HasSubstr("popsize"));
  EXPECT_THAT(StudyErrorOf("methods: [nsga2, nsga2]\n"), HasSubstr("label"));
  EXPECT_THAT(StudyErrorOf("methods: [{nlopt: {start_spread: -1, budget: 50}}]\n"), HasSubstr("start_spread"));
  EXPECT_THAT(StudyErrorOf("grid: {tuning.seed: [1, 2]}\nmethods: [nsga2]\n"), HasSubstr("seeds:"));
  EXPECT_THAT(StudyErrorOf("grid: {tuning.objectives: ['g1,g2,overshoot1']}\nmethods: [nsga2, nlopt]\n"),
              HasSubstr("epsilon sweep"));
  EXPECT_THAT(StudyErrorOf("name: 'a b'\nmethods: [nsga2]\n"), HasSubstr("name"));
  EXPECT_THAT(StudyErrorOf("grid: {payload_kg: ['0.1', '0_1']}\nmethods: [mpc]\n"), HasSubstr("payload_kg"));
  EXPECT_THAT(StudyErrorOf("grid: {tuning.objectives: ['g1,g2', 'g1;g2']}\nmethods: [mpc]\n"), HasSubstr("tuning.objectives"));
  EXPECT_THAT(StudyErrorOf("methods: [nsga2]\nconfig: no_such_file.yaml\n"), HasSubstr("config"));
  EXPECT_THAT(StudyErrorOf("methods: [nsga2\n"), HasSubstr("YAML"));
}

TEST(StudyCli, BadStudyFileExitsTwoBeforeAnyCaseRuns) {
  const auto dir = std::filesystem::temp_directory_path() / "sera_study_bad_cli";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  // The last group is bad: nothing may run, not even the good first groups.
  std::ofstream(dir / "bad.yaml") << "grid: {link_length_m: [0.1, 0.2, 0]}\nmethods: [mpc]\n";
  const auto run = testing::Sera("study " + (dir / "bad.yaml").string() + " --out " + (dir / "out").string());
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_THAT(run.output, HasSubstr("link_length_m"));
  EXPECT_FALSE(std::filesystem::exists(dir / "out"));
  const auto missing = testing::Sera("study " + (dir / "none.yaml").string());
  EXPECT_EQ(missing.exit_code, 2) << missing.output;
  const auto threads = testing::Sera("study " + (dir / "bad.yaml").string() + " --threads -3");
  EXPECT_EQ(threads.exit_code, 2) << threads.output;
  EXPECT_THAT(threads.output, HasSubstr("--threads"));
}

}  // namespace
}  // namespace sera::toolbox

namespace sera::toolbox {
namespace {

TEST(StudyFile, ExampleArmLengthsParses) {
  // The committed example: 3 lengths x 2 payloads, NSGA-II and the NLopt
  // sweep at 3 seeds each, MPC once per group, sweeps on NSGA-II's budget.
  const Study s = LoadStudy(std::string(SERA_SOURCE_DIR) + "/examples/studies/arm_lengths.yaml");
  EXPECT_EQ(s.groups.size(), 6u);
  EXPECT_EQ(s.cases.size(), 6u * (3 + 3 + 1));
  ASSERT_EQ(s.method_budgets.size(), 3u);
  EXPECT_EQ(s.method_budgets[0], s.method_budgets[1]);
}

}  // namespace
}  // namespace sera::toolbox
