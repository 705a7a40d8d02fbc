// `sera tune` stopped while a generation's flights are in the air (the
// pool: every thread's lanes draw from one queue): SIGKILL and SIGINT leave
// a whole checkpoint of the last finished generation, and --resume then ends
// with the front of an uninterrupted run, byte for byte.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "sera/toolbox/io/checkpoint.h"
#include "tests/common/spawned_run.h"
#include "tests/common/test_files.h"

namespace {

namespace fs = std::filesystem;
using sera::testing::InterruptAt;
using sera::testing::ReadText;
using sera::testing::RunSeraLogged;

constexpr int kTuneGenerations = 24;

fs::path FreshTuneDir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("sera_tune_interrupt_" + name + "_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// The default's 32 s flights in a small population: a generation is 16
// flights (about 50 ms of flying per thread), its selection and checkpoint
// well under a millisecond, so a signal sent as a checkpoint appears lands
// among the next generation's flights.
std::vector<std::string> TuneRun(const fs::path& out, const fs::path& checkpoint) {
  return {"tune",          "--quiet", "--population", "16", "--generations", std::to_string(kTuneGenerations),
          "--threads",     "2",       "--checkpoint", checkpoint.string(),  "--out", out.string()};
}

std::vector<std::string> Resumed(std::vector<std::string> args) {
  args.push_back("--resume");
  return args;
}

// The uninterrupted run, then the same run sent `signal_number` among the
// flights after generation 6; checks the checkpoint the signal left, then
// resumes it to the end and compares the fronts. Returns the wait status of
// the interrupted run and the generation its checkpoint kept.
struct Interrupted {
  int status = 0;
  int kept = -1;
};

Interrupted InterruptAndResume(const fs::path& dir, int signal_number) {
  Interrupted result;
  const auto reference = RunSeraLogged(TuneRun(dir / "whole", dir / "whole.ckpt"), dir / "whole.log");
  EXPECT_EQ(reference.exit_code, 0) << reference.output;
  const fs::path checkpoint = dir / "run.ckpt";
  const auto run = TuneRun(dir / "run", checkpoint);
  result.status = InterruptAt(run, checkpoint, dir / "first.log", 6, signal_number);
  // What the signal left is a whole checkpoint of a finished generation.
  result.kept = sera::toolbox::ReadNsga2Checkpoint(checkpoint).state.generation;
  EXPECT_GE(result.kept, 6);
  EXPECT_LT(result.kept, kTuneGenerations);
  if (signal_number == SIGKILL) {
    EXPECT_FALSE(fs::exists(dir / "run" / "pareto.csv"));  // killed before any results
  }
  const auto finished = RunSeraLogged(Resumed(run), dir / "second.log");
  EXPECT_EQ(finished.exit_code, 0) << finished.output;
  EXPECT_EQ(ReadText(dir / "run" / "pareto.csv"), ReadText(dir / "whole" / "pareto.csv"));
  const auto summary = nlohmann::json::parse(ReadText(dir / "run" / "summary.json"));
  EXPECT_EQ(summary["resumed_from_generation"], result.kept);
  return result;
}

TEST(TuneInterrupt, KilledAmongAGenerationsFlightsResumesToTheUninterruptedFront) {
  const fs::path dir = FreshTuneDir("kill");
  const Interrupted r = InterruptAndResume(dir, SIGKILL);
  EXPECT_TRUE(WIFSIGNALED(r.status) && WTERMSIG(r.status) == SIGKILL) << "the run ended before it was killed";
  fs::remove_all(dir);
}

TEST(TuneInterrupt, SigintAmongAGenerationsFlightsStopsWithAResumableCheckpoint) {
  const fs::path dir = FreshTuneDir("sigint");
  const Interrupted r = InterruptAndResume(dir, SIGINT);
  ASSERT_TRUE(WIFEXITED(r.status)) << ReadText(dir / "first.log");
  EXPECT_EQ(WEXITSTATUS(r.status), 128 + SIGINT) << ReadText(dir / "first.log");
  fs::remove_all(dir);
}

}  // namespace
