// Hardening, round 2 (issue 24), end to end: no output path reaches gnuplot
// as a command in any plotting command; no command replaces an existing
// output without --overwrite; tampered run folders and crafted checkpoints
// are refused when read; FIFOs are refused instead of blocking.
#include <signal.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <set>
#include <vector>

#include <gtest/gtest.h>

#include "tests/common/cli_run.h"
#include "tests/common/test_files.h"
#include "sera/toolbox/io/atomic_file.h"
#include "sera/toolbox/io/checkpoint.h"

namespace {

namespace fs = std::filesystem;
using sera::testing::CliRun;
using sera::testing::SeraArgv;

fs::path Fresh(const std::string& name) { return sera::testing::FreshDir("hardening_" + name); }

void Write(const fs::path& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }

// Runs sera from `cwd` (a relative --out then lands there, and so would a
// `touch` that escaped into a shell).
CliRun RunIn(const fs::path& cwd, const std::vector<std::string>& args) {
  const fs::path back = fs::current_path();
  fs::current_path(cwd);
  CliRun run = SeraArgv(args);
  fs::current_path(back);
  return run;
}

// A tiny version of every command that plots, with the plots it writes.
struct Plotting {
  const char* name;
  std::vector<std::string> args;  // before --out; "@config" stands for a short config file
  std::vector<const char*> plots;
};

std::vector<Plotting> PlottingCommands() {
  return {
      {"Tune", {"tune", "--config", "@config", "--population", "8", "--generations", "1", "--quiet", "--threads", "1"},
       {"pareto.png", "responses.png"}},
      {"Simulate", {"simulate", "--config", "@config", "--gains", "@gains", "--row", "3"}, {"responses.png"}},
      {"Compare", {"compare", "--config", "@config", "--methods", "set4,set3", "--quiet", "--threads", "1"},
       {"links.png", "trajectory.png", "bars.png"}},
      {"LearnVol", {"learn", "vol", "--runs", "2", "--steps", "10", "--threads", "1", "--model", "mle", "--strategy", "optimistic"},
       {"timeline.png"}},
      {"LearnVolEstimate", {"learn", "vol-estimate", "--runs", "1", "--episodes", "10", "--threads", "1"}, {"estimate.png"}},
      {"LearnResetSweep",
       {"learn", "reset-sweep", "--runs", "1", "--env", "maze4", "--recovery-limits", "1", "--step-limits", "50",
        "--threads", "1"},
       {"sweep.png"}},
      {"LearnReflect",
       {"learn", "reflect", "--study", "independent", "--weights", "0.1", "--episode-scale", "0.0005", "--duration", "2",
        "--threads", "1"},
       {"alpha.png"}},
  };
}

// Each name would be read by gnuplot as a command (|, <) or an option (-),
// or breaks a naive script (newline, quotes, $(), !, a leading space).
const char* const kHostileOuts[] = {"|touch PWNED_PIPE #", "<touch PWNED_READ",
                                    "-x !touch PWNED_BANG\n'\"$(touch PWNED_SUB) ", " leading space"};
const char* const kHardeningMarkers[] = {"PWNED_PIPE", "PWNED_READ", "PWNED_BANG", "PWNED_SUB", "PWNED_CSV"};

class OutputNameInjection : public ::testing::TestWithParam<Plotting> {};

TEST_P(OutputNameInjection, RelativeOutIsAFolderNeverACommand) {
  if (!sera::testing::GnuplotInstalled()) GTEST_SKIP() << "gnuplot not installed";
  const Plotting& c = GetParam();
  const fs::path base = Fresh(std::string("inject_") + c.name);
  Write(base / "short.yaml", "scenario:\n  duration_s: 2\n");
  // A gains CSV whose name would be a pipe, and a title, to a careless script.
  const fs::path gains = base / "|touch PWNED_CSV #'.csv";
  fs::copy_file(fs::path(SERA_SOURCE_DIR) / "examples/seed_tables/gain_sets.csv", gains);
  for (const char* out : kHostileOuts) {
    std::vector<std::string> args;
    for (const std::string& a : c.args)
      args.push_back(a == "@config" ? (base / "short.yaml").string() : a == "@gains" ? gains.filename().string() : a);
    args.insert(args.end(), {"--out", out});
    const CliRun run = RunIn(base, args);
    ASSERT_EQ(run.exit_code, 0) << c.name << " --out " << out << "\n" << run.output;
    EXPECT_EQ(run.output.find("plot skipped"), std::string::npos) << run.output;
    EXPECT_EQ(run.output.find("plots skipped"), std::string::npos) << run.output;
    for (const char* plot : c.plots) EXPECT_TRUE(fs::exists(base / out / plot)) << c.name << ": " << plot << "\n" << run.output;
  }
  for (const char* marker : kHardeningMarkers) EXPECT_FALSE(fs::exists(base / marker)) << c.name << ": " << marker << " ran";
  // Nothing but the inputs and the --out folders appears beside them.
  std::set<std::string> expected = {"short.yaml", gains.filename().string()};
  for (const char* out : kHostileOuts) expected.insert(out);
  for (const auto& entry : fs::directory_iterator(base))
    EXPECT_TRUE(expected.count(entry.path().filename().string())) << c.name << " wrote " << entry.path();
}

INSTANTIATE_TEST_SUITE_P(EveryPlottingCommand, OutputNameInjection, ::testing::ValuesIn(PlottingCommands()),
                         [](const ::testing::TestParamInfo<Plotting>& info) { return std::string(info.param.name); });

TEST(OutputNameInjection, StudyOutIsAFolderNeverACommand) {
  if (!sera::testing::GnuplotInstalled()) GTEST_SKIP() << "gnuplot not installed";
  const fs::path base = Fresh("inject_study");
  Write(base / "s.yaml",
        "name: s\noverrides:\n  scenario.duration_s: 2\ngrid:\n  link_length_m: [0.1, 0.12]\n"
        "methods:\n  - nsga2: {population: 8, generations: 1}\n  - mpc\nseeds: [1, 2]\n");
  for (const char* out : {"|touch PWNED_PIPE #", "<touch PWNED_READ"}) {
    const CliRun run = RunIn(base, {"study", (base / "s.yaml").string(), "--out", out, "--threads", "1"});
    ASSERT_EQ(run.exit_code, 0) << out << "\n" << run.output;
    EXPECT_TRUE(fs::exists(base / out / "report.md")) << run.output;
    EXPECT_EQ(run.output.find(".png skipped"), std::string::npos) << run.output;
  }
  for (const char* marker : kHardeningMarkers) EXPECT_FALSE(fs::exists(base / marker)) << marker << " ran";
}

// --- one rule for output folders

struct Rerun {
  const char* name;
  std::vector<std::string> args;  // before --out
};

std::vector<Rerun> RerunCommands() {
  return {
      {"Tune", {"tune", "--config", "@config", "--population", "8", "--generations", "0", "--quiet", "--threads", "1"}},
      {"Simulate", {"simulate", "--config", "@config"}},
      {"Compare", {"compare", "--config", "@config", "--methods", "set4", "--quiet", "--threads", "1"}},
      {"Optimize", {"optimize", "--problem", "zdt1", "--population", "8", "--generations", "1"}},
      {"LearnReset", {"learn", "reset", "--runs", "1", "--method", "standard", "--max-episodes", "20"}},
      {"LearnVol", {"learn", "vol", "--runs", "1", "--steps", "5", "--model", "mle", "--strategy", "optimistic"}},
      {"LearnReflect",
       {"learn", "reflect", "--study", "independent", "--weights", "0.1", "--episode-scale", "0.0005", "--duration", "2",
        "--threads", "1"}},
  };
}

class ExistingOutput : public ::testing::TestWithParam<Rerun> {};

TEST_P(ExistingOutput, IsRefusedWithoutOverwriteAndKept) {
  const Rerun& c = GetParam();
  const fs::path base = Fresh(std::string("rerun_") + c.name);
  Write(base / "short.yaml", "scenario:\n  duration_s: 2\n");
  std::vector<std::string> args;
  for (const std::string& a : c.args) args.push_back(a == "@config" ? (base / "short.yaml").string() : a);
  args.insert(args.end(), {"--out", (base / "out").string()});
  ASSERT_EQ(SeraArgv(args).exit_code, 0);
  Write(base / "out" / "mine.txt", "the user's own notes\n");
  const CliRun second = SeraArgv(args);
  EXPECT_EQ(second.exit_code, 2) << second.output;
  EXPECT_NE(second.output.find("already holds"), std::string::npos) << second.output;
  EXPECT_NE(second.output.find("--overwrite"), std::string::npos) << second.output;
  args.push_back("--overwrite");
  const CliRun third = SeraArgv(args);
  EXPECT_EQ(third.exit_code, 0) << third.output;
  EXPECT_TRUE(fs::exists(base / "out" / "mine.txt")) << "--overwrite replaces the run's own files only";
}

INSTANTIATE_TEST_SUITE_P(EveryCommand, ExistingOutput, ::testing::ValuesIn(RerunCommands()),
                         [](const ::testing::TestParamInfo<Rerun>& info) { return std::string(info.param.name); });

// A small tune folder shared by the tests below (made once per process).
const fs::path& TunedRun() {
  static const fs::path dir = [] {
    // One per process: ctest runs the tests that share it as parallel processes.
    const fs::path base = Fresh("tuned_" + std::to_string(::getpid()));
    Write(base / "short.yaml", "scenario:\n  duration_s: 2\n");
    const CliRun run = SeraArgv({"tune", "--config", (base / "short.yaml").string(), "--population", "8",
                                 "--generations", "1", "--quiet", "--threads", "1", "--checkpoint",
                                 (base / "run.ckpt").string(), "--out", (base / "run").string()});
    EXPECT_EQ(run.exit_code, 0) << run.output;
    return base;
  }();
  return dir;
}

fs::path CopyOfRun(const std::string& name) {
  const fs::path copy = Fresh(name) / "run";
  fs::copy(TunedRun() / "run", copy, fs::copy_options::recursive);
  return copy;
}

TEST(ExistingOutput, SelectRefusesToReplaceASelection) {
  const fs::path run = CopyOfRun("select_twice");
  ASSERT_EQ(SeraArgv({"select", "--run", run.string()}).exit_code, 0);
  const CliRun second = SeraArgv({"select", "--run", run.string()});
  EXPECT_EQ(second.exit_code, 2) << second.output;
  EXPECT_NE(second.output.find("selected.yaml' exists; pass --overwrite"), std::string::npos) << second.output;
  EXPECT_EQ(SeraArgv({"select", "--run", run.string(), "--overwrite"}).exit_code, 0);
}

TEST(ExistingOutput, StudyNamesStayInsideRuns) {
  // A study named '..' would write into the working folder (and replace the
  // user's report.md); '.' into runs/ itself.
  const fs::path base = Fresh("study_names");
  Write(base / "report.md", "the user's own report\n");
  for (const char* name : {"..", "."}) {
    Write(base / "s.yaml", std::string("name: '") + name + "'\nmethods: [mpc]\n");
    const CliRun run = RunIn(base, {"study", (base / "s.yaml").string()});
    EXPECT_EQ(run.exit_code, 2) << run.output;
    EXPECT_NE(run.output.find("name: expected one folder name"), std::string::npos) << run.output;
  }
  std::ifstream in(base / "report.md");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(text, "the user's own report\n");
}

// --- state is checked when it is read

TEST(TamperedRunFolder, ChangedParetoOrConfigIsRefusedUnlessAccepted) {
  for (const char* file : {"pareto.csv", "config.yaml"}) {
    const fs::path run = CopyOfRun(std::string("tamper_") + file);
    std::ofstream(run / file, std::ios::app) << "\n";
    const CliRun refused = SeraArgv({"simulate", "--run", run.string(), "--row", "0"});
    EXPECT_EQ(refused.exit_code, 2) << refused.output;
    EXPECT_NE(refused.output.find(std::string(file) + "': it was changed after sera wrote it"), std::string::npos)
        << refused.output;
    EXPECT_NE(refused.output.find("--accept-modified"), std::string::npos) << refused.output;
    const CliRun select = SeraArgv({"select", "--run", run.string()});
    EXPECT_EQ(select.exit_code, 2) << select.output;
    const CliRun accepted = SeraArgv({"simulate", "--run", run.string(), "--row", "0", "--accept-modified"});
    EXPECT_EQ(accepted.exit_code, 0) << accepted.output;
    EXPECT_NE(accepted.output.find("warning: --run"), std::string::npos) << accepted.output;
  }
}

TEST(TamperedRunFolder, UntouchedFolderFliesWithoutWarning) {
  const CliRun run = SeraArgv({"simulate", "--run", (TunedRun() / "run").string(), "--row", "0"});
  EXPECT_EQ(run.exit_code, 0) << run.output;
  EXPECT_EQ(run.output.find("warning: --run"), std::string::npos) << run.output;
}

TEST(TamperedRunFolder, PlantOverridesOnARunAreRefused) {
  for (const char* option : {"--link-length", "--link-mass", "--payload"}) {
    const CliRun run = SeraArgv({"simulate", "--run", (TunedRun() / "run").string(), "--row", "0", option, "0.2"});
    EXPECT_EQ(run.exit_code, 2) << run.output;
    EXPECT_NE(run.output.find(std::string(option) + ": --run flies the run's own plant"), std::string::npos) << run.output;
  }
}

// A checkpoint whose checksum is right but whose values are not: gains
// outside the bounds, a NaN objective of a successful evaluation.
TEST(CraftedCheckpoint, ValuesAreCheckedOnResume) {
  using sera::toolbox::Nsga2Checkpoint;
  const Nsga2Checkpoint good = sera::toolbox::ReadNsga2Checkpoint(TunedRun() / "run.ckpt");
  struct Craft {
    const char* name;
    void (*apply)(sera::solvers::Nsga2State&);
    const char* fragment;
  };
  const Craft crafts[] = {
      {"gain", [](sera::solvers::Nsga2State& s) { s.x(0, 0) = 1e6; }, "outside its bounds"},
      {"nan_objective",
       [](sera::solvers::Nsga2State& s) {
         for (int i = 0; i < s.f.cols(); ++i)
           if (s.ok[i]) {
             s.f(0, i) = std::nan("");
             return;
           }
       },
       "although its evaluation succeeded"},
  };
  for (const Craft& craft : crafts) {
    Nsga2Checkpoint crafted = good;
    craft.apply(crafted.state);
    const fs::path base = Fresh(std::string("craft_") + craft.name);
    const fs::path ckpt = base / "crafted.ckpt";
    sera::toolbox::ReplaceFileAtomically(ckpt, sera::toolbox::SerializeNsga2Checkpoint(crafted.fingerprint, crafted.state));
    const CliRun run = SeraArgv({"tune", "--config", (TunedRun() / "short.yaml").string(), "--population", "8",
                                 "--generations", "2", "--quiet", "--threads", "1", "--checkpoint", ckpt.string(),
                                 "--resume", "--out", (base / "out").string()});
    EXPECT_EQ(run.exit_code, 2) << craft.name << "\n" << run.output;
    EXPECT_NE(run.output.find(craft.fragment), std::string::npos) << craft.name << "\n" << run.output;
  }
}

// A FIFO with no writer would block a plain open() for ever.
TEST(NonRegularFiles, FifosAreRefusedNotWaitedOn) {
  const fs::path base = Fresh("fifo");
  const fs::path fifo = base / "pipe";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const std::vector<std::vector<std::string>> commands = {
      {"tune", "--checkpoint", fifo.string(), "--resume", "--population", "8", "--out", (base / "a").string()},
      {"simulate", "--config", fifo.string()},
      {"simulate", "--gains", fifo.string()},
      {"tune", "--initial-population", fifo.string(), "--population", "8", "--out", (base / "b").string()},
      {"optimize", "--problem", "zdt1", "--checkpoint", fifo.string(), "--resume"},
  };
  for (const auto& args : commands) {
    const CliRun run = SeraArgv(args);
    EXPECT_EQ(run.exit_code, 2) << args[0] << " " << args[1] << "\n" << run.output;
    EXPECT_NE(run.output.find("not a regular file"), std::string::npos) << args[1] << "\n" << run.output;
  }
}

}  // namespace

