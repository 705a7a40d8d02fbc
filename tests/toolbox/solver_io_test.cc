// The toolbox pieces around solvers: atomic files, CSV tables, JSON, NSGA-II
// checkpoints, progress lines and the interrupt flag.

#include <signal.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "sera/solvers/benchmark_problems.h"
#include "sera/solvers/nsga2.h"
#include "sera/solvers/random_stream.h"
#include "sera/toolbox/io/atomic_file.h"
#include "sera/toolbox/io/checkpoint.h"
#include "sera/toolbox/io/csv_table.h"
#include "sera/toolbox/io/interrupt.h"
#include "sera/toolbox/io/progress.h"
#include "sera/toolbox/io/solver_json.h"

namespace sera::toolbox {
namespace {

namespace fs = std::filesystem;

fs::path FreshSolverIoDir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("sera_solver_io_" + name + "_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

TEST(ReplaceFileAtomically, WritesReplacesAndLeavesNoTemporary) {
  const fs::path dir = FreshSolverIoDir("atomic");
  const fs::path file = dir / "state.bin";
  ReplaceFileAtomically(file, std::string("first\0binary", 12));
  EXPECT_EQ(ReadWholeFile(file), std::string("first\0binary", 12));
  ReplaceFileAtomically(file, "second");
  EXPECT_EQ(ReadWholeFile(file), "second");
  EXPECT_FALSE(fs::exists(dir / "state.bin.tmp"));
  try {
    ReplaceFileAtomically(dir / "no" / "such" / "folder.txt", "x");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("folder.txt.tmp"), std::string::npos) << e.what();
  }
  EXPECT_THROW(ReadWholeFile(dir / "missing"), std::runtime_error);
  fs::remove_all(dir);
}

TEST(FormatDouble, RoundTripsExactly) {
  solvers::RandomStream rng(1, 2, 3);
  for (int k = 0; k < 2000; ++k) {
    const double v = (rng.Uniform01() - 0.5) * std::pow(10.0, static_cast<int>(rng.UniformInt(40)) - 20);
    EXPECT_EQ(std::strtod(FormatDouble(v).c_str(), nullptr), v);
  }
  EXPECT_EQ(FormatDouble(0.5), "0.5");
  EXPECT_EQ(FormatDouble(1e-300), "1e-300");
  EXPECT_EQ(FormatDouble(std::nan("")), "nan");
  EXPECT_EQ(FormatDouble(-INFINITY), "-inf");
}

TEST(CsvTable, QuotesWhatNeedsQuotingAndChecksRowWidth) {
  CsvTable table({"name", "value"});
  table.AddRow(std::vector<std::string>{"plain", "1"});
  table.AddRow(std::vector<std::string>{"with,comma", "say \"hi\""});
  EXPECT_EQ(table.ToString(), "name,value\nplain,1\n\"with,comma\",\"say \"\"hi\"\"\"\n");
  EXPECT_THROW(table.AddRow(std::vector<std::string>{"one"}), std::invalid_argument);
  solvers::Solution a;
  a.f = Eigen::Vector2d(0.25, 1.0 / 3.0);
  EXPECT_EQ(ObjectivesTable({a}).ToString(), "f1,f2\n0.25,0.3333333333333333\n");
}

TEST(Nsga2CheckpointWriter, WritesEachGenerationAndReadsBack) {
  const fs::path dir = FreshSolverIoDir("checkpoint");
  const fs::path file = dir / "run.ckpt";
  const solvers::Zdt zdt1(1);
  Nsga2CheckpointWriter writer(file, {{"problem", "zdt1"}});
  solvers::Nsga2Options options;
  options.population_size = 16;
  options.generations = 7;
  options.observers = {&writer};
  const solvers::Summary summary = solvers::Nsga2(options).Solve(zdt1);
  ASSERT_EQ(summary.termination, solvers::TerminationType::kMaxIterations) << summary.message;
  EXPECT_EQ(writer.failure(), "");  // waits for the last write, in flight on the writer's thread
  const Nsga2Checkpoint checkpoint = ReadNsga2Checkpoint(file);
  EXPECT_EQ(checkpoint.fingerprint, nlohmann::json({{"problem", "zdt1"}}));
  const solvers::Nsga2State& state = checkpoint.state;
  EXPECT_EQ(state.generation, 7);
  EXPECT_EQ(state.evaluations, 16 * 8);
  std::string bytes = ReadWholeFile(file);
  bytes[bytes.size() - 40] ^= 0x10;  // inside the solver state
  std::ofstream(file, std::ios::binary) << bytes;
  try {
    ReadNsga2Checkpoint(file);
    FAIL();
  } catch (const std::invalid_argument& e) {  // a damaged checkpoint is bad input (exit 2)
    EXPECT_NE(std::string(e.what()).find("run.ckpt"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("checksum"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

TEST(SolverJson, HistoryAndSummaryCarryTheCountsAndNullForNaN) {
  const solvers::Zdt zdt1(1);
  solvers::Nsga2Options options;
  options.population_size = 8;
  options.generations = 2;
  const solvers::Summary summary = solvers::Nsga2(options).Solve(zdt1);
  const nlohmann::json json = SummaryJson(summary, true);
  EXPECT_EQ(json["termination"], "max_iterations");
  EXPECT_EQ(json["evaluations"], 24);
  EXPECT_EQ(json["history"].size(), 3u);
  EXPECT_TRUE(json["history"][0]["hypervolume"].is_null());  // no reference point given
  EXPECT_EQ(Nsga2OptionsJson(options)["mutation_probability"], 0.33);
}

TEST(FormatProgressLine, ShowsGenerationEvaluationsHypervolumeAndEta) {
  solvers::IterationSummary it;
  it.iteration = 12;
  it.evaluations = 780;
  it.failed_evaluations = 3;
  it.hypervolume = 0.8123;
  EXPECT_EQ(FormatProgressLine(it, 50, 4.2, "diverged 5"),
            "generation 12/50  evaluations 780  failed 3  hypervolume 0.8123  ETA 5 s  diverged 5");
  it.hypervolume = std::nan("");
  EXPECT_EQ(FormatProgressLine(it, 50, -1.0), "generation 12/50  evaluations 780  failed 3");
}

TEST(FeasibilityText, CountsFeasibleIndividualsAndTheLeastViolationWhileNoneIs) {
  solvers::Nsga2State state;
  EXPECT_EQ(FeasibilityText(state), "");  // no constraints: nothing to say
  state.num_constraints = 2;
  state.constraint_violation.resize(4);
  state.constraint_violation << 0.0, 1.5, 0.0, INFINITY;  // a failed evaluation is +inf
  EXPECT_EQ(FeasibilityText(state), "feasible 2/4");
  state.constraint_violation << 3.25, 1.5, 7.0, INFINITY;
  EXPECT_EQ(FeasibilityText(state), "feasible 0/4, least violation 1.5");
  state.constraint_violation.setConstant(INFINITY);
  EXPECT_EQ(FeasibilityText(state), "feasible 0/4");
}

TEST(InterruptFlag, SignalSetsTheFlagInsteadOfKillingAndHandlersComeBack) {
  {
    InterruptFlag interrupt;
    EXPECT_FALSE(interrupt.requested());
    raise(SIGINT);
    EXPECT_TRUE(interrupt.requested());
    EXPECT_TRUE(interrupt.flag()->load());
    EXPECT_THROW(InterruptFlag(), std::logic_error);
  }
  struct sigaction current {};
  sigaction(SIGINT, nullptr, &current);
  EXPECT_EQ(current.sa_handler, SIG_DFL);
  InterruptFlag again;  // a new one may be made once the first is gone
  EXPECT_FALSE(again.requested());
}

}  // namespace
}  // namespace sera::toolbox
