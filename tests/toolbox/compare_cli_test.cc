// `sera compare` end to end on a short scenario: every method, outputs,
// errors; and its budget: NSGA-II's size fitted to it, simulations counted at
// the problem, every method within it, a budget below a method's minimum
// refused naming it.
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "sera/solvers/nlopt_solver.h"
#include "sera/solvers/nsga2.h"
#include "sera/toolbox/jobs/compare_budget.h"
#include "sera/toolbox/io/csv_table.h"
#include "tests/common/cli_run.h"
#include "tests/common/test_files.h"
#include <nlohmann/json.hpp>

namespace {

using sera::testing::CliRun;
using sera::testing::Sera;

// The seed's case, where set 1 diverges, tuned on the seed's G1 and G2
// (no hard goals: a 6 s flight cannot meet the default ones, which ask for
// settling within 10 s).
std::string ShortConfig() {
  const std::string path = ::testing::TempDir() + "/compare_short.yaml";
  std::ofstream(path) << sera::testing::SeedCaseYaml("  duration_s: 6\n",
                                                     "tuning:\n  population: 8\n  generations: 2\n  objectives: g1,g2\n");
  return path;
}

// The same flight under the default goals (tracking and smoothness, the
// hard goals, which it misses) and with seed 0, where the gradient tuners
// start from set 4 itself.
std::string ShortConfigWithHardGoals(const std::string& more = "") {
  const std::string path = ::testing::TempDir() + "/compare_short_goals.yaml";
  std::ofstream(path) << sera::testing::SeedCaseYaml("  duration_s: 6\n",
                                                     "tuning:\n  population: 8\n  generations: 2\n" + more);
  return path;
}

// A sample time of 10 us leaves no solve of the MPC (about a millisecond
// each) in real time: every solve is counted over it, and the run says so.
TEST(SeraCompare, AnMpcSolveOverTheSampleTimeIsFlagged) {
  const std::string config = ::testing::TempDir() + "/compare_fast_sampling.yaml";
  const std::string out = ::testing::TempDir() + "/compare_fast_sampling";
  std::filesystem::remove_all(out);
  std::ofstream(config) << "scenario:\n  duration_s: 0.002\n  sample_time_s: 0.00001\n";
  const CliRun run = Sera("compare --config " + config + " --methods mpc --quiet --out " + out);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("OVER T_s"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("solves took longer than the 0.01 ms sample time"), std::string::npos) << run.output;
  const auto real_time = nlohmann::json::parse(std::ifstream(out + "/compare.json"))["methods"]["mpc"]["real_time"];
  EXPECT_EQ(real_time["real_time"], false);
  EXPECT_GT(real_time["solves"].get<int>(), 0);
  EXPECT_EQ(real_time["solves_over_sample_time"], real_time["solves"]);
  EXPECT_NE(sera::testing::ReadText(out + "/compare.csv").find(",mpc_solves_over_sample_time"), std::string::npos);
}

// The default goals' poles goal is a PID's: not scored for the MPC, and the
// table says so beside its "met"; a manual set's is scored.
TEST(SeraCompare, TheMpcsLoopGoalsAreNotScoredAndSaySo) {
  const std::string config = ::testing::TempDir() + "/compare_mpc_loop_goals.yaml";
  const std::string out = ::testing::TempDir() + "/compare_mpc_loop_goals";
  std::filesystem::remove_all(out);
  std::ofstream(config) << "scenario:\n  duration_s: 4\n";
  const CliRun run = Sera("compare --config " + config + " --methods set4,mpc --quiet --out " + out);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const auto runs = nlohmann::json::parse(std::ifstream(out + "/compare.json"))["runs"];
  ASSERT_EQ(runs.size(), 2u);
  EXPECT_EQ(runs[0]["method"], "set4");
  EXPECT_TRUE(runs[0]["unscored_goals"].empty()) << runs[0].dump();
  EXPECT_EQ(runs[1]["method"], "mpc");
  EXPECT_EQ(runs[1]["unscored_goals"], nlohmann::json::array({"poles"})) << runs[1].dump();
  EXPECT_NE(run.output.find("poles not scored (a goal on a PID's linearised loop)"), std::string::npos) << run.output;
}

// A missed goal is shown as missed, never as a blank: on the default
// airframe set 4's joints keep oscillating and never settle, so its
// settling times read "never" in the table and label bars.png's panels.
TEST(SeraCompare, AJointThatNeverSettlesIsShownAsNever) {
  const std::string out = ::testing::TempDir() + "/compare_never";
  std::filesystem::remove_all(out);
  const CliRun run = Sera("compare --methods set4 --quiet --out " + out);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const auto metrics = nlohmann::json::parse(std::ifstream(out + "/compare.json"))["methods"]["set4"]["metrics"];
  // A PID's poles goal is scored: set 4 is unstable as linearised.
  const auto set4 = nlohmann::json::parse(std::ifstream(out + "/compare.json"))["runs"][0];
  EXPECT_TRUE(set4["unscored_goals"].empty()) << set4.dump();
  ASSERT_EQ(metrics["status"], "completed") << metrics.dump();
  ASSERT_TRUE(metrics["settling_time_s"][0].is_null()) << metrics.dump();  // the premise
  EXPECT_NE(run.output.find("never"), std::string::npos) << run.output;
  const std::string bars = sera::testing::ReadText(out + "/bars_plot.dat");
  EXPECT_NE(bars.find("\"set4\""), std::string::npos) << bars;
  EXPECT_NE(bars.find(" never "), std::string::npos) << bars;
  EXPECT_EQ(bars.find(" n/a"), std::string::npos) << bars;  // n/a is for a flight that diverged
}

TEST(SeraCompare, EveryMethodRunsAndIsReported) {
  const std::string out = ::testing::TempDir() + "/compare_all";
  std::filesystem::remove_all(out);
  // 80: above Ipopt's minimum (5 reference flights, a 55-simulation stencil, its result's flight).
  const CliRun run = Sera("compare --config " + ShortConfig() + " --budget 80 --quiet --out " + out);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  for (const char* method : {"set1", "set4", "nsga2", "nlopt", "ipopt", "mpc"})
    EXPECT_NE(run.output.find(std::string("\n") + method), std::string::npos) << method << "\n" << run.output;
  const auto json = nlohmann::json::parse(std::ifstream(out + "/compare.json"));
  ASSERT_EQ(json["methods"].size(), 6u);
  EXPECT_EQ(json["methods"]["set1"]["metrics"]["status"], "diverged");
  EXPECT_TRUE(json["methods"]["mpc"]["solve_time_ms"]["median"].is_number());
  EXPECT_EQ(json["methods"]["mpc"]["failed_samples"], 0);
  for (const char* method : {"nsga2", "nlopt", "ipopt"})
    EXPECT_LE(json["methods"][method]["simulations_spent"].get<int>(), 80) << method;
  // Every method is scored on sera tune's goals: here G1 and G2, no hard goal.
  for (const auto& run : json["runs"]) {
    EXPECT_TRUE(run["soft_goals"].contains("g1")) << run.dump();
    EXPECT_EQ(run["meets_hard_goals"], run["flies"]) << run.dump();
  }
  std::ifstream csv(out + "/compare.csv");
  int lines = 0;
  for (std::string line; std::getline(csv, line);) ++lines;
  EXPECT_EQ(lines, 7);
  for (const char* png : {"links.png", "trajectory.png", "bars.png"})
    EXPECT_TRUE(std::filesystem::exists(out + "/" + png)) << png;
}

TEST(SeraCompare, FrontsSpendTheBudgetAndSayWhatWasSkipped) {
  const std::string out = ::testing::TempDir() + "/compare_fronts";
  std::filesystem::remove_all(out);
  const CliRun run =
      Sera("compare --config " + ShortConfig() + " --methods set4 --fronts --budget 200 --quiet --out " + out);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const auto json = nlohmann::json::parse(std::ifstream(out + "/compare.json"));
  const auto& fronts = json["fronts"];
  // NLopt's epsilon-solves take the constraint (COBYLA) and spend the budget:
  // more than the 6 re-simulations of the solves' results alone (BOBYQA
  // refused the constraint and spent nothing).
  const auto& nlopt = fronts["nlopt_epsilon_sweep"];
  EXPECT_EQ(nlopt["algorithm"], "LN_COBYLA");
  EXPECT_GT(nlopt["simulations"].get<int>(), 100) << nlopt.dump();
  EXPECT_LE(nlopt["simulations"].get<int>(), 200) << nlopt.dump();
  // Counted at the problem (reference flights, the solvers' evaluations, the
  // flights scoring each solve), the sweep's own tally of its solvers' reports agrees.
  EXPECT_EQ(nlopt["counted"]["total"], nlopt["simulations"]) << nlopt.dump();
  EXPECT_EQ(nlopt["counted"]["reference_flights"], 1) << nlopt.dump();  // the config's gains, set 4, fly
  // Starting from set 4, inside the reference box (10 x set 4): a point that flies has a positive hypervolume.
  EXPECT_GE(nlopt["points"].get<int>(), 1) << nlopt.dump();
  EXPECT_GT(nlopt["hypervolume"].get<double>(), 0.0) << nlopt.dump();
  // (200 - 1 reference flight) / 6 solves - 1 = 32 simulations per solve, below Ipopt's 2 * 27 + 1 = 55-simulation stencil.
  const auto& ipopt = fronts["ipopt_epsilon_sweep"];
  ASSERT_TRUE(ipopt.contains("skipped")) << ipopt.dump();
  EXPECT_NE(ipopt["skipped"].get<std::string>().find("2n + 1 = 55"), std::string::npos) << ipopt.dump();
  EXPECT_NE(run.output.find("warning: ipopt_epsilon_sweep skipped"), std::string::npos) << run.output;
  // NSGA-II with the table's settings fitted to the budget: population 8
  // (8 x 11 <= 199 evaluations), floor(199 / 8) - 1 = 23 generations, 8 x 24
  // evaluations and the knee's flight.
  EXPECT_EQ(fronts["nsga2"]["simulations"], 8 * 24 + 1);
  EXPECT_EQ(fronts["nsga2"]["settings"]["population_size"], 8);
  EXPECT_EQ(fronts["nsga2"]["settings"]["generations"], 23);
  EXPECT_NE(run.output.find("hypervolume"), std::string::npos) << run.output;
  EXPECT_TRUE(std::filesystem::exists(out + "/fronts.png"));
}

// With nsga2 in the table, the fronts reuse that very run.
TEST(SeraCompare, FrontsReuseTheTablesNsga2Run) {
  const std::string out = ::testing::TempDir() + "/compare_fronts_table";
  std::filesystem::remove_all(out);
  const CliRun run = Sera("compare --config " + ShortConfig() + " --methods nsga2 --fronts --budget 24 --quiet --out " + out);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const auto json = nlohmann::json::parse(std::ifstream(out + "/compare.json"));
  EXPECT_EQ(json["fronts"]["nsga2"]["source"], "the nsga2 row of the table");
  EXPECT_EQ(json["fronts"]["nsga2"]["simulations"], json["methods"]["nsga2"]["simulations_spent"]);
}

// No gain set of tuning.reference_gains flies (set 1 diverges at about
// 2.4 s): the tuners run on unit scales and the hypervolume reference falls
// back to 10 x the largest (G1, G2) over the fronts compared, not an exit.
TEST(SeraCompare, FrontsFallBackWhenNoReferenceFlies) {
  const std::string config = ::testing::TempDir() + "/compare_no_reference.yaml";
  std::ofstream(config) << sera::testing::SeedCaseYaml(
      "  duration_s: 3\n", "tuning:\n  population: 8\n  generations: 2\n  objectives: g1,g2\n  reference_gains: [set1]\n");
  const std::string out = ::testing::TempDir() + "/compare_no_reference";
  std::filesystem::remove_all(out);
  const CliRun run = Sera("compare --config " + config + " --methods nsga2 --fronts --budget 24 --quiet --out " + out);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const auto fronts = nlohmann::json::parse(std::ifstream(out + "/compare.json"))["fronts"];
  EXPECT_EQ(fronts["hypervolume_reference_rule"].get<std::string>().rfind("fallback", 0), 0u)
      << fronts["hypervolume_reference_rule"];
  // Every front point as plotted (6 significant digits).
  std::ifstream dat(out + "/fronts_plot.dat");
  double worst1 = 0.0, worst2 = 0.0;
  int points = 0;
  for (std::string line; std::getline(dat, line);) {
    std::istringstream in(line);
    double a = 0.0, b = 0.0;
    if (line.empty() || line[0] == '#' || !(in >> a >> b) || std::isnan(a)) continue;
    worst1 = std::max(worst1, a);
    worst2 = std::max(worst2, b);
    ++points;
  }
  ASSERT_GT(points, 0);
  EXPECT_NEAR(fronts["hypervolume_reference_point"][0].get<double>(), 10.0 * worst1, 1e-5 * 10.0 * worst1);
  EXPECT_NEAR(fronts["hypervolume_reference_point"][1].get<double>(), 10.0 * worst2, 1e-5 * 10.0 * worst2);
  EXPECT_GT(fronts["nsga2"]["hypervolume"].get<double>(), 0.0);
}

TEST(SeraCompare, KneeFromATuneFolderAndBadInput) {
  const std::string tune = ::testing::TempDir() + "/compare_tune_" + std::to_string(::getpid());
  std::filesystem::remove_all(tune);
  // Set 4 opens the population so that the short tune's front has a knee that
  // flies (8 random gain sets over 2 generations may have none).
  ASSERT_EQ(Sera("tune --config " + ShortConfig() + " --initial-population set4 --quiet --out " + tune).exit_code, 0);
  const std::string out = ::testing::TempDir() + "/compare_knee";
  std::filesystem::remove_all(out);  // a run of an earlier suite would be refused
  const CliRun run = Sera("compare --config " + ShortConfig() + " --front " + tune + " --methods nsga2 --quiet --out " + out);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const auto json = nlohmann::json::parse(std::ifstream(out + "/compare.json"));
  const auto summary = nlohmann::json::parse(std::ifstream(tune + "/summary.json"));
  EXPECT_EQ(json["methods"]["nsga2"]["gains"], summary["knee"]["gains"]);
  EXPECT_DOUBLE_EQ(json["methods"]["nsga2"]["metrics"]["g1"].get<double>(),
                   summary["knee"]["metrics"]["g1"].get<double>());
  // The tune's evaluations (8 x 3) were spent by that run; the knee's flight here.
  EXPECT_EQ(summary["evaluations"], 8 * 3);
  EXPECT_EQ(json["methods"]["nsga2"]["simulations_spent"], 8 * 3 + 1);
  EXPECT_EQ(run.output.find("above --budget"), std::string::npos) << run.output;
  std::filesystem::remove_all(out + "_over");
  const CliRun over = Sera("compare --config " + ShortConfig() + " --front " + tune +
                           " --methods nsga2 --budget 10 --out " + out + "_over");
  EXPECT_EQ(over.exit_code, 0) << over.output;
  EXPECT_NE(over.output.find("warning: nsga2 spent 25 simulations, above --budget 10"), std::string::npos)
      << over.output;
  // A tune folder whose front has no flying row has "knee": null: said so,
  // not reported as a missing gain.
  const std::string no_knee = ::testing::TempDir() + "/compare_tune_no_knee_" + std::to_string(::getpid());
  std::filesystem::remove_all(no_knee);
  std::filesystem::copy(tune, no_knee, std::filesystem::copy_options::recursive);
  auto nulled = summary;
  nulled["knee"] = nullptr;
  std::ofstream(no_knee + "/summary.json") << nulled.dump();
  const CliRun null_knee = Sera("compare --config " + ShortConfig() + " --front " + no_knee +
                                " --methods nsga2 --quiet --out " + out + "_null");
  EXPECT_EQ(null_knee.exit_code, 2) << null_knee.output;
  EXPECT_NE(null_knee.output.find("has no knee (its \"knee\" is null"), std::string::npos) << null_knee.output;
  EXPECT_EQ(null_knee.output.find("kp_x"), std::string::npos) << null_knee.output;
  CliRun bad = Sera("compare --methods set4,lqr");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.output.find("lqr"), std::string::npos);
  bad = Sera("compare --front /nonexistent --methods nsga2");
  EXPECT_EQ(bad.exit_code, 2);
  bad = Sera("compare --budget 3");
  EXPECT_EQ(bad.exit_code, 2);
  bad = Sera("compare --methods set4 --seeds 0");
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_NE(bad.output.find("--seeds: expected 1..100 runs of every seeded method"), std::string::npos) << bad.output;
  bad = Sera("compare --methods set4 --seeds 101");
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  for (const char* list : {"set1,,set4", "set1,", ",set4"}) {
    bad = Sera(std::string("compare --methods ") + list);
    EXPECT_EQ(bad.exit_code, 2) << list;
    EXPECT_NE(bad.output.find("--methods: an empty entry"), std::string::npos) << bad.output;
  }
}