namespace {

bool WaitFor(const fs::path& path, double seconds) {
  for (int k = 0; k < seconds * 50 && !fs::exists(path); ++k) ::usleep(20000);
  return fs::exists(path);
}

// SIGTERM in the middle of a generation's batch: the batch is discarded, the
// checkpoint keeps the last finished generation and resumes.
TEST(StopWithinABatch, CheckpointStaysIntactAndResumes) {
  const fs::path base = Fresh("stop_in_batch");
  Write(base / "short.yaml", "scenario:\n  duration_s: 4\n");
  const std::string payloads = "0,0.01,0.02,0.03,0.04,0.05,0.06,0.07,0.08,0.09,0.1,0.11,0.12,0.13,0.14,0.15";
  const fs::path ckpt = base / "run.ckpt";
  sera::testing::RunningSera tune({"tune", "--config", (base / "short.yaml").string(), "--payloads", payloads,
                                   "--population", "8", "--generations", "1000", "--quiet", "--threads", "1",
                                   "--checkpoint", ckpt.string(), "--out", (base / "run").string()});
  ASSERT_TRUE(WaitFor(ckpt, 120)) << "no checkpoint after generation 0";
  tune.Signal(SIGTERM);
  const CliRun stopped = tune.Wait();
  EXPECT_EQ(stopped.exit_code, 143) << stopped.output;
  const auto checkpoint = sera::toolbox::ReadNsga2Checkpoint(ckpt);
  const int done = checkpoint.state.generation;
  EXPECT_LT(done, 1000);
  const CliRun resumed = SeraArgv({"tune", "--config", (base / "short.yaml").string(), "--payloads", payloads,
                                   "--population", "8", "--generations", std::to_string(done + 1), "--quiet",
                                   "--threads", "1", "--checkpoint", ckpt.string(), "--resume", "--out",
                                   (base / "resumed").string()});
  EXPECT_EQ(resumed.exit_code, 0) << resumed.output;
}

}  // namespace

namespace {

TEST(ExistingOutput, StudyNeverWritesIntoAFolderOfOtherFiles) {
  const fs::path base = Fresh("study_foreign_out");
  Write(base / "s.yaml", "name: s\nmethods: [mpc]\noverrides:\n  scenario.duration_s: 2\n");
  fs::create_directories(base / "mine");
  Write(base / "mine" / "report.md", "the user's own report\n");
  const CliRun run = SeraArgv({"study", (base / "s.yaml").string(), "--out", (base / "mine").string()});
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_NE(run.output.find("holds files that are not a sera study"), std::string::npos) << run.output;
  std::ifstream in(base / "mine" / "report.md");
  EXPECT_EQ(std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>()), "the user's own report\n");
}

}  // namespace
