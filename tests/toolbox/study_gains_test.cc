// A study case keeps the gains of its front, and `sera simulate --run
// CASE --row K` flies them: a tiny real study (NSGA-II, the COBYLA sweep and
// the MPC on a short scenario), each front row re-flown on the case's own
// config.yaml against the objectives the study stored.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/common/cli_run.h"
#include "tests/toolbox/study_fixture.h"
#include "sera/toolbox/io/atomic_file.h"
#include "sera/toolbox/io/front_table.h"
#include "sera/toolbox/io/solver_json.h"
#include "sera/toolbox/jobs/simulate_flight.h"
#include "sera/toolbox/study/study_case_runner.h"
#include "sera/toolbox/study/study_runner.h"
#include "sera/tuning/pid_gains.h"

namespace sera::toolbox {
namespace {

namespace fs = std::filesystem;
using sera::testing::Sera;
using ::testing::HasSubstr;

// An 8 s scenario, where both tuners keep points at these budgets
// (measured: 3 rows each; about 1 s for the three cases on 2 cores).
const char* kTinyStudy = R"(name: tiny_gains
overrides: {scenario.duration_s: 8}
methods:
  - {nsga2: {population: 8, generations: 3}}
  - {nlopt: {epsilons: 1, budget: 120}}
  - mpc
seeds: [1]
)";

class StudyCaseGains : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    study_ = new Study(ParseStudy(kTinyStudy, ".", "tiny_gains.yaml"));
    out_ = new fs::path(fs::temp_directory_path() / ("sera_study_gains_" + std::to_string(::getpid())));
    fs::remove_all(*out_);
    PrepareStudyFolder(*study_, *out_, false);
    TuningCaseRunner runner;
    StudyRunOptions options;
    options.out = *out_;
    options.threads = 2;
    options.runner = &runner;
    RunStudyCases(*study_, options);
  }
  static void TearDownTestSuite() {
    fs::remove_all(*out_);
    delete study_;
    delete out_;
  }
  static fs::path CaseDir(const std::string& method) {
    for (const auto& c : study_->cases)
      if (study_->methods[c.method].label == method) return *out_ / "cases" / c.id;
    return {};
  }
  static Study* study_;
  static fs::path* out_;
};
Study* StudyCaseGains::study_ = nullptr;
fs::path* StudyCaseGains::out_ = nullptr;

std::vector<std::string> CsvHeader(const fs::path& csv) {
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> cells;
  for (std::stringstream s(line); std::getline(s, line, ',');) cells.push_back(line);
  return cells;
}

TEST_F(StudyCaseGains, EveryTunersFrontCsvHoldsTheGainColumnsOfParetoCsv) {
  const std::vector<std::string> gains = tuning::PidGains::GainNames(3);
  // tune/pareto.csv of the NSGA-II case, written by TuneCase as `sera tune` writes it.
  const std::vector<std::string> pareto = CsvHeader(CaseDir("nsga2") / "tune" / "pareto.csv");
  ASSERT_GE(pareto.size(), gains.size());
  EXPECT_TRUE(std::equal(gains.begin(), gains.end(), pareto.begin()));
  for (const char* method : {"nsga2", "nlopt"}) {
    const fs::path dir = CaseDir(method);
    const std::vector<std::string> header = CsvHeader(dir / "front.csv");
    const nlohmann::json result = nlohmann::json::parse(ReadWholeFile(dir / "result.json"));
    std::vector<std::string> expected = gains;
    for (const auto& name : result["objectives"]) expected.push_back(name.get<std::string>());
    EXPECT_EQ(header, expected) << method;
    const FrontTable front = ReadFrontTable((dir / "front.csv").string());
    EXPECT_GE(front.num_rows(), 1) << method << ": the tiny study should keep a point";
    EXPECT_EQ(front.Gains(3).cols(), front.num_rows()) << method;
  }
  // The NSGA-II case's gains are rows of its tune/pareto.csv, cell for cell.
  const std::string pareto_text = ReadWholeFile(CaseDir("nsga2") / "tune" / "pareto.csv");
  const FrontTable front = ReadFrontTable((CaseDir("nsga2") / "front.csv").string());
  for (int r = 0; r < front.num_rows(); ++r) {
    std::string gain_cells;
    for (size_t i = 0; i < gains.size(); ++i) gain_cells += (i ? "," : "") + front.rows[r][i];
    EXPECT_THAT(pareto_text, HasSubstr("\n" + gain_cells + ",")) << "row " << r;
  }
}