using sera::toolbox::CountedProblem;
using sera::toolbox::FitNsga2ToBudget;
using sera::toolbox::Nsga2BudgetFit;

// Two objectives on [0, 1]^3 that count their own evaluations, so that the
// wrapper's count is checked against one it does not make.
class SelfCountingProblem final : public sera::solvers::Problem {
 public:
  explicit SelfCountingProblem(int objectives) : objectives_(objectives) {}
  int NumObjectives() const override { return objectives_; }
  Eigen::VectorXd LowerBounds() const override { return Eigen::VectorXd::Zero(3); }
  Eigen::VectorXd UpperBounds() const override { return Eigen::VectorXd::Ones(3); }
  bool Evaluate(sera::solvers::ConstVectorRef x, sera::solvers::VectorRef f, sera::solvers::VectorRef) const override {
    ++evaluations_;
    f[0] = x.squaredNorm();
    if (objectives_ > 1) f[1] = (x.array() - 1.0).square().sum();
    return true;
  }
  std::int64_t evaluations() const { return evaluations_.load(); }

 private:
  int objectives_;
  mutable std::atomic<std::int64_t> evaluations_{0};
};

sera::solvers::Nsga2Options TableFivePointTwo() {
  sera::solvers::Nsga2Options options;  // population 60, 50 generations
  options.population_size = 60;
  options.generations = 50;
  return options;
}

