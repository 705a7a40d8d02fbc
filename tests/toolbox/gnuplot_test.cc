// No user text becomes gnuplot code: GnuplotString round-trips any bytes
// through gnuplot itself, and a hostile --out reaches the plots as data.
#include "sera/toolbox/io/gnuplot.h"

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tests/common/cli_run.h"
#include "tests/common/test_files.h"

namespace {

using sera::testing::ReadText;

using sera::toolbox::GnuplotAvailable;
using sera::toolbox::GnuplotDataLabel;
using sera::toolbox::GnuplotString;
using sera::toolbox::GnuplotPath;
using sera::toolbox::GnuplotSession;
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

std::filesystem::path FreshDir(const std::string& name) {
  const std::filesystem::path dir = std::filesystem::path(::testing::TempDir()) / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

std::string Picture(const std::filesystem::path& png, const std::string& body) {
  return "set terminal pngcairo size 320,240 font ',10'\nset output " + GnuplotPath(png) + "\n" + body;
}

// Scripts that leave state behind (a log axis, no key, a multiplot, a
// datablock, a variable) and one that relies on gnuplot's defaults after
// them: through one process, each picture is the one a gnuplot of its own
// draws, byte for byte (so every draw starts from the defaults).
TEST(GnuplotSession, DrawsTheSamePicturesAsAGnuplotOfTheirOwn) {
  if (!GnuplotAvailable()) GTEST_SKIP() << "gnuplot not installed";
  const std::filesystem::path dir = FreshDir("gnuplot_session_same");
  const std::vector<std::string> bodies = {
      "set logscale y\nunset key\nset grid\nc = 3\n$d << EOD\n1 2\n2 8\n3 5\nEOD\nplot $d using 1:2 with lines\n",
      "set multiplot layout 1,2\nset title 'left'\nplot sin(x)\nset title 'right'\nplot cos(x)\nunset multiplot\n",
      "plot x**2 title 'defaults', 1 title 'one'\n",
  };
  GnuplotSession session;
  ASSERT_TRUE(session.running());
  for (size_t k = 0; k < bodies.size(); ++k) {
    const std::filesystem::path own = dir / ("own" + std::to_string(k) + ".png");
    const std::filesystem::path shared = dir / ("shared" + std::to_string(k) + ".png");
    std::string why;
    ASSERT_TRUE(RunGnuplot(Picture(own, bodies[k]), own, &why)) << why;
    ASSERT_TRUE(session.Draw(Picture(shared, bodies[k]), shared, &why)) << why;
    EXPECT_EQ(ReadText(shared), ReadText(own)) << "picture " << k;
    EXPECT_EQ(ReadText(dir / ("shared" + std::to_string(k) + ".gp")), Picture(shared, bodies[k]));
  }
  EXPECT_TRUE(session.running());
}

// A failing command fails that draw, with gnuplot's message; the process
// goes on, and so does a draw after one that failed inside a multiplot or
// sent `print` to a file.
TEST(GnuplotSession, AFailingCommandFailsItsDrawOnly) {
  if (!GnuplotAvailable()) GTEST_SKIP() << "gnuplot not installed";
  const std::filesystem::path dir = FreshDir("gnuplot_session_error");
  GnuplotSession session;
  std::string why;
  EXPECT_FALSE(session.Draw(Picture(dir / "bad.png", "plot no_such_function_xyz(x)\n"), dir / "bad.png", &why));
  EXPECT_NE(why.find("gnuplot failed on"), std::string::npos) << why;
  EXPECT_NE(why.find("no_such_function_xyz"), std::string::npos) << why;  // gnuplot's own message
  EXPECT_FALSE(session.Draw(Picture(dir / "mid.png", "set multiplot layout 2,1\nplot x\nplot no_such_thing(x)\n"),
                            dir / "mid.png", &why));
  EXPECT_TRUE(session.Draw(Picture(dir / "print.png", "set print " + GnuplotPath(dir / "said.txt") +
                                                          "\nprint 'said'\nplot x\n"),
                           dir / "print.png", &why))
      << why;
  EXPECT_EQ(ReadText(dir / "said.txt"), "said\n");
  const std::filesystem::path good = dir / "good.png", own = dir / "own.png";
  ASSERT_TRUE(session.Draw(Picture(good, "plot x title 'after'\n"), good, &why)) << why;
  ASSERT_TRUE(RunGnuplot(Picture(own, "plot x title 'after'\n"), own, &why)) << why;
  EXPECT_EQ(ReadText(good), ReadText(own));
  EXPECT_TRUE(session.running());
}

// What gnuplot warns while it succeeds comes back, as from RunGnuplot; its
// warm-up says nothing into the first draw's messages.
TEST(GnuplotSession, ReturnsADrawsWarningsAndOnlyThose) {
  if (!GnuplotAvailable()) GTEST_SKIP() << "gnuplot not installed";
  const std::filesystem::path dir = FreshDir("gnuplot_session_warnings");
  GnuplotSession session;
  std::string why = "not set";
  ASSERT_TRUE(session.Draw(Picture(dir / "quiet.png", "plot x\n"), dir / "quiet.png", &why));
  EXPECT_EQ(why, "");
  ASSERT_TRUE(session.Draw(Picture(dir / "warn.png", "$e << EOD\nEOD\nplot x, $e using 1:2\n"), dir / "warn.png", &why));
  EXPECT_NE(why.find("no valid points"), std::string::npos) << why;
}

// A process that ended (here the script itself ends it: `exit gnuplot`; a
// plain `exit` only ends the loaded file) is no failure of
// later draws: they run a gnuplot of their own.
TEST(GnuplotSession, AfterItsProcessEndsDrawsRunAGnuplotOfTheirOwn) {
  if (!GnuplotAvailable()) GTEST_SKIP() << "gnuplot not installed";
  const std::filesystem::path dir = FreshDir("gnuplot_session_ended");
  GnuplotSession session;
  std::string why;
  session.Draw(Picture(dir / "exit.png", "exit gnuplot\n"), dir / "exit.png", &why);
  EXPECT_FALSE(session.running());
  const std::filesystem::path after = dir / "after.png", own = dir / "own.png";
  ASSERT_TRUE(session.Draw(Picture(after, "plot x\n"), after, &why)) << why;
  ASSERT_TRUE(RunGnuplot(Picture(own, "plot x\n"), own, &why)) << why;
  EXPECT_EQ(ReadText(after), ReadText(own));
}

// The file names a session loads are data: hostile folder names (quotes, a
// separator, $(), backquotes, a newline, a leading '|' or '<') give their
// pictures, and no command runs.
TEST(GnuplotInjection, HostileNamesAreDataForASession) {
  if (!GnuplotAvailable()) GTEST_SKIP() << "gnuplot not installed";
  const std::filesystem::path base = FreshDir("gnuplot_session_injection");
  const std::filesystem::path cwd = std::filesystem::current_path();
  std::filesystem::current_path(base);
  GnuplotSession session;
  int k = 0;
  for (const char* name : {"o';system 'touch PWNED_S1';'", "$(touch PWNED_S2) `touch PWNED_S3`", "|touch PWNED_S4",
                           "<touch PWNED_S5", "a\nb; system(\"touch PWNED_S6\")"}) {
    const std::filesystem::path folder = name;  // relative: made absolute by GnuplotPath
    std::filesystem::create_directories(folder);
    const std::filesystem::path png = folder / ("p" + std::to_string(k++) + ".png");
    std::string why;
    EXPECT_TRUE(session.Draw("set terminal pngcairo size 64,64\nset output " + GnuplotPath(png) + "\nplot x\n", png,
                             &why))
        << name << ": " << why;
    EXPECT_TRUE(std::filesystem::exists(png)) << name;
  }
  std::filesystem::current_path(cwd);
  for (const char* marker : {"PWNED_S1", "PWNED_S2", "PWNED_S3", "PWNED_S4", "PWNED_S5", "PWNED_S6"}) {
    EXPECT_FALSE(std::filesystem::exists(base / marker)) << marker;
    EXPECT_FALSE(std::filesystem::exists(cwd / marker)) << marker;
  }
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