// Every row of both tuners flown again, alone, through the simulate job:
// the stored objectives came from the tuner's own (batched) evaluations, the
// re-flight is one flight on the case's config.yaml. The same integrator on
// the same plant gives the same numbers up to round-off, so the test allows
// a relative 1e-9 (measured: equal to the last digit).
TEST_F(StudyCaseGains, EveryCaseRowReFliesToItsStoredObjectives) {
  for (const char* method : {"nsga2", "nlopt"}) {
    const fs::path dir = CaseDir(method);
    const nlohmann::json result = nlohmann::json::parse(ReadWholeFile(dir / "result.json"));
    const FrontTable front = ReadFrontTable((dir / "front.csv").string());
    for (int row = 0; row < front.num_rows(); ++row) {
      FlightRequest request;
      request.run_dir = dir.string();
      request.row = std::to_string(row);
      std::ostringstream warnings;
      const Flight flight = ResolveFlight(request, warnings);
      EXPECT_EQ(warnings.str(), "") << method;
      const FlightResult flown = FlyFlight(flight);
      ASSERT_TRUE(flown.goals_scored) << flown.goals_error;
      int compared = 0;
      for (const auto& name : result["objectives"]) {
        const auto goal = std::find_if(flown.goals.begin(), flown.goals.end(),
                                       [&](const FlightGoal& g) { return g.name == name.get<std::string>(); });
        ASSERT_NE(goal, flown.goals.end()) << name;
        ASSERT_TRUE(goal->value.has_value()) << method << " row " << row << " diverged";
        const double stored = *front.Number(row, name.get<std::string>());
        EXPECT_NEAR(*goal->value, stored, 1e-9 * std::max(1.0, std::abs(stored))) << method << " row " << row << " " << name;
        ++compared;
      }
      EXPECT_EQ(compared, 2);
    }
  }
}

TEST_F(StudyCaseGains, SimulateRunFliesACaseKneeFromTheCommandLine) {
  const fs::path dir = CaseDir("nlopt");
  const std::string fly = (*out_ / "knee_flight").string();
  const sera::testing::CliRun run = Sera("simulate --run " + dir.string() + " --row knee --out " + fly);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const nlohmann::json metrics = nlohmann::json::parse(ReadWholeFile(fs::path(fly) / "metrics.json"));
  const nlohmann::json result = nlohmann::json::parse(ReadWholeFile(dir / "result.json"));
  const int row = metrics["front_row"].get<int>();
  const FrontTable front = ReadFrontTable((dir / "front.csv").string());
  ASSERT_LT(row, front.num_rows());
  for (const auto& name : result["objectives"]) {
    const double stored = *front.Number(row, name.get<std::string>());
    EXPECT_NEAR(metrics["goals"][name.get<std::string>()].get<double>(), stored, 1e-9 * std::max(1.0, std::abs(stored)));
  }
  // The flight never replaces an existing output.
  EXPECT_EQ(Sera("simulate --run " + dir.string() + " --row knee --out " + fly).exit_code, 2);
}

// sera select takes a case folder as it takes a tune folder: it chooses among
// front.csv's rows by result.json's objectives and writes a config that
// flies the chosen gains on the case's own config.
TEST_F(StudyCaseGains, SelectChoosesFromACaseFolderAndItsChoiceFlies) {
  const fs::path dir = CaseDir("nlopt");
  const FrontTable front = ReadFrontTable((dir / "front.csv").string());
  const nlohmann::json result = nlohmann::json::parse(ReadWholeFile(dir / "result.json"));
  const std::string first = result["objectives"][0].get<std::string>();
  // The least first objective, found here by hand.
  int least = 0;
  for (int r = 1; r < front.num_rows(); ++r)
    if (*front.Number(r, first) < *front.Number(least, first)) least = r;
  const std::string chosen = (*out_ / "case_selected.yaml").string();
  sera::testing::CliRun run = Sera("select --run " + dir.string() + " --minimise " + first + " --out " + chosen);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_THAT(run.output, HasSubstr("row " + std::to_string(least) + " ("));
  const std::string fly = (*out_ / "case_selected_flight").string();
  run = Sera("simulate --config " + chosen + " --out " + fly);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const nlohmann::json metrics = nlohmann::json::parse(ReadWholeFile(fs::path(fly) / "metrics.json"));
  const double stored = *front.Number(least, first);
  EXPECT_NEAR(metrics["goals"][first].get<double>(), stored, 1e-9 * std::max(1.0, std::abs(stored)));
  // A requirement on a column front.csv does not hold is refused, naming it.
  run = Sera("select --run " + dir.string() + " --require 'min_altitude_m>=0.5' --out " + chosen + ".2");
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_THAT(run.output, HasSubstr("min_altitude_m"));
  // An MPC case keeps no gains to choose from.
  run = Sera("select --run " + CaseDir("mpc").string() + " --out " + chosen + ".3");
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_THAT(run.output, HasSubstr("no gain columns"));
}