TEST(CountedProblem, CountsEveryEvaluationNsga2AsksForTimesThePlants) {
  const SelfCountingProblem inner(2);
  const CountedProblem counted(inner, 3);  // three plant cases per evaluation
  sera::solvers::Nsga2Options options;
  options.population_size = 8;
  options.generations = 3;
  const sera::solvers::Summary summary = sera::solvers::Nsga2(options).Solve(counted);
  EXPECT_EQ(inner.evaluations(), 8 * 4);  // N (generations + 1)
  EXPECT_EQ(counted.simulations(), 3 * inner.evaluations());
  EXPECT_EQ(summary.evaluations, inner.evaluations());
}

TEST(CountedProblem, CountsSingleEvaluationsOfALocalTuner) {
  const SelfCountingProblem inner(1);
  const CountedProblem counted(inner, 1);
  sera::solvers::NloptOptions options;
  options.algorithm = "LN_BOBYQA";
  options.initial_point = Eigen::VectorXd::Constant(3, 0.7);
  options.max_evaluations = 25;
  sera::solvers::NloptSolver(options).Solve(counted);
  EXPECT_GT(inner.evaluations(), 0);
  EXPECT_LE(inner.evaluations(), 25);
  EXPECT_EQ(counted.simulations(), inner.evaluations());
}

