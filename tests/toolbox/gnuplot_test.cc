// No user text becomes gnuplot code: GnuplotString round-trips any bytes
// through gnuplot itself, and a hostile --out reaches the plots as data.
#include "sera/toolbox/io/gnuplot.h"

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "tests/common/cli_run.h"
#include "tests/common/test_files.h"

namespace {

using sera::testing::ReadText;

using sera::toolbox::GnuplotAvailable;
using sera::toolbox::GnuplotDataLabel;
using sera::toolbox::GnuplotString;
using sera::toolbox::RunGnuplot;

// Hostile texts: quotes of both kinds, a statement separator, shell and
// gnuplot command substitution, a macro, backslashes, spaces, newlines.
const char* const kHostileNames[] = {
    "plain",
    "bob's run",
    "o';system 'touch PWNED_G1';'",
    "a \"b\" c",
    "x; system(\"touch PWNED_G2\")",
    "$(touch PWNED_G3) `touch PWNED_G4`",
    "@macro \\n \\ back\\slash",
    "line one\nline two\r\n\ttab",
    "",
    // A quote that opens a run (after a newline, or first): gnuplot read a
    // doubled quote there as an empty string and a stray quote.
    "'lead",
    "a\n'b",
    "'",
    "''",
};

TEST(GnuplotString, KnownForms) {
  EXPECT_EQ(GnuplotString("bob's run"), "('bob'.\"'\".'s run')");
  EXPECT_EQ(GnuplotString("'"), "\"'\"");
  EXPECT_EQ(GnuplotString(""), "''");
  EXPECT_EQ(GnuplotString("a\nb"), "('a'.\"\\012\".'b')");
  EXPECT_EQ(GnuplotString("\n"), "\"\\012\"");
}

TEST(GnuplotDataLabel, NeverEndsAFieldOrALine) {
  EXPECT_EQ(GnuplotDataLabel("set 4"), "\"set 4\"");
  EXPECT_EQ(GnuplotDataLabel("a\"b\nc\\d"), "\"a_b_c_d\"");
}

// gnuplot itself evaluates each literal and prints it to a file: what comes
// back must be exactly the input, and no command may have run.
TEST(GnuplotString, GnuplotReadsBackExactlyTheText) {
  if (!GnuplotAvailable()) GTEST_SKIP() << "gnuplot not installed";
  const std::filesystem::path dir = std::filesystem::path(::testing::TempDir()) / "gnuplot_literal";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::filesystem::path cwd = std::filesystem::current_path();
  std::filesystem::current_path(dir);
  int k = 0;
  for (const char* text : kHostileNames) {
    const std::filesystem::path printed = dir / ("printed" + std::to_string(k) + ".txt");
    const std::string script = "set print " + GnuplotString(printed.string()) + "\nprint " + GnuplotString(text) + "\n";
    std::string why;
    ASSERT_TRUE(RunGnuplot(script, dir / ("literal" + std::to_string(k) + ".png"), &why)) << text << ": " << why;
    EXPECT_EQ(ReadText(printed), std::string(text) + "\n") << "literal " << GnuplotString(text);
    ++k;
  }
  for (const char* marker : {"PWNED_G1", "PWNED_G2", "PWNED_G3", "PWNED_G4"}) {
    EXPECT_FALSE(std::filesystem::exists(dir / marker)) << marker;
  }
  std::filesystem::current_path(cwd);
}

TEST(RunGnuplot, ReportsGnuplotsErrorOutput) {
  if (!GnuplotAvailable()) GTEST_SKIP() << "gnuplot not installed";
  const std::filesystem::path dir = std::filesystem::path(::testing::TempDir()) / "gnuplot_error";
  std::filesystem::create_directories(dir);
  std::string why;
  EXPECT_FALSE(RunGnuplot("plot no_such_function_xyz(x)\n", dir / "bad.png", &why));
  EXPECT_NE(why.find("exited with status"), std::string::npos) << why;
  EXPECT_NE(why.find("no_such_function_xyz"), std::string::npos) << why;  // gnuplot's own message
}

// The exploit: an --out with quotes, a separator, $() and a newline
// must give a folder of that exact name with its plots, and no PWNED file.
TEST(GnuplotInjection, HostileOutFolderIsDataForTune) {
  if (!GnuplotAvailable()) GTEST_SKIP() << "gnuplot not installed";
  const std::filesystem::path base = std::filesystem::path(::testing::TempDir()) / "gnuplot_injection";
  std::filesystem::remove_all(base);
  std::filesystem::create_directories(base);
  const std::filesystem::path config = base / "short.yaml";
  std::ofstream(config) << "scenario:\n  duration_s: 2\n";
  const std::filesystem::path out =
      base / "o';system 'touch PWNED';' \"q\" ; $(touch PWNED2) `touch PWNED3` bob's\nrun";
  const std::filesystem::path cwd = std::filesystem::current_path();
  std::filesystem::current_path(base);
  const auto run = sera::testing::SeraArgv({"tune", "--config", config.string(), "--population", "8",
                                            "--generations", "1", "--threads", "1", "--quiet", "--out",
                                            out.string()});
  std::filesystem::current_path(cwd);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_EQ(run.output.find("plots skipped"), std::string::npos) << run.output;
  EXPECT_TRUE(std::filesystem::exists(out / "pareto.png")) << run.output;
  EXPECT_TRUE(std::filesystem::exists(out / "responses.png")) << run.output;
  for (const char* marker : {"PWNED", "PWNED2", "PWNED3"}) {
    EXPECT_FALSE(std::filesystem::exists(base / marker)) << marker;
    EXPECT_FALSE(std::filesystem::exists(cwd / marker)) << marker;
  }
  // Nothing but the outputs and the config in the base folder.
  int entries = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(base)) ++entries;
  EXPECT_EQ(entries, 2);
}

TEST(GnuplotInjection, HostileMazeFileNameIsDataForResetSweep) {
  if (!GnuplotAvailable()) GTEST_SKIP() << "gnuplot not installed";
  const std::filesystem::path base = std::filesystem::path(::testing::TempDir()) / "gnuplot_maze_injection";
  std::filesystem::remove_all(base);
  std::filesystem::create_directories(base);
  const std::filesystem::path maze = base / "m';system 'touch PWNED';'.txt";
  std::ofstream(maze) << "S.G\n";
  const std::filesystem::path cwd = std::filesystem::current_path();
  std::filesystem::current_path(base);
  const auto run = sera::testing::SeraArgv({"learn", "reset-sweep", "--env", maze.string(), "--runs", "2",
                                            "--recovery-limits", "1", "--step-limits", "50", "--max-episodes",
                                            "20", "--out", (base / "o'x").string()});
  std::filesystem::current_path(cwd);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_TRUE(std::filesystem::exists(base / "o'x" / "sweep.png")) << run.output;
  EXPECT_FALSE(std::filesystem::exists(base / "PWNED"));
}

}  // namespace
