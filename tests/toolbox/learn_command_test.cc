// `sera learn reset` and `sera learn reset-sweep` end to end, through the
// built binary.
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include "tests/common/cli_run.h"
#include "tests/common/test_files.h"

namespace {

using ::testing::HasSubstr;
using sera::testing::Sera;



std::filesystem::path LearnTempDir(const std::string& name) { return sera::testing::FreshDir("sera_learn_test_" + name); }


int LearnLines(const std::string& text) {
  int n = 0;
  for (char c : text) n += c == '\n';
  return n;
}

TEST(LearnReset, PrintsEveryMethodAndWritesResults) {
  const std::filesystem::path out = LearnTempDir("reset");
  const sera::testing::CliRun r = Sera("learn reset --env maze4 --runs 5 --seed 3 --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* method : {"standard", "fp", "msr", "srr", "reset-policy"}) {
    EXPECT_THAT(r.output, HasSubstr(method));
  }
  EXPECT_THAT(r.output, HasSubstr("6.0 (shortest 6)"));
  const nlohmann::json json = nlohmann::json::parse(sera::testing::ReadText(out / "results.json"));
  ASSERT_TRUE(json["methods"].contains("srr"));
  const nlohmann::json& srr = json["methods"]["srr"];
  EXPECT_EQ(srr["shortest_path_length"], 6);
  EXPECT_EQ(srr["runs"], 5);
  EXPECT_EQ(srr["settings"]["recovery_limit"], 3);
  EXPECT_EQ(srr["settings"]["max_steps"], 200);
  EXPECT_DOUBLE_EQ(srr["resets"]["mean"].get<double>(), 0.0);
  EXPECT_TRUE(srr["greedy_path_length"].contains("mean"));
  // Header plus 5 runs for each of 5 methods.
  EXPECT_EQ(LearnLines(sera::testing::ReadText(out / "runs.csv")), 1 + 5 * 5);
}

TEST(LearnReset, SameSeedSameOutputWhateverTheThreads) {
  const sera::testing::CliRun a = Sera("learn reset --env maze11 --method msr --runs 4 --seed 9 --threads 1");
  const sera::testing::CliRun b = Sera("learn reset --env maze11 --method msr --runs 4 --seed 9 --threads 2");
  ASSERT_EQ(a.exit_code, 0) << a.output;
  EXPECT_EQ(a.output, b.output);
}

TEST(LearnReset, ReadsAMazeFile) {
  const std::filesystem::path dir = LearnTempDir("file");
  std::ofstream(dir / "tiny.txt") << "S..\n.#.\n..G\n";
  const sera::testing::CliRun r = Sera("learn reset --env " + (dir / "tiny.txt").string() +
                        " --method srr --runs 3");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("3x3 maze, 1 walls"));
  EXPECT_THAT(r.output, HasSubstr("4.0 (shortest 4)"));
}

TEST(LearnReset, BadInputExitsTwoAndNamesTheProblem) {
  const std::filesystem::path dir = LearnTempDir("bad");
  std::ofstream(dir / "bad.txt") << "S..\n.x.\n..G\n";
  sera::testing::CliRun r = Sera("learn reset --env " + (dir / "bad.txt").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.output, HasSubstr("bad.txt:2:2: unexpected character 'x'"));
  r = Sera("learn reset --env nowhere.txt");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.output, HasSubstr("--env"));
  r = Sera("learn reset --method msrr");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.output, HasSubstr("--method"));
  r = Sera("learn reset --recovery-limit 0");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.output, HasSubstr("--recovery-limit"));
  r = Sera("learn reset --epsilon 1.5");
  EXPECT_EQ(r.exit_code, 2);
  r = Sera("learn reset --max-episodes 5 --converge-window 10");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.output, HasSubstr("--converge-window: expected 0..max_episodes (5), got 10"));
  r = Sera("learn reset --env blocks --method reset-policy");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.output, HasSubstr("reset-policy"));
}

TEST(LearnReset, BlocksSkipTheResetPolicyUnderAll) {
  const sera::testing::CliRun r = Sera("learn reset --env blocks --runs 3");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("reset-policy skipped"));
  EXPECT_THAT(r.output, HasSubstr("4.0 (shortest 4)"));
}

TEST(LearnResetSweep, WritesOneRowPerPoint) {
  const std::filesystem::path out = LearnTempDir("sweep");
  const sera::testing::CliRun r = Sera("learn reset-sweep --env maze4 --env maze11 --recovery-limits 1 3 "
                        "--step-limits 100 400 --runs 3 --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string csv = sera::testing::ReadText(out / "sweep.csv");
  EXPECT_EQ(LearnLines(csv), 1 + 2 * 2 * 2);
  EXPECT_THAT(csv, HasSubstr("maze11,msr,3,400,3,"));
  // The plot is drawn when gnuplot is installed and skipped with a note otherwise.
  if (std::system("gnuplot --version > /dev/null 2>&1") == 0) {
    EXPECT_TRUE(std::filesystem::exists(out / "sweep.png")) << r.output;
  } else {
    EXPECT_THAT(r.output, HasSubstr("sweep.png not drawn"));
  }
  EXPECT_EQ(Sera("learn reset-sweep --method fp --out " + out.string()).exit_code, 2);
}

TEST(LearnResetTune, WritesAFront) {
  const std::filesystem::path out = LearnTempDir("tune");
  const sera::testing::CliRun r = Sera("learn reset-tune --env maze4 --runs 3 --population 8 --generations 2 "
                        "--out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("front ("));
  const nlohmann::json json = nlohmann::json::parse(sera::testing::ReadText(out / "summary.json"));
  ASSERT_GE(json["front"].size(), 1u);
  EXPECT_EQ(json["evaluations"], 8 * 3);
  const int n = json["front"][0]["recovery_limit"];
  EXPECT_GE(n, 1);
  EXPECT_LE(n, 7);
  EXPECT_EQ(LearnLines(sera::testing::ReadText(out / "front.csv")), 1 + static_cast<int>(json["front"].size()));
  EXPECT_EQ(Sera("learn reset-tune --method fp").exit_code, 2);
  EXPECT_EQ(Sera("learn reset-tune --recovery-limits 5 2 --out " + out.string()).exit_code, 2);
}

}  // namespace