TEST(CountedProblem, RefusesLessThanOneSimulationPerEvaluation) {
  const SelfCountingProblem inner(1);
  EXPECT_THROW(CountedProblem(inner, 0), std::invalid_argument);
}

// Worked by hand from the rule: the configured 60 while it gets 10
// generations out of budget - 1 evaluations, else floor((budget - 1) / 11),
// at least 4; then generations = floor((budget - 1) / population) - 1.
TEST(CompareBudget, Nsga2SizeIsFittedToTheBudget) {
  struct Case {
    int budget, population, generations;
  };
  for (const Case c : {Case{600, 54, 10}, Case{200, 18, 10}, Case{3060, 60, 49}, Case{44, 4, 9}, Case{5, 4, 0},
                       Case{100000, 60, 1665}}) {
    const Nsga2BudgetFit fit = FitNsga2ToBudget(c.budget, TableFivePointTwo());
    EXPECT_EQ(fit.population, c.population) << c.budget;
    EXPECT_EQ(fit.generations, c.generations) << c.budget;
    EXPECT_LE(fit.simulations(), c.budget);
  }
  const Nsga2BudgetFit fit = FitNsga2ToBudget(600, TableFivePointTwo());
  EXPECT_EQ(fit.evaluations(), 594);
  EXPECT_EQ(fit.simulations(), 595);  // + the knee's flight
  EXPECT_EQ(fit.configured_population, 60);
  EXPECT_EQ(fit.configured_generations, 50);
}