TEST_F(StudyCaseGains, CaseWithoutGainsOrChangedOrUnfinishedExitsTwoNamingTheFile) {
  sera::testing::CliRun run = Sera("simulate --run " + CaseDir("mpc").string());
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_THAT(run.output, HasSubstr("front.csv' has no gain columns"));
  EXPECT_THAT(run.output, HasSubstr("MPC"));

  run = Sera("simulate --run " + CaseDir("nlopt").string() + " --row 99");
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_THAT(run.output, HasSubstr("--row"));

  // A copy whose front.csv was edited, then one without its `done`.
  const fs::path copy = *out_ / "edited_case";
  fs::copy(CaseDir("nlopt"), copy, fs::copy_options::recursive);
  std::ofstream(copy / "front.csv", std::ios::app) << "\n";
  run = Sera("simulate --run " + copy.string());
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_THAT(run.output, HasSubstr("front.csv"));
  EXPECT_THAT(run.output, HasSubstr("--accept-modified"));
  EXPECT_EQ(Sera("simulate --run " + copy.string() + " --accept-modified").exit_code, 0);
  fs::remove(copy / "done");
  run = Sera("simulate --run " + copy.string());
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_THAT(run.output, HasSubstr("has not finished"));
}

// What the aggregation reads back is what the case wrote: objectives and
// gains by column name.
TEST_F(StudyCaseGains, CaseOutcomeReadsTheGainsBack) {
  for (const auto& c : study_->cases) {
    const CaseOutcome o = ReadCaseOutcome(*out_, c);
    const bool mpc = study_->methods[c.method].kind == StudyMethodKind::kMpc;
    EXPECT_EQ(o.gain_names.empty(), mpc) << c.id;
    EXPECT_EQ(o.front_gains.cols(), mpc ? 0 : o.front.cols()) << c.id;
  }
}

// A case that kept no point and a failed one: nothing to fly, said so, exit 2.
TEST(StudyCaseFolder, EmptyOrFailedCaseExitsTwoSayingWhy) {
  const Study study = ParseStudy(R"(name: nothing_to_fly
methods:
  - {nsga2: {label: empty, population: 4, generations: 1}}
  - {nsga2: {label: failed, population: 4, generations: 1}}
seeds: [1]
)", ".", "nothing.yaml");
  class Runner final : public CaseRunner {
   public:
    CaseOutcome Run(const Study& s, const StudyCase& c, const fs::path&, int, const std::atomic<bool>*) override {
      if (s.methods[c.method].label == "failed") throw std::runtime_error("scripted failure");
      CaseOutcome o;
      o.objective_names = {"tracking", "smoothness"};
      o.gain_names = tuning::PidGains::GainNames(3);
      o.front.resize(2, 0);
      o.front_gains.resize(27, 0);
      return o;
    }
  } runner;
  const fs::path out =
      test_fixtures::RunStudyWith(study, "sera_study_nothing_" + std::to_string(::getpid()), runner);
  sera::testing::CliRun run = Sera("simulate --run " + (out / "cases" / study.cases[0].id).string() + " --row knee");
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_THAT(run.output, HasSubstr("has no rows: the case kept no point"));
  run = Sera("simulate --run " + (out / "cases" / study.cases[1].id).string());
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_THAT(run.output, HasSubstr("has no gain columns"));
  fs::remove_all(out);
}

// A case folder as sera wrote it before the gains were kept (objectives only,
// no gain names, no digests): the study still reads it, simulate says why not.
TEST(StudyCaseFolder, CaseWrittenBeforeTheGainsStillAggregatesAndIsRefusedToFly) {
  const Study study = ParseStudy("name: old_case\nmethods:\n  - {nsga2: {population: 4, generations: 1}}\nseeds: [1]\n",
                                 ".", "old.yaml");
  const fs::path out = fs::temp_directory_path() / ("sera_study_old_case_" + std::to_string(::getpid()));
  fs::remove_all(out);
  PrepareStudyFolder(study, out, false);
  const fs::path dir = out / "cases" / study.cases[0].id;
  fs::create_directories(dir);
  WriteJsonFile(dir / "case.json", {{"id", study.cases[0].id}, {"spec", study.cases[0].spec}});
  ReplaceFileAtomically(dir / "config.yaml", "# arm overrides applied after parsing: {}\n" + study.cases[0].config_yaml);
  ReplaceFileAtomically(dir / "front.csv", "tracking,smoothness\n2.5,0.05\n3,0.04\n");
  WriteJsonFile(dir / "result.json", {{"id", study.cases[0].id}, {"status", "ok"}, {"error", ""},
                                      {"objectives", {"tracking", "smoothness"}}, {"front_size", 2},
                                      {"evaluations", 8}, {"diverged", 0}, {"wall_time_s", 1.0},
                                      {"resumed", false}, {"details", nlohmann::json::object()}});
  ReplaceFileAtomically(dir / "done", SpecFingerprint(study.cases[0].spec) + "\n");
  const CaseOutcome o = ReadCaseOutcome(out, study.cases[0]);
  EXPECT_EQ(o.front, (Eigen::MatrixXd(2, 2) << 2.5, 3, 0.05, 0.04).finished());
  EXPECT_TRUE(o.gain_names.empty());
  const sera::testing::CliRun run = Sera("simulate --run " + dir.string());
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_THAT(run.output, HasSubstr("written by an older sera"));
  fs::remove_all(out);
}

}  // namespace
}  // namespace sera::toolbox
