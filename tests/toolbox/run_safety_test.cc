// No lost results: unique default folders, locks on output folders and
// checkpoints, refusal to overwrite or to resume a different problem,
// output paths validated before any work, SIGTERM like SIGINT with a
// non-zero exit, and the shared helpers underneath.
#include <signal.h>
#include <sys/stat.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/common/cli_run.h"
#include "sera/toolbox/io/atomic_file.h"
#include "sera/toolbox/io/checkpoint.h"
#include "sera/toolbox/io/run_folder.h"

namespace {

namespace fs = std::filesystem;
using sera::testing::CliRun;
using sera::testing::RunningSera;
using sera::testing::SeraArgv;

fs::path Fresh(const std::string& name) {
  const fs::path dir = fs::path(::testing::TempDir()) / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

bool WaitFor(const fs::path& path, double seconds) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < until) {
    if (fs::exists(path)) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return false;
}

std::vector<std::string> Optimize(const fs::path& out, std::vector<std::string> extra = {}) {
  std::vector<std::string> args = {"optimize", "--problem", "zdt1", "--population", "8", "--out", out.string()};
  if (std::find(extra.begin(), extra.end(), "--generations") == extra.end()) extra.insert(extra.end(), {"--generations", "3"});
  args.insert(args.end(), extra.begin(), extra.end());
  return args;
}

TEST(RunFolder, DefaultFoldersAreNewEvenWithinOneSecond) {
  const fs::path dir = Fresh("run_folder_unique");
  const fs::path cwd = fs::current_path();
  fs::current_path(dir);
  std::vector<fs::path> paths;
  {
    const auto a = sera::toolbox::ClaimRunFolder("", "same");
    const auto b = sera::toolbox::ClaimRunFolder("", "same");
    const auto c = sera::toolbox::ClaimRunFolder("", "same");
    paths = {a.path(), b.path(), c.path()};
  }
  fs::current_path(cwd);
  EXPECT_NE(paths[0], paths[1]);
  EXPECT_NE(paths[1], paths[2]);
  EXPECT_NE(paths[0], paths[2]);
  for (const auto& p : paths) EXPECT_TRUE(fs::is_directory(dir / p)) << p;
}

TEST(RunFolder, SecondClaimOfAFolderNamesTheHolder) {
  const fs::path dir = Fresh("run_folder_lock");
  const auto first = sera::toolbox::ClaimRunFolder((dir / "out").string(), "x");
  try {
    // A second process is needed for flock; a forked child claims the folder.
    RunningSera second(Optimize(dir / "out"));
    const CliRun run = second.Wait();
    EXPECT_EQ(run.exit_code, 2) << run.output;
    EXPECT_NE(run.output.find("in use by another sera run"), std::string::npos) << run.output;
    EXPECT_NE(run.output.find("pid " + std::to_string(getpid())), std::string::npos) << run.output;
  } catch (...) {
    FAIL();
  }
  EXPECT_FALSE(fs::exists(dir / "out" / "front.csv"));  // the second run did no work there
}

TEST(RunFolder, LockIsReleasedAndItsFileRemoved) {
  const fs::path dir = Fresh("run_folder_release");
  { const auto folder = sera::toolbox::ClaimRunFolder((dir / "out").string(), "x"); }
  EXPECT_FALSE(fs::exists(dir / "out" / sera::toolbox::kRunFolderLockName));
  const CliRun run = SeraArgv(Optimize(dir / "out"));
  EXPECT_EQ(run.exit_code, 0) << run.output;
}

TEST(RunFolder, UnwritableOutIsRefusedBeforeAnyWork) {
  const fs::path dir = Fresh("run_folder_bad_out");
  std::ofstream(dir / "a_file") << "x";
  const CliRun run = SeraArgv(Optimize(dir / "a_file"));
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_NE(run.output.find("--out"), std::string::npos) << run.output;
  const CliRun nested = SeraArgv(Optimize(dir / "a_file" / "sub"));
  EXPECT_EQ(nested.exit_code, 2) << nested.output;
}

TEST(AtomicFile, FailedReplacementLeavesNoTemporaryFile) {
  const fs::path dir = Fresh("atomic_tmp");
  // The target is a non-empty folder: the rename fails after the .tmp was written.
  fs::create_directories(dir / "target" / "inside");
  EXPECT_THROW(sera::toolbox::ReplaceFileAtomically(dir / "target", "bytes"), std::runtime_error);
  EXPECT_FALSE(fs::exists(dir / "target.tmp"));
  EXPECT_TRUE(fs::is_directory(dir / "target" / "inside"));
}

TEST(Checkpoint, ExistingCheckpointIsNotReplacedWithoutResumeOrOverwrite) {
  const fs::path dir = Fresh("checkpoint_keep");
  const std::string ckpt = (dir / "run.ckpt").string();
  ASSERT_EQ(SeraArgv(Optimize(dir / "a", {"--checkpoint", ckpt})).exit_code, 0);
  const std::string before = sera::toolbox::ReadWholeFile(ckpt);
  const CliRun again = SeraArgv(Optimize(dir / "b", {"--checkpoint", ckpt}));
  EXPECT_EQ(again.exit_code, 2) << again.output;
  EXPECT_NE(again.output.find("already exists"), std::string::npos) << again.output;
  EXPECT_NE(again.output.find("--overwrite"), std::string::npos) << again.output;
  EXPECT_EQ(sera::toolbox::ReadWholeFile(ckpt), before);
  EXPECT_FALSE(fs::exists(dir / "b" / "front.csv"));
  const CliRun overwrite = SeraArgv(Optimize(dir / "c", {"--checkpoint", ckpt, "--overwrite", "--seed", "7"}));
  EXPECT_EQ(overwrite.exit_code, 0) << overwrite.output;
  EXPECT_NE(sera::toolbox::ReadWholeFile(ckpt), before);
  EXPECT_FALSE(fs::exists(ckpt + ".lock"));
  EXPECT_FALSE(fs::exists(ckpt + ".tmp"));
}

TEST(Checkpoint, ReadOnlyCheckpointIsRefused) {
  const fs::path dir = Fresh("checkpoint_readonly");
  const std::string ckpt = (dir / "run.ckpt").string();
  ASSERT_EQ(SeraArgv(Optimize(dir / "a", {"--checkpoint", ckpt})).exit_code, 0);
  fs::permissions(ckpt, fs::perms::owner_read | fs::perms::group_read | fs::perms::others_read);
  const std::string before = sera::toolbox::ReadWholeFile(ckpt);
  const CliRun run = SeraArgv(Optimize(dir / "b", {"--checkpoint", ckpt, "--resume", "--generations", "5"}));
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_NE(run.output.find("read-only"), std::string::npos) << run.output;
  EXPECT_EQ(sera::toolbox::ReadWholeFile(ckpt), before);
}

TEST(Checkpoint, ResumeWithAnotherProblemOrSettingIsRefusedNamingTheChange) {
  const fs::path dir = Fresh("checkpoint_fingerprint");
  const std::string ckpt = (dir / "run.ckpt").string();
  ASSERT_EQ(SeraArgv(Optimize(dir / "a", {"--checkpoint", ckpt})).exit_code, 0);
  const CliRun seed = SeraArgv(Optimize(dir / "b", {"--checkpoint", ckpt, "--resume", "--seed", "9"}));
  EXPECT_EQ(seed.exit_code, 2) << seed.output;
  EXPECT_NE(seed.output.find("/nsga2/seed: was 1, now 9"), std::string::npos) << seed.output;
  // The same settings resume, for more generations.
  const CliRun same = SeraArgv(Optimize(dir / "c", {"--checkpoint", ckpt, "--resume", "--generations", "5"}));
  EXPECT_EQ(same.exit_code, 0) << same.output;
  const auto summary = nlohmann::json::parse(std::ifstream(dir / "c" / "summary.json"));
  EXPECT_EQ(summary["resumed_from_generation"], 3);
  EXPECT_EQ(summary["generations_completed"], 5);
}

TEST(Checkpoint, TuneResumeRefusesAChangedDivergenceLimit) {
  const fs::path dir = Fresh("checkpoint_tune_divergence");
  const std::string ckpt = (dir / "tune.ckpt").string();
  std::ofstream(dir / "a.yaml") << "scenario:\n  duration_s: 2\n";
  std::ofstream(dir / "b.yaml") << "scenario:\n  duration_s: 2\nsimulation:\n  divergence:\n    max_tilt_deg: 60\n";
  const std::vector<std::string> common = {"tune", "--population", "8", "--threads", "1", "--quiet", "--checkpoint",
                                           ckpt};
  auto with = [&](std::vector<std::string> extra) {
    std::vector<std::string> args = common;
    args.insert(args.end(), extra.begin(), extra.end());
    return args;
  };
  const CliRun first = SeraArgv(with({"--config", (dir / "a.yaml").string(), "--generations", "1", "--out", (dir / "o1").string()}));
  ASSERT_EQ(first.exit_code, 0) << first.output;
  const CliRun changed = SeraArgv(
      with({"--config", (dir / "b.yaml").string(), "--resume", "--generations", "2", "--out", (dir / "o2").string()}));
  EXPECT_EQ(changed.exit_code, 2) << changed.output;
  EXPECT_NE(changed.output.find("/divergence/max_tilt_rad"), std::string::npos) << changed.output;
  EXPECT_FALSE(fs::exists(dir / "o2" / "pareto.csv"));
}

TEST(Checkpoint, DamagedCheckpointIsBadInputForTuneAndOptimize) {
  const fs::path dir = Fresh("checkpoint_damaged");
  const std::string ckpt = (dir / "bad.ckpt").string();
  std::ofstream(ckpt) << "sera-checkpoint 1\nfingerprint 9999\n{}";
  const CliRun optimize = SeraArgv(Optimize(dir / "a", {"--checkpoint", ckpt, "--resume"}));
  EXPECT_EQ(optimize.exit_code, 2) << optimize.output;
  EXPECT_NE(optimize.output.find("damaged checkpoint"), std::string::npos) << optimize.output;
  const CliRun tune = SeraArgv({"tune", "--population", "8", "--generations", "1", "--quiet", "--checkpoint", ckpt,
                                "--resume", "--out", (dir / "b").string()});
  EXPECT_EQ(tune.exit_code, 2) << tune.output;
  EXPECT_NE(tune.output.find("damaged checkpoint"), std::string::npos) << tune.output;
}

TEST(Checkpoint, FingerprintDifferencesNameEachLeaf) {
  const nlohmann::json a = {{"plant", {{"mass", 1.0}, {"links", {1, 2}}}}, {"seed", 1}};
  const nlohmann::json b = {{"plant", {{"mass", 2.0}, {"links", {1, 3}}}}, {"seed", 1}, {"extra", true}};
  const auto d = sera::toolbox::FingerprintDifferences(a, b);
  ASSERT_EQ(d.size(), 3u);
  EXPECT_EQ(d[0], "/plant/links/1: was 2, now 3");
  EXPECT_EQ(d[1], "/plant/mass: was 1.0, now 2.0");
  EXPECT_EQ(d[2], "/extra: was absent, now true");
  EXPECT_TRUE(sera::toolbox::FingerprintDifferences(a, a).empty());
}

// A checkpoint that cannot be written (on the writer's own thread) stops
// the run at the next generation but keeps its results: front.csv and
// summary.json written, exit 1, the message says where they are.
TEST(Checkpoint, FailedWriteKeepsTheResults) {
  const fs::path dir = Fresh("checkpoint_write_fails");
  const fs::path ckpt_dir = dir / "ckpt";
  fs::create_directories(ckpt_dir);
  // The checkpoint's .tmp name is taken by a folder: every write fails.
  fs::create_directories(ckpt_dir / "run.ckpt.tmp" / "x");
  const CliRun run = SeraArgv(Optimize(dir / "out", {"--checkpoint", (ckpt_dir / "run.ckpt").string()}));
  EXPECT_EQ(run.exit_code, 1) << run.output;
  EXPECT_NE(run.output.find("checkpoint not written after generation 0"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("results were written to"), std::string::npos) << run.output;
  EXPECT_TRUE(fs::exists(dir / "out" / "front.csv"));
  EXPECT_TRUE(fs::exists(dir / "out" / "summary.json"));
  const auto summary = nlohmann::json::parse(std::ifstream(dir / "out" / "summary.json"));
  EXPECT_EQ(summary["generations_completed"], 1);  // generation 0's write failed, seen after generation 1
}

// Two runs on one checkpoint: the second exits 2 naming the first; SIGTERM
// then stops the first like SIGINT (checkpoint and results written) with
// exit 143.
TEST(Checkpoint, SecondRunIsRefusedAndSigtermStopsTheFirstNonZero) {
  const fs::path dir = Fresh("checkpoint_concurrent");
  const std::string ckpt = (dir / "run.ckpt").string();
  RunningSera first({"optimize", "--problem", "zdt1", "--population", "100", "--generations", "10000000",
                     "--checkpoint", ckpt, "--out", (dir / "a").string()});
  ASSERT_TRUE(WaitFor(ckpt, 60.0)) << "first run wrote no checkpoint";
  const CliRun second = SeraArgv(Optimize(dir / "b", {"--checkpoint", ckpt, "--overwrite"}));
  EXPECT_EQ(second.exit_code, 2) << second.output;
  EXPECT_NE(second.output.find("in use by another sera run"), std::string::npos) << second.output;
  first.Signal(SIGTERM);
  const CliRun stopped = first.Wait();
  EXPECT_FALSE(stopped.signaled) << stopped.output;
  EXPECT_EQ(stopped.exit_code, 128 + SIGTERM) << stopped.output;
  EXPECT_NE(stopped.output.find("interrupted after generation"), std::string::npos) << stopped.output;
  EXPECT_TRUE(fs::exists(dir / "a" / "summary.json"));
  EXPECT_NO_THROW(sera::toolbox::ReadNsga2Checkpoint(ckpt));
}

}  // namespace