TEST(CompareBudget, Nsga2FitNeverExceedsTheBudgetAndLeavesLessThanAGeneration) {
  for (int budget = 5; budget <= 4000; ++budget) {
    const Nsga2BudgetFit fit = FitNsga2ToBudget(budget, TableFivePointTwo());
    ASSERT_LE(fit.simulations(), budget) << budget;
    ASSERT_GE(fit.population, 4) << budget;
    ASSERT_LE(fit.population, 60) << budget;
    ASSERT_TRUE(fit.generations >= 10 || fit.population == 4) << budget;
    // One more generation would not fit: the budget is used.
    ASSERT_GT(fit.simulations() + fit.population, budget) << budget;
  }
}

TEST(CompareBudget, BelowNsga2sMinimumIsRefusedNamingIt) {
  try {
    FitNsga2ToBudget(4, TableFivePointTwo());
    FAIL() << "a budget of 4 was accepted";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("--budget: nsga2 needs at least 5 simulations"), std::string::npos) << what;
    EXPECT_NE(what.find("population of 4 x 0 generations"), std::string::npos) << what;
  }
  // A warm start of 6 individuals needs a population of 6.
  sera::solvers::Nsga2Options warm = TableFivePointTwo();
  warm.initial_population = Eigen::MatrixXd::Zero(27, 6);
  EXPECT_EQ(FitNsga2ToBudget(7, warm).population, 6);
  EXPECT_THROW(FitNsga2ToBudget(6, warm), std::invalid_argument);
}

// Flights FromReferences makes before the scales are set: the default
// tuning.reference_gains in order, up to the one that flew.
int ExpectedReferenceFlights(const std::string& source) {
  const std::string order[] = {"config", "set4", "set3", "set2", "set1"};
  for (int k = 0; k < 5; ++k)
    if (order[k] == source) return k + 1;
  return 5;  // the unit-scale fallback flew them all
}

