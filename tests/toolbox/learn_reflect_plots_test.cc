// The ch. 2 pictures over every run (toolbox/jobs/learn_reflect_plots.h,
// issue 23 item 6): each CSV from a hand-made study with known numbers, row
// by row (the numbers chosen so that a swapped column changes a row), each
// PNG drawn when gnuplot is installed, and a hostile out folder that stays
// data for gnuplot.
#include "sera/toolbox/jobs/learn_reflect_plots.h"

#include <filesystem>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "sera/toolbox/io/csv_table.h"
#include "tests/common/test_files.h"

namespace sera::toolbox {
namespace {

using sera::testing::FreshDir;
using sera::testing::GnuplotInstalled;
using sera::testing::ReadText;

constexpr double kInf = std::numeric_limits<double>::infinity();

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

// An episode's return here is -100 for a failed episode, else -(its index):
// numbers the test can follow by hand.
learning::LearningCurve Curve(std::vector<char> failed, std::vector<learning::TcCheck> checks) {
  learning::LearningCurve c;
  c.episodes = static_cast<long long>(failed.size());
  for (std::size_t e = 0; e < failed.size(); ++e) c.episode_return.push_back(failed[e] ? -100.0 : -static_cast<double>(e + 1));
  c.episode_failed = std::move(failed);
  c.checks = std::move(checks);
  return c;
}

learning::TaskExecution Flight(double roll_rad, double cog_m, bool crashed, double performance) {
  learning::TaskExecution e;
  e.reading.max_abs_roll_rad = roll_rad;
  e.reading.max_abs_pitch_rad = 0.5 * roll_rad;
  e.reading.cog_change_m = cog_m;
  e.reading.end_effector_change_m = 0.1;
  e.outcome.crashed = crashed;
  e.outcome.performance = performance;
  return e;
}

ReflectCase Case(double alpha, bool is_new, learning::ReflectionStatus status, long long episodes,
                 long long failures, double tc, double tc_before, bool crashed, double performance) {
  ReflectCase c;
  c.report.alpha = alpha;
  c.report.new_situation = is_new;
  c.report.status = status;
  c.report.episodes = episodes;
  c.report.failures = failures;
  c.report.tc = tc;
  c.report.tc_before = tc_before;
  c.report.deployed.outcome.crashed = crashed;
  c.report.deployed.outcome.performance = performance;
  return c;
}

// Two runs over 0.1, 0.2, 0.3 kg with every study the pictures read.
ReflectStudyResult HandStudy() {
  using learning::ReflectionStatus;
  ReflectStudyResult r;
  r.settings.runs = 2;
  r.settings.weights = {0.1, 0.2, 0.3};
  r.settings.reflection.termination.tc_threshold = 0.7;
  r.settings.reflection.termination.tc_threshold_max = 0.95;
  r.settings.reflection.necessity.alpha_threshold = 0.5;
  r.settings.reflection.necessity.cog_change_e_m = 0.15;
  r.settings.strict_cog_change_e_m = 0.05;
  r.learning_checks.assign(2, std::vector<LearningCheck>(3));
  // 0.1 kg: run 0 checks at 2 and 4 (a crash), run 1 at 2, 4 and 6 (its budget is longer).
  r.learning_checks[0][0].curve = Curve({1, 0, 1, 0}, {{2, 0.5}, {4, kInf}});
  r.learning_checks[1][0].curve = Curve({0, 0, 0, 0, 1, 1}, {{2, 0.9}, {4, 0.3}, {6, 0.2}});
  r.learning_checks[0][1].curve = Curve({1, 1}, {{2, 1.0}});
  r.learning_checks[1][1].curve = Curve({0, 1}, {{2, 3.0}});
  r.learning_checks[0][2].curve = Curve({0}, {{1, 0.1}});
  r.learning_checks[1][2].curve = Curve({0}, {{1, 0.1}});
  r.monitor = {{Flight(0.05, 0.01, false, 0.8), Flight(0.2, 0.06, false, 0.3), Flight(0.4, 0.12, true, 0.01)},
               {Flight(0.05, 0.01, false, 0.8), Flight(0.3, 0.08, true, 0.02), Flight(0.5, 0.2, false, 0.1)}};
  r.mission_reflective = {
      {Case(0.2, false, ReflectionStatus::kNotNew, 0, 0, 0.0, 0.4, true, 0.01),
       Case(0.9, true, ReflectionStatus::kFinished, 120, 17, 0.6, 2.0, false, 0.4)},
      {Case(0.3, false, ReflectionStatus::kNotNew, 0, 0, 0.0, 0.5, false, 0.3),
       Case(0.8, true, ReflectionStatus::kUnstable, 300, 41, kInf, 3.0, true, 0.002)}};
  r.mission_always = {
      {Case(0.2, true, ReflectionStatus::kFinished, 50, 7, 0.3, 0.4, false, 0.5),
       Case(0.9, true, ReflectionStatus::kStable, 200, 33, 0.8, 2.0, false, 0.2)},
      {Case(0.3, true, ReflectionStatus::kFinished, 60, 9, 0.35, 0.5, false, 0.45),
       Case(0.8, true, ReflectionStatus::kFinished, 210, 30, 0.5, 3.0, false, 0.35)}};
  return r;
}

TEST(LearningBands, CsvHoldsTheQuartilesSharesAndFailuresOverRuns) {
  const std::filesystem::path out = FreshDir("learning_bands_csv");
  WriteLearningBands(HandStudy(), out);
  const std::vector<std::string> lines = Lines(ReadText(out / "learning_bands.csv"));
  const std::vector<std::string> expected = {
      "weight_kg,episode,runs,tc_median,tc_q25,tc_q75,settled_runs,crashed_runs,failures_mean,failures_sd,"
      "return_median,return_q25,return_q75",
      // TC {0.5, 0.9}: median 0.7, quartiles 0.6, 0.8; 0.5 settles; failures {1, 0};
      // episode 2's returns {-2, -2} (neither run failed it).
      "0.1,2,2,0.7,0.6,0.8,1,0,0.5,0.7071067811865476,-2,-2,-2",
      // TC {0.3, inf}: every quantile above the first order statistic is a crash; failures {2, 0};
      // returns {-4, -4}.
      "0.1,4,2,inf,inf,inf,1,1,1,1.4142135623730951,-4,-4,-4",
      // Only run 1's budget reaches episode 6, which failed: return -100.
      "0.1,6,1,0.2,0.2,0.2,1,0,2,0,-100,-100,-100",
      // Episode 2 failed in both runs: {-100, -100}.
      "0.2,2,2,2,1.5,2.5,0,0,1.5,0.7071067811865476,-100,-100,-100",
      "0.3,1,2,0.1,0.1,0.1,2,0,0,0,-1,-1,-1",
  };
  EXPECT_EQ(lines, expected);
}

TEST(LearningBands, RowsAreThoseOfTheTable) {
  const std::vector<LearningBandRow> rows = TabulateLearningBands(HandStudy());
  ASSERT_EQ(rows.size(), 5u);
  EXPECT_DOUBLE_EQ(rows[0].tc_q25, 0.6);
  EXPECT_DOUBLE_EQ(rows[0].tc_q75, 0.8);
  EXPECT_EQ(rows[1].crashed, 1);
  EXPECT_EQ(rows[2].runs, 1);
}

TEST(AlphaRuns, CsvHoldsEveryRunsAlphaForBothCogChanges) {
  const ReflectStudyResult r = HandStudy();
  const std::filesystem::path out = FreshDir("alpha_runs_csv");
  WriteAlphaRuns(r, out);
  const std::vector<std::string> lines = Lines(ReadText(out / "alpha_runs.csv"));
  ASSERT_EQ(lines.size(), 7u);
  EXPECT_EQ(lines[0], "run,weight_kg,alpha_loose,alpha_strict,monitored_failed");
  // Run-major: run 0's payloads, then run 1's; the strict ΔC_Qe reads more
  // of the same CoG change than the loose one, so the columns differ.
  const int order[6][2] = {{0, 0}, {0, 1}, {0, 2}, {1, 0}, {1, 1}, {1, 2}};
  const char* failed[6] = {"0", "0", "1", "0", "1", "0"};
  for (int k = 0; k < 6; ++k) {
    const auto [run, w] = order[k];
    const double loose = AlphaWith(r.settings, r.monitor[run][w].reading, 0.15);
    const double strict = AlphaWith(r.settings, r.monitor[run][w].reading, 0.05);
    ASSERT_LT(loose, strict) << k;
    EXPECT_EQ(lines[k + 1], std::to_string(run) + "," + FormatDouble(r.settings.weights[w]) + "," +
                                FormatDouble(loose) + "," + FormatDouble(strict) + "," + failed[k])
        << k;
  }
}

TEST(MissionTimeline, CsvHoldsEachStrategyAtEachChangeOfEachRun) {
  const std::filesystem::path out = FreshDir("mission_timeline_csv");
  WriteMissionTimeline(HandStudy(), out);
  const std::vector<std::string> lines = Lines(ReadText(out / "mission_timeline.csv"));
  const std::vector<std::string> expected = {
      "run,change,from_kg,to_kg,strategy,alpha,decision,status,episodes,failures,tc,deployed_failed,"
      "deployed_performance",
      // A kept policy: no learning, its own TC, and its flight crashed.
      "0,1,0.1,0.2,self-reflective,0.2,keep,not-new,0,0,0.4,1,0.01",
      "0,1,0.1,0.2,always,0.2,learn,finished,50,7,0.3,0,0.5",
      "1,1,0.1,0.2,self-reflective,0.3,keep,not-new,0,0,0.5,0,0.3",
      "1,1,0.1,0.2,always,0.3,learn,finished,60,9,0.35,0,0.45",
      "0,2,0.2,0.3,self-reflective,0.9,learn,finished,120,17,0.6,0,0.4",
      "0,2,0.2,0.3,always,0.9,learn,stable-not-finished,200,33,0.8,0,0.2",
      "1,2,0.2,0.3,self-reflective,0.8,learn,unstable,300,41,inf,1,0.002",
      "1,2,0.2,0.3,always,0.8,learn,finished,210,30,0.5,0,0.35",
  };
  EXPECT_EQ(lines, expected);
}

TEST(ReflectPlots, NothingToDrawWritesTheHeaderAndSaysWhy) {
  const std::filesystem::path out = FreshDir("reflect_plots_empty");
  const ReflectStudyResult empty;
  for (const PlotOutcome& p : {WriteLearningBands(empty, out), WriteAlphaRuns(empty, out),
                               WriteMissionTimeline(empty, out)}) {
    EXPECT_FALSE(p.drawn) << p.png;
    EXPECT_FALSE(p.why_not.empty()) << p.png;
    EXPECT_FALSE(std::filesystem::exists(p.png)) << p.png;
  }
  EXPECT_EQ(Lines(ReadText(out / "mission_timeline.csv")).size(), 1u);
}

void ExpectDrawn(const std::filesystem::path& out) {
  const ReflectStudyResult r = HandStudy();
  for (const PlotOutcome& p : {WriteLearningBands(r, out), WriteAlphaRuns(r, out), WriteMissionTimeline(r, out)}) {
    EXPECT_TRUE(p.drawn) << p.png << ": " << p.why_not;
    ASSERT_TRUE(std::filesystem::exists(p.png)) << p.png;
    EXPECT_GT(std::filesystem::file_size(p.png), 1000u) << p.png;
  }
}

TEST(ReflectPlots, EveryPictureIsDrawn) {
  if (!GnuplotInstalled()) GTEST_SKIP() << "gnuplot not installed";
  ExpectDrawn(FreshDir("reflect_plots_drawn"));
}

// Nothing finite on a log axis: TC_th 0, every greedy check crashed, every
// deployed performance 0. The axes still have a range and the pictures draw.
TEST(ReflectPlots, EveryCheckCrashedStillDraws) {
  if (!GnuplotInstalled()) GTEST_SKIP() << "gnuplot not installed";
  ReflectStudyResult r = HandStudy();
  r.settings.reflection.termination.tc_threshold = 0.0;
  for (auto& run : r.learning_checks) {
    for (LearningCheck& c : run) {
      for (learning::TcCheck& h : c.curve.checks) h.tc = kInf;
    }
  }
  for (auto* mission : {&r.mission_reflective, &r.mission_always}) {
    for (auto& run : *mission) {
      for (ReflectCase& c : run) c.report.deployed.outcome.performance = 0.0;
    }
  }
  const std::filesystem::path out = FreshDir("reflect_plots_all_crashed");
  for (const PlotOutcome& p : {WriteLearningBands(r, out), WriteMissionTimeline(r, out)}) {
    EXPECT_TRUE(p.drawn) << p.png << ": " << p.why_not;
  }
  EXPECT_EQ(Lines(ReadText(out / "learning_bands.csv"))[1], "0.1,2,2,inf,inf,inf,0,2,0.5,0.7071067811865476,-2,-2,-2");
}

// An out folder with quotes, a statement separator, shell and gnuplot command
// substitution, a newline, and '|' and '<' (gnuplot's pipes when a file name
// begins with them), given relative so that it begins with '|'.
TEST(ReflectPlots, HostileOutFolderIsData) {
  if (!GnuplotInstalled()) GTEST_SKIP() << "gnuplot not installed";
  const std::filesystem::path base = FreshDir("reflect_plots_hostile");
  const std::string name = "|touch PWNED1; o';system 'touch PWNED2';' \"q\" $(touch PWNED3) `touch PWNED4`\n<x";
  const std::filesystem::path cwd = std::filesystem::current_path();
  std::filesystem::current_path(base);
  std::filesystem::create_directories(name);
  ExpectDrawn(name);
  std::filesystem::current_path(cwd);
  for (const char* marker : {"PWNED1", "PWNED2", "PWNED3", "PWNED4"}) {
    EXPECT_FALSE(std::filesystem::exists(base / marker)) << marker;
    EXPECT_FALSE(std::filesystem::exists(base / name / marker)) << marker;
    EXPECT_FALSE(std::filesystem::exists(cwd / marker)) << marker;
  }
  // The folder holds the three CSVs, the three PNGs and their scripts, nothing else.
  int entries = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(base)) ++entries;
  EXPECT_EQ(entries, 1);
  int files = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(base / name)) ++files;
  EXPECT_EQ(files, 9);
}

}  // namespace
}  // namespace sera::toolbox
