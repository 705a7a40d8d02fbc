// The one NSGA-II runner: what it claims before the work, and the solver's
// refusals as the errors a command reports.
#include "sera/toolbox/jobs/nsga2_run.h"

#include <fstream>
#include <stdexcept>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "sera/solvers/benchmark_problems.h"
#include "tests/common/test_files.h"

namespace sera::toolbox {
namespace {

using ::testing::HasSubstr;

Nsga2RunSpec SmallRun(const std::filesystem::path& out) {
  Nsga2RunSpec spec;
  spec.options.population_size = 8;
  spec.options.generations = 3;
  spec.options.num_threads = 1;
  spec.out = out.string();
  spec.out_prefix = "test";
  return spec;
}

TEST(Nsga2Run, RefusesAFolderWithResultsBeforeAnyWork) {
  const auto dir = sera::testing::FreshDir("nsga2_run_refuses");
  std::ofstream(dir / "front.csv") << "f1,f2\n";
  try {
    Nsga2Run run(SmallRun(dir));
    FAIL() << "an existing result was not refused";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("--out"));
  }
  EXPECT_EQ(sera::testing::ReadText(dir / "front.csv"), "f1,f2\n");
}

TEST(Nsga2Run, WritesIntoItWithOverwriteAndClaimsNothingWithoutAFolder) {
  const auto dir = sera::testing::FreshDir("nsga2_run_overwrite");
  std::ofstream(dir / "front.csv") << "f1,f2\n";
  Nsga2RunSpec spec = SmallRun(dir);
  spec.overwrite = true;
  const Nsga2Run claimed(spec);
  EXPECT_EQ(claimed.out_dir(), dir);

  Nsga2RunSpec none = SmallRun("");
  none.out_prefix.clear();
  Nsga2Run run(none);
  EXPECT_TRUE(run.out_dir().empty());
  const auto problem = solvers::MakeBenchmarkProblem("zdt1");
  const solvers::Summary s = run.Solve(*problem);
  EXPECT_EQ(s.iterations, 3);
  EXPECT_FALSE(s.solutions.empty());
  EXPECT_FALSE(run.resumed_from_generation().has_value());
  EXPECT_TRUE(run.CheckpointError().empty());
}

// --resume continues into the folder of the run it continues, not into another run's.
TEST(Nsga2Run, AResumeWritesOnlyIntoItsOwnRunsFolder) {
  const auto dir = sera::testing::FreshDir("nsga2_run_resume_folder");
  const auto problem = solvers::MakeBenchmarkProblem("zdt1");
  Nsga2RunSpec first = SmallRun(dir / "mine");
  first.checkpoint = (dir / "run.ckpt").string();
  first.fingerprint = {{"problem", "zdt1"}};
  Nsga2Run(first).Solve(*problem);
  std::ofstream(dir / "mine" / "front.csv") << "mine\n";

  Nsga2RunSpec resume = first;
  resume.resume = true;
  resume.out = (dir / "theirs").string();
  std::filesystem::create_directories(dir / "theirs");
  std::ofstream(dir / "theirs" / "pareto.csv") << "theirs\n";
  try {
    Nsga2Run run(resume);
    FAIL() << "a resume wrote into another run's folder";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("--out"));
    EXPECT_THAT(e.what(), HasSubstr("not the run of --checkpoint"));
  }
  EXPECT_EQ(sera::testing::ReadText(dir / "theirs" / "pareto.csv"), "theirs\n");

  resume.out = (dir / "mine").string();  // its own folder: continues
  EXPECT_NO_THROW(Nsga2Run{resume});
  resume.out = (dir / "empty").string();  // an empty one: fine too
  EXPECT_NO_THROW(Nsga2Run{resume});
}

// A run killed before it wrote a result (its mark, or the mark's temporary
// file if the kill came while writing it) leaves a folder a new run may use,
// as a study does when it re-runs an unfinished case.
TEST(Nsga2Run, AFolderHoldingOnlyBookkeepingIsEmpty) {
  const auto dir = sera::testing::FreshDir("nsga2_run_bookkeeping");
  for (const std::string name : {".sera.lock", ".sera-checkpoint", ".sera-checkpoint.tmp"})
    std::ofstream(dir / name) << "/elsewhere/run.ckpt\n";
  EXPECT_NO_THROW(Nsga2Run{SmallRun(dir)});
  std::ofstream(dir / "pareto.csv.tmp") << "half a result\n";  // a result being written is not bookkeeping
  EXPECT_THROW(Nsga2Run{SmallRun(dir)}, std::invalid_argument);
}

TEST(Nsga2Run, BadOptionsAreBadInputNotAFailedRun) {
  Nsga2RunSpec spec = SmallRun("");
  spec.out_prefix.clear();
  spec.options.population_size = 3;  // NSGA-II needs at least 4
  Nsga2Run run(spec);
  const auto problem = solvers::MakeBenchmarkProblem("zdt1");
  EXPECT_THROW(run.Solve(*problem), std::invalid_argument);
}

TEST(Nsga2Run, AResumeContinuesTheCheckpointedRun) {
  const auto dir = sera::testing::FreshDir("nsga2_run_resume");
  const auto problem = solvers::MakeBenchmarkProblem("zdt1");
  Nsga2RunSpec whole = SmallRun("");
  whole.out_prefix.clear();
  whole.options.generations = 6;
  const solvers::Summary uninterrupted = Nsga2Run(whole).Solve(*problem);

  Nsga2RunSpec first = whole;
  first.options.generations = 3;
  first.checkpoint = (dir / "run.ckpt").string();
  first.fingerprint = {{"problem", "zdt1"}};
  Nsga2Run(first).Solve(*problem);
  Nsga2RunSpec rest = whole;
  rest.checkpoint = first.checkpoint;
  rest.fingerprint = first.fingerprint;
  rest.resume = true;
  Nsga2Run resumed(rest);
  EXPECT_EQ(resumed.resumed_from_generation(), 3);
  const solvers::Summary continued = resumed.Solve(*problem);
  ASSERT_EQ(continued.solutions.size(), uninterrupted.solutions.size());
  for (size_t k = 0; k < continued.solutions.size(); ++k)
    EXPECT_EQ(continued.solutions[k].x, uninterrupted.solutions[k].x) << "row " << k;
}

}  // namespace
}  // namespace sera::toolbox