TEST(SeraCompare, EveryMethodStaysWithinItsBudget) {
  const std::string out = ::testing::TempDir() + "/compare_budget_all";
  std::filesystem::remove_all(out);
  const CliRun run = Sera("compare --config " + ShortConfig() + " --budget 80 --quiet --out " + out);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const auto json = nlohmann::json::parse(std::ifstream(out + "/compare.json"));
  ASSERT_EQ(json["methods"].size(), 6u);
  for (const auto& [name, method] : json["methods"].items())
    EXPECT_LE(method["simulations_spent"].get<int>(), 80) << name;
  // A manual set and the MPC fly once.
  for (const char* name : {"set1", "set4", "mpc"}) EXPECT_EQ(json["methods"][name]["simulations_spent"], 1) << name;
  // NSGA-II: 79 evaluations left after the knee's flight, 8 x 11 = 88 > 79,
  // so floor(79 / 11) = 7 individuals and floor(79 / 7) - 1 = 10 generations.
  const auto& nsga2 = json["methods"]["nsga2"];
  EXPECT_EQ(nsga2["budget_fit"]["population"], 7);
  EXPECT_EQ(nsga2["budget_fit"]["generations"], 10);
  EXPECT_EQ(nsga2["settings"]["population_size"], 7);
  EXPECT_EQ(nsga2["settings"]["generations"], 10);
  EXPECT_EQ(nsga2["simulations"]["tuner"], 7 * 11);
  EXPECT_EQ(nsga2["solver_evaluations"], 7 * 11);  // the solver's own report agrees with the count
  EXPECT_EQ(nsga2["simulations_spent"], 7 * 11 + 1);
  EXPECT_NE(run.output.find("nsga2: population 7 x (10 generations + the initial one) = 77 evaluations + 1 flight of the knee = 78 of "
                            "--budget 80"),
            std::string::npos)
      << run.output;
  EXPECT_NE(run.output.find("sims_spent"), std::string::npos) << run.output;
  // The gradient tuners: the reference flights, the evaluations counted at the
  // problem (equal to the solver's own count) and the result's flight.
  for (const char* name : {"nlopt", "ipopt"}) {
    const auto& tuner = json["methods"][name];
    const int references = ExpectedReferenceFlights(tuner["scales"]["source"].get<std::string>());
    EXPECT_EQ(tuner["simulations"]["reference_flights"], references) << name;
    EXPECT_EQ(tuner["simulations"]["tuner"], tuner["solver"]["evaluations"]) << name;
    EXPECT_EQ(tuner["simulations_spent"].get<int>(), references + tuner["solver"]["evaluations"].get<int>() + 1) << name;
    EXPECT_LE(tuner["solver"]["evaluations"].get<int>(), 80 - references - 1) << name;
  }
  // BOBYQA asks for a point at a time and stops at its limit: it spends the budget whole.
  EXPECT_EQ(json["methods"]["nlopt"]["simulations_spent"], 80);
  std::ifstream csv(out + "/compare.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_NE(header.find(",simulations_spent,"), std::string::npos) << header;
}

TEST(SeraCompare, ABudgetBelowAMethodsMinimumExits2NamingTheMinimum) {
  const std::string out = ::testing::TempDir() + "/compare_budget_small";
  std::filesystem::remove_all(out);
  struct Case {
    const char *methods, *budget, *expected;
  };
  for (const Case c : {Case{"nsga2", "4", "--budget: nsga2 needs at least 5 simulations"},
                       // 5 reference gain sets, 2 x 27 + 1 = 55 evaluations, 1 flight.
                       Case{"ipopt", "60", "--budget: ipopt needs at least 61 simulations"},
                       Case{"set4,nlopt", "6", "--budget: nlopt needs at least 7 simulations"},
                       // 5 reference gain sets and 2 (4 + 2) = 12 sweep simulations.
                       Case{"set4 --fronts", "16", "--budget: --fronts needs at least 17 simulations"}}) {
    const CliRun run = Sera("compare --config " + ShortConfig() + " --methods " + c.methods + " --budget " + c.budget +
                            " --quiet --out " + out);
    EXPECT_EQ(run.exit_code, 2) << c.methods << "\n" << run.output;
    EXPECT_NE(run.output.find(c.expected), std::string::npos) << run.output;
    EXPECT_FALSE(std::filesystem::exists(out)) << "refused before its folder was made";
  }
  const CliRun enough = Sera("compare --config " + ShortConfig() + " --methods set4 --budget 1 --quiet --out " + out);
  EXPECT_EQ(enough.exit_code, 0) << enough.output;
  const CliRun zero = Sera("compare --methods set4 --budget 0");
  EXPECT_EQ(zero.exit_code, 2) << zero.output;
  EXPECT_NE(zero.output.find("--budget: expected 1..1000000 simulations, got 0"), std::string::npos) << zero.output;
}

// compare's NSGA-II is sera tune's: the same problem, warm start and
// options through the one runner give the same final front, cell for cell.
// 8 x (10 generations + 1) + the knee's flight = 89 simulations: the budget
// keeps the configured population and 10 generations.
TEST(SeraCompare, Nsga2FrontIsSeraTunesFront) {
  const std::string config = ::testing::TempDir() + "/compare_same_front.yaml";
  std::ofstream(config) << sera::testing::SeedCaseYaml("  duration_s: 6\n", "tuning:\n  population: 8\n  generations: 10\n");
  const std::string tune = ::testing::TempDir() + "/compare_same_front_tune_" + std::to_string(::getpid());
  const std::string out = ::testing::TempDir() + "/compare_same_front_" + std::to_string(::getpid());
  std::filesystem::remove_all(tune);
  std::filesystem::remove_all(out);
  const CliRun tuned = Sera("tune --config " + config + " --threads 2 --quiet --out " + tune);
  ASSERT_EQ(tuned.exit_code, 0) << tuned.output;
  const CliRun run = Sera("compare --config " + config + " --methods nsga2 --budget 89 --threads 1 --quiet --out " + out);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const auto json = nlohmann::json::parse(std::ifstream(out + "/compare.json"));
  ASSERT_EQ(json["methods"]["nsga2"]["budget_fit"]["population"], 8);
  ASSERT_EQ(json["methods"]["nsga2"]["budget_fit"]["generations"], 10);
  const sera::toolbox::CsvData mine = sera::toolbox::ParseCsv(sera::testing::ReadText(out + "/nsga2_front_seed1.csv"), "mine");
  const sera::toolbox::CsvData theirs = sera::toolbox::ParseCsv(sera::testing::ReadText(tune + "/pareto.csv"), "theirs");
  ASSERT_EQ(mine.rows.size(), theirs.rows.size());
  ASSERT_GT(mine.rows.size(), 0u);
  for (std::size_t c = 0; c < mine.header.size(); ++c) {
    const auto at = std::find(theirs.header.begin(), theirs.header.end(), mine.header[c]);
    ASSERT_NE(at, theirs.header.end()) << mine.header[c];
    const std::size_t t = static_cast<std::size_t>(at - theirs.header.begin());
    for (std::size_t r = 0; r < mine.rows.size(); ++r)
      EXPECT_EQ(mine.rows[r][c], theirs.rows[r][t]) << mine.header[c] << " row " << r;
  }
  EXPECT_EQ(mine.header.back(), "constraint_violation");
  // The knee the table flies is the tune's knee.
  const auto summary = nlohmann::json::parse(std::ifstream(tune + "/summary.json"));
  EXPECT_EQ(json["methods"]["nsga2"]["gains"], summary["knee"]["gains"]);
  EXPECT_EQ(json["methods"]["nsga2"]["warm_start"], "config");
}

// --seeds 2: each seeded method twice (seeds tuning.seed + 0, + 1), a
// manual set once; every run scored on sera tune's goals, with the hard
// goal it misses and by how much; the same for one thread and for two.
TEST(SeraCompare, SeedsRunEverySeededMethodAndGiveAVerdict) {
  const std::string config = ShortConfigWithHardGoals("  seed: 0\n");
  auto run_with = [&](int threads) {
    const std::string out = ::testing::TempDir() + "/compare_seeds_" + std::to_string(threads) + "_" + std::to_string(::getpid());
    std::filesystem::remove_all(out);
    const CliRun run = Sera("compare --config " + config + " --methods set4,nsga2,nlopt --seeds 2 --budget 60 --threads " +
                            std::to_string(threads) + " --out " + out);
    EXPECT_EQ(run.exit_code, 0) << run.output;
    return std::pair{run, nlohmann::json::parse(std::ifstream(out + "/compare.json"))};
  };
  const auto [run, json] = run_with(1);
  const auto& runs = json["runs"];
  ASSERT_EQ(runs.size(), 5u) << runs.dump();
  std::vector<std::string> seen;
  for (const auto& r : runs) seen.push_back(r["method"].get<std::string>() + ":" + r["seed"].dump());
  EXPECT_EQ(seen, (std::vector<std::string>{"set4:null", "nsga2:0", "nsga2:1", "nlopt:0", "nlopt:1"}));
  for (const auto& r : runs) {
    EXPECT_TRUE(r["soft_goals"].contains("tracking")) << r.dump();
    EXPECT_TRUE(r["soft_goals"].contains("smoothness")) << r.dump();
    EXPECT_LE(r["simulations_spent"].get<int>(), 60) << r.dump();
    // Whatever a run misses is named, with its value over its limit.
    if (!r["meets_hard_goals"].get<bool>()) {
      ASSERT_FALSE(r["missed"].empty()) << r.dump();
      for (const auto& m : r["missed"]) {
        EXPECT_FALSE(m["text"].get<std::string>().empty()) << r.dump();
        if (m["normalised"].is_number()) {
          EXPECT_GT(m["normalised"].get<double>(), 1.0) << r.dump();
        }
      }
      EXPECT_EQ(r["hypervolume"], 0.0) << r.dump();
    }
  }
  // The two NSGA-II seeds are different runs.
  const std::string out1 = ::testing::TempDir() + "/compare_seeds_1_" + std::to_string(::getpid());
  EXPECT_NE(sera::testing::ReadText(out1 + "/nsga2_front_seed0.csv"), sera::testing::ReadText(out1 + "/nsga2_front_seed1.csv"));
  const auto& verdict = json["verdict"];
  EXPECT_EQ(verdict["seeds"], 2);
  EXPECT_EQ(verdict["seeded_methods"], (nlohmann::json{"nsga2", "nlopt"}));
  EXPECT_EQ(verdict["reference_rows"], (nlohmann::json{"set4"}));
  ASSERT_EQ(verdict["criteria"].size(), 4u);  // hard goals met, tracking, smoothness, hypervolume
  // Two seeds: no p can fall below 2 / C(4, 2) = 1/3, so no winner.
  for (const auto& c : verdict["criteria"]) EXPECT_TRUE(c["winner"].is_null()) << c.dump();
  EXPECT_NE(run.output.find("verdict (2 seeds per seeded method"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("per method and seed"), std::string::npos) << run.output;
  EXPECT_EQ(run.output.find(" n/a"), std::string::npos) << run.output;
  // The same runs on two threads.
  const auto [run2, json2] = run_with(2);
  auto strip = [](nlohmann::json j) {
    for (auto& r : j) r.erase("seconds_spent");
    return j;
  };
  EXPECT_EQ(strip(json["runs"]), strip(json2["runs"]));
  EXPECT_EQ(json["verdict"], json2["verdict"]);
}
// Two plant cases: every evaluation flies both, and the budget counts both.
// NSGA-II: 100 / 2 = 50 evaluations' worth, less the knee's: 49 / 11 = 4
// individuals (NSGA-II's minimum), 49 / 4 - 1 = 11 generations, (4 x 12 +
// 1) x 2 = 98 simulations.
TEST(SeraCompare, EveryPlantCaseIsCountedInTheBudget) {
  const std::string config = ::testing::TempDir() + "/compare_two_plants.yaml";
  std::ofstream(config) << sera::testing::SeedCaseYaml(
      "  duration_s: 3\n", "tuning:\n  population: 8\n  generations: 2\n  objectives: g1,g2\n"
                           "  plants:\n    - {payload_kg: 0}\n    - {payload_kg: 0.05}\n");
  const std::string out = ::testing::TempDir() + "/compare_two_plants_" + std::to_string(::getpid());
  std::filesystem::remove_all(out);
  const CliRun run = Sera("compare --config " + config + " --methods set4,nsga2,nlopt --budget 100 --quiet --out " + out);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const auto json = nlohmann::json::parse(std::ifstream(out + "/compare.json"));
  for (const auto& [name, method] : json["methods"].items()) EXPECT_LE(method["simulations_spent"].get<int>(), 100) << name;
  EXPECT_EQ(json["methods"]["set4"]["simulations_spent"], 2);
  const auto& nsga2 = json["methods"]["nsga2"];
  EXPECT_EQ(nsga2["budget_fit"]["plants"], 2);
  EXPECT_EQ(nsga2["budget_fit"]["population"], 4);
  EXPECT_EQ(nsga2["budget_fit"]["generations"], 11);
  EXPECT_EQ(nsga2["simulations_spent"], (4 * 12 + 1) * 2);
  EXPECT_EQ(nsga2["simulations"]["tuner"], 4 * 12 * 2);
  EXPECT_EQ(nsga2["solver_evaluations"], 4 * 12);
  const auto& nlopt = json["methods"]["nlopt"];
  EXPECT_EQ(nlopt["simulations"]["tuner"].get<int>(), 2 * nlopt["solver"]["evaluations"].get<int>());
  EXPECT_EQ(nlopt["simulations"]["result_flight"], 2);
  EXPECT_NE(run.output.find("each on 2 plant cases"), std::string::npos) << run.output;
}

}  // namespace
