// `sera optimize` end to end: outputs, input errors, thread independence,
// and the checkpoint guarantees (SIGKILL at any moment, then --resume, gives
// exactly the front of an uninterrupted run; SIGINT stops cleanly).

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "sera/toolbox/io/checkpoint.h"
#include "tests/common/spawned_run.h"
#include "tests/common/test_files.h"

namespace {

using sera::testing::ReadText;
using sera::testing::InterruptAt;
using Result = sera::testing::SpawnedResult;

Result RunSera(const std::vector<std::string>& args, const std::filesystem::path& log) {
  return sera::testing::RunSeraLogged(args, log);
}

namespace fs = std::filesystem;

fs::path FreshOptimizeDir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("sera_optimize_test_" + name + "_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// A ZDT1 run of 300 generations with a checkpoint after each.
constexpr int kGenerations = 300;
std::vector<std::string> LongRun(const fs::path& out, int threads) {
  return {"optimize", "--problem", "zdt1", "--population", "100", "--generations",
          std::to_string(kGenerations), "--seed", "3", "--threads", std::to_string(threads),
          "--out", out.string()};
}

std::vector<std::string> With(std::vector<std::string> args, const std::vector<std::string>& more) {
  args.insert(args.end(), more.begin(), more.end());
  return args;
}

TEST(OptimizeCommand, WritesFrontAndSummaryWithHypervolumeAndIgd) {
  const fs::path dir = FreshOptimizeDir("outputs");
  const Result r = RunSera({"optimize", "--problem", "zdt1", "--population", "40", "--generations", "30",
                        "--seed", "2", "--out", (dir / "zdt1").string()},
                       dir / "log");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("hypervolume"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("generation 1/"), std::string::npos) << "progress must stay off a non-terminal";
  const std::string csv = ReadText(dir / "zdt1" / "front.csv");
  EXPECT_EQ(csv.substr(0, 6), "f1,f2\n");
  const auto json = nlohmann::json::parse(ReadText(dir / "zdt1" / "summary.json"));
  EXPECT_EQ(json["problem"]["name"], "zdt1");
  EXPECT_EQ(json["seed"], 2);
  EXPECT_EQ(json["settings"]["population_size"], 40);
  EXPECT_EQ(json["evaluations"], 40 * 31);
  EXPECT_EQ(json["hypervolume"]["reference_point"], nlohmann::json::array({1.1, 1.1}));
  EXPECT_GT(json["hypervolume"]["value"].get<double>(), 0.0);
  EXPECT_GT(json["igd"]["value"].get<double>(), 0.0);
  EXPECT_EQ(json["history"].size(), 31u);
  EXPECT_EQ(json["history"][30]["hypervolume"], json["hypervolume"]["value"]);
  const int rows = static_cast<int>(std::count(csv.begin(), csv.end(), '\n')) - 1;
  EXPECT_EQ(json["front_size"], rows);

  const Result r3 = RunSera({"optimize", "--problem", "dtlz2", "--population", "20", "--generations", "5",
                         "--out", (dir / "dtlz2").string()},
                        dir / "log3");
  ASSERT_EQ(r3.exit_code, 0) << r3.output;
  EXPECT_EQ(ReadText(dir / "dtlz2" / "front.csv").substr(0, 9), "f1,f2,f3\n");
  fs::remove_all(dir);
}

TEST(OptimizeCommand, BadInputExitsTwoNamingTheOption) {
  const fs::path dir = FreshOptimizeDir("errors");
  struct Case {
    std::vector<std::string> args;
    std::string expected;
  };
  const std::vector<Case> cases = {
      {{"--problem", "zdt1", "--population", "2"}, "--population: expected an integer in [4, 1000000], got 2"},
      {{"--problem", "zdt5"}, "--problem: expected one of zdt1|zdt2|zdt3|zdt4|zdt6|dtlz1|dtlz2"},
      {{"--problem", "zdt1", "--generations", "-3"}, "--generations"},
      {{"--problem", "zdt1", "--threads", "-1"}, "--threads"},
      {{"--problem", "zdt1", "--resume"}, "--resume: needs --checkpoint"},
      {{"--problem", "zdt1", "--resume", "--checkpoint", (dir / "missing").string()}, "does not exist"},
      {{"--population", "10"}, "--problem"},
  };
  for (const Case& c : cases) {
    std::vector<std::string> args = {"optimize"};
    args.insert(args.end(), c.args.begin(), c.args.end());
    args.insert(args.end(), {"--out", (dir / "out").string()});
    const Result r = RunSera(args, dir / "log");
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find(c.expected), std::string::npos) << r.output;
  }
  // A damaged checkpoint and a checkpoint of another run are bad input too.
  const fs::path checkpoint = dir / "ckpt";
  std::ofstream(checkpoint) << "garbage";
  Result r = RunSera({"optimize", "--problem", "zdt1", "--checkpoint", checkpoint.string(), "--resume",
                  "--out", (dir / "out").string()},
                 dir / "log");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("not a sera checkpoint"), std::string::npos) << r.output;
  // The damaged file is someone's: a fresh run replaces it only with --overwrite.
  ASSERT_EQ(RunSera({"optimize", "--problem", "zdt1", "--population", "8", "--generations", "2",
                 "--checkpoint", checkpoint.string(), "--overwrite", "--out", (dir / "out").string()},
                dir / "log")
                .exit_code,
            0);
  r = RunSera({"optimize", "--problem", "zdt1", "--population", "8", "--generations", "4", "--seed", "9",
           "--checkpoint", checkpoint.string(), "--resume", "--out", (dir / "out").string()},
          dir / "log");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("seed"), std::string::npos) << r.output;
  fs::remove_all(dir);
}

TEST(OptimizeCommand, FrontIsByteIdenticalForOneAndTwoThreads) {
  const fs::path dir = FreshOptimizeDir("threads");
  for (const char* threads : {"1", "2"}) {
    const Result r = RunSera({"optimize", "--problem", "zdt3", "--population", "48", "--generations", "60",
                          "--threads", threads, "--out", (dir / threads).string()},
                         dir / "log");
    ASSERT_EQ(r.exit_code, 0) << r.output;
  }
  EXPECT_EQ(ReadText(dir / "1" / "front.csv"), ReadText(dir / "2" / "front.csv"));
  fs::remove_all(dir);
}

TEST(OptimizeCommand, KilledAndResumedRunEndsWithTheUninterruptedFront) {
  const fs::path dir = FreshOptimizeDir("kill");
  const Result reference = RunSera(LongRun(dir / "reference", 1), dir / "reference.log");
  ASSERT_EQ(reference.exit_code, 0) << reference.output;

  const fs::path checkpoint = dir / "run.ckpt";
  const auto run = With(LongRun(dir / "resumed", 2), {"--checkpoint", checkpoint.string()});
  // SIGKILL twice at arbitrary points, resuming in between, then finish.
  int status = InterruptAt(run, checkpoint, dir / "first.log", 40, SIGKILL);
  ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL)
      << "the run ended before it could be killed; make it longer";
  status = InterruptAt(With(run, {"--resume"}), checkpoint, dir / "second.log", 170, SIGKILL);
  ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL)
      << "the resumed run ended before it could be killed; make it longer";
  EXPECT_FALSE(fs::exists(dir / "resumed" / "front.csv"));
  const Result finished = RunSera(With(run, {"--resume"}), dir / "third.log");
  ASSERT_EQ(finished.exit_code, 0) << finished.output;

  EXPECT_EQ(ReadText(dir / "resumed" / "front.csv"), ReadText(dir / "reference" / "front.csv"));
  const auto json = nlohmann::json::parse(ReadText(dir / "resumed" / "summary.json"));
  const int from = json["resumed_from_generation"].get<int>();
  EXPECT_GE(from, 170);
  EXPECT_LT(from, kGenerations);
  EXPECT_EQ(json["generations_completed"], kGenerations);
  EXPECT_EQ(json["evaluations"], 100 * (kGenerations + 1));
  const auto reference_json = nlohmann::json::parse(ReadText(dir / "reference" / "summary.json"));
  EXPECT_EQ(json["hypervolume"]["value"], reference_json["hypervolume"]["value"]);
  for (int t : {0, from, kGenerations}) {
    EXPECT_EQ(json["history"][t]["hypervolume"], reference_json["history"][t]["hypervolume"]) << t;
  }
  fs::remove_all(dir);
}

TEST(OptimizeCommand, SigintStopsCleanlyWithOutputsAndAResumableCheckpoint) {
  const fs::path dir = FreshOptimizeDir("sigint");
  const Result reference = RunSera(LongRun(dir / "reference", 1), dir / "reference.log");
  ASSERT_EQ(reference.exit_code, 0) << reference.output;
  const fs::path checkpoint = dir / "run.ckpt";
  const auto run = With(LongRun(dir / "run", 1), {"--checkpoint", checkpoint.string()});
  const int status = InterruptAt(run, checkpoint, dir / "first.log", 50, SIGINT);
  ASSERT_TRUE(WIFEXITED(status)) << ReadText(dir / "first.log");
  // Stopped cleanly, but not finished: 128 + SIGINT, so scripts can tell.
  EXPECT_EQ(WEXITSTATUS(status), 128 + SIGINT) << ReadText(dir / "first.log");
  EXPECT_NE(ReadText(dir / "first.log").find("interrupted after generation"), std::string::npos);
  // The hint names the folder: a resume without --out would start a new one.
  EXPECT_NE(ReadText(dir / "first.log").find("--resume and --out "), std::string::npos) << ReadText(dir / "first.log");
  const auto stopped = nlohmann::json::parse(ReadText(dir / "run" / "summary.json"));
  EXPECT_EQ(stopped["termination"], "user_requested");
  const int at = stopped["generations_completed"].get<int>();
  EXPECT_GE(at, 50);
  EXPECT_LT(at, kGenerations);
  EXPECT_TRUE(fs::exists(dir / "run" / "front.csv"));

  const Result finished = RunSera(With(run, {"--resume"}), dir / "second.log");
  ASSERT_EQ(finished.exit_code, 0) << finished.output;
  const auto json = nlohmann::json::parse(ReadText(dir / "run" / "summary.json"));
  EXPECT_EQ(json["resumed_from_generation"], at);
  EXPECT_EQ(ReadText(dir / "run" / "front.csv"), ReadText(dir / "reference" / "front.csv"));
  fs::remove_all(dir);
}

}  // namespace
