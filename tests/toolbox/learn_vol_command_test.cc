// `sera learn vol`, `vol-sweep` and `vol-estimate` end to end, through the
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



std::filesystem::path VolTempDir(const std::string& name) { return sera::testing::FreshDir("sera_vol_test_" + name); }


int VolLines(const std::string& text) {
  int n = 0;
  for (char c : text) n += c == '\n';
  return n;
}


TEST(LearnVol, PrintsTheTable31LayoutAndWritesResults) {
  const std::filesystem::path out = VolTempDir("vol");
  const sera::testing::CliRun r = Sera("learn vol --runs 3 --steps 15 --model mle --seed 2 --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* row : {"always learning", "no learning", "optimistic, MLE", "realistic, MLE",
                          "pessimistic, MLE"}) {
    EXPECT_THAT(r.output, HasSubstr(row));
  }
  EXPECT_THAT(r.output, HasSubstr("decisions to learn"));
  EXPECT_THAT(r.output, HasSubstr("decision accuracy"));
  // The label definition is stated.
  EXPECT_THAT(r.output, HasSubstr("makes the current policy's return lower than the best"));
  const nlohmann::json json = nlohmann::json::parse(sera::testing::ReadText(out / "results.json"));
  ASSERT_EQ(json["rows"].size(), 5u);
  EXPECT_EQ(json["settings"]["steps"], 15);
  EXPECT_EQ(json["settings"]["runs"], 3);
  EXPECT_EQ(json["rows"][0]["strategy"], "always");
  EXPECT_DOUBLE_EQ(json["rows"][0]["decisions_to_learn"]["mean"].get<double>(), 15.0);
  EXPECT_DOUBLE_EQ(json["rows"][1]["decisions_to_learn"]["mean"].get<double>(), 0.0);
  EXPECT_TRUE(json["labels"].contains("decision_accuracy"));
  EXPECT_EQ(VolLines(sera::testing::ReadText(out / "runs.csv")), 1 + 5 * 3);
  EXPECT_EQ(VolLines(sera::testing::ReadText(out / "timeline.csv")), 1 + 5 * 15);  // run 0 of every row
  if (sera::testing::GnuplotInstalled()) {
    EXPECT_GT(std::filesystem::file_size(out / "timeline.png"), 1000u);
  } else {
    EXPECT_THAT(r.output, HasSubstr("timeline.png not drawn"));
  }
}

TEST(LearnVol, SameSeedSameOutputWhateverTheThreads) {
  const std::filesystem::path a = VolTempDir("threads1"), b = VolTempDir("threads2");
  const std::string args = "learn vol --runs 3 --steps 12 --model nn --strategy realistic --seed 4 ";
  const sera::testing::CliRun one = Sera(args + "--threads 1 --out " + a.string());
  const sera::testing::CliRun two = Sera(args + "--threads 2 --out " + b.string());
  ASSERT_EQ(one.exit_code, 0) << one.output;
  ASSERT_EQ(two.exit_code, 0) << two.output;
  EXPECT_EQ(sera::testing::ReadText(a / "runs.csv"), sera::testing::ReadText(b / "runs.csv"));
  EXPECT_EQ(sera::testing::ReadText(a / "timeline.csv"), sera::testing::ReadText(b / "timeline.csv"));
  EXPECT_THAT(one.output, HasSubstr("realistic, NN (K=4)"));
}

// Each option changes the outcome, not only the echo: the same seeded
// experiment run with and without it must differ where the option acts.
TEST(LearnVol, OptionsTakeEffect) {
  const std::string base = "learn vol --runs 2 --steps 10 --strategy always --model mle --seed 3";
  auto run = [&](const std::string& name, const std::string& extra) {
    const std::filesystem::path out = VolTempDir("options_" + name);
    const sera::testing::CliRun r = Sera(base + " " + extra + " --out " + out.string());
    EXPECT_EQ(r.exit_code, 0) << r.output;
    return nlohmann::json::parse(sera::testing::ReadText(out / "results.json"))["rows"][0];
  };
  const nlohmann::json reference = run("reference", "--pe 0.5");
  auto learning_episodes = [](const nlohmann::json& row) { return row["learning_episodes"]["mean"].get<double>(); };
  EXPECT_EQ(learning_episodes(run("reference_again", "--pe 0.5")), learning_episodes(reference));  // seeded: repeatable
  // Exploration 0.3 instead of 0.1: the learning phases take other episode counts.
  EXPECT_NE(learning_episodes(run("epsilon", "--pe 0.5 --epsilon 0.3")), learning_episodes(reference));
  // A phase ends after 3 converged episodes instead of 10: fewer episodes.
  EXPECT_LT(learning_episodes(run("window", "--pe 0.5 --converge-window 3")), learning_episodes(reference));
  // Fresh Q-tables relearn from nothing each time: more episodes than warm starts.
  EXPECT_GT(learning_episodes(run("fresh", "--pe 0.5 --relearn fresh")), learning_episodes(reference));
  // p_e 0: nothing ever changes, so learning is never needed.
  const nlohmann::json still = run("pe0", "--pe 0");
  EXPECT_DOUBLE_EQ(still["needed_steps"]["mean"].get<double>(), 0.0);
  EXPECT_GT(reference["needed_steps"]["mean"].get<double>(), 0.0);
}

TEST(LearnVol, BadInputIsRejectedByName) {
  sera::testing::CliRun r = Sera("learn vol --pe 1.5");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.output, HasSubstr("--pe"));
  r = Sera("learn vol --model svm");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.output, HasSubstr("--model"));
  r = Sera("learn vol --strategy sometimes");
  EXPECT_EQ(r.exit_code, 2);
  r = Sera("learn vol --converge-window 20 --max-learning-episodes 10");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.output, HasSubstr("--converge-window"));
  r = Sera("learn vol --nn-replay 0");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.output, HasSubstr("--nn-replay"));
  // NaN passes a range check; the settings catch it, under the option's name.
  r = Sera("learn vol --runs 1 --steps 2 --safety nan --out " + VolTempDir("nan").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.output, HasSubstr("--safety"));
  r = Sera("learn vol-sweep --pe nan --out " + VolTempDir("nan").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.output, HasSubstr("--pe"));
  r = Sera("learn vol-estimate --episodes 0");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.output, HasSubstr("--episodes"));
}

TEST(LearnVolSweep, WritesFigures35And36) {
  const std::filesystem::path out = VolTempDir("sweep");
  const sera::testing::CliRun r = Sera("learn vol-sweep --runs 2 --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("Figure 3.5"));
  EXPECT_THAT(r.output, HasSubstr("Figure 3.6"));
  // The p_e sweep at ε 0.1: optimistic learns from 0.1 on, pessimistic never.
  EXPECT_THAT(r.output,
              HasSubstr("optimistic decision      0.00   1.00   1.00   1.00   1.00   1.00   1.00"));
  EXPECT_THAT(r.output,
              HasSubstr("pessimistic decision     0.00   0.00   0.00   0.00   0.00   0.00   0.00"));
  const std::string csv = sera::testing::ReadText(out / "sweep.csv");
  EXPECT_EQ(VolLines(csv), 1 + 2 * 3 * 11);  // header, 2 sweeps x 3 forms x 11 values
  EXPECT_THAT(csv, HasSubstr("pe,0.3,0.1,realistic,2,"));
  // Last: without gnuplot the test reports itself skipped, not passed.
  if (!sera::testing::GnuplotInstalled()) GTEST_SKIP() << "gnuplot not installed: the plots are not checked";
  EXPECT_TRUE(std::filesystem::exists(out / "sweep_pe.png"));
  EXPECT_TRUE(std::filesystem::exists(out / "sweep_epsilon.png"));
}

// Figure 3.6 (p_e 0.1): the optimistic strategy learns for ε 0 … 0.7 and
// stops at 0.8, where the single-action cost 0.25·0.8 ties the gain 0.2.
// The default (strictly above ε_safety, the seed's conclusion) stops there;
// eq. (3.5)'s ">=" learns on the tie.
TEST(LearnVolSweep, TheDefaultReproducesFigure36AndEq35LearnsOnItsTie) {
  const sera::testing::CliRun seed_reading = Sera("learn vol-sweep --runs 1 --out " + VolTempDir("fig36").string());
  ASSERT_EQ(seed_reading.exit_code, 0) << seed_reading.output;
  const std::string fig36 = seed_reading.output.substr(seed_reading.output.find("Figure 3.6"));
  EXPECT_THAT(fig36, HasSubstr("optimistic cost         0.000 -0.025 -0.050 -0.075 -0.100 -0.125 -0.150 -0.175 -0.200"));
  EXPECT_THAT(fig36, HasSubstr("optimistic decision      1.00   1.00   1.00   1.00   1.00   1.00   1.00   1.00   0.00   0.00   0.00"));
  const sera::testing::CliRun eq35 =
      Sera("learn vol-sweep --runs 1 --net-gain-rule at-least --out " + VolTempDir("fig36eq").string());
  ASSERT_EQ(eq35.exit_code, 0) << eq35.output;
  EXPECT_THAT(eq35.output.substr(eq35.output.find("Figure 3.6")),
              HasSubstr("optimistic decision      1.00   1.00   1.00   1.00   1.00   1.00   1.00   1.00   1.00   0.00   0.00"));
  EXPECT_EQ(Sera("learn vol-sweep --runs 1 --net-gain-rule greater --out " + VolTempDir("fig36bad").string()).exit_code, 2);
}

// The estimator takes K from --replays and decides nothing: the decision
// options are refused there, never accepted and ignored.
TEST(LearnVolEstimate, RefusesOptionsThatWouldDoNothing) {
  for (const char* option : {"--nn-replay 2", "--dangerous-share single"}) {
    const sera::testing::CliRun r = Sera(std::string("learn vol-estimate --episodes 3 --runs 1 ") + option);
    EXPECT_EQ(r.exit_code, 2) << option << "\n" << r.output;
  }
  EXPECT_EQ(Sera("learn vol --help").output.find("--nn-replay") != std::string::npos, true);
}

TEST(LearnVolEstimate, WritesFigure33) {
  const std::filesystem::path out = VolTempDir("estimate");
  const sera::testing::CliRun r =
      Sera("learn vol-estimate --episodes 12 --runs 3 --replays 1 4 --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* name : {"MLE", "NN K=1", "NN K=4", "Bayes"}) EXPECT_THAT(r.output, HasSubstr(name));
  const std::string csv = sera::testing::ReadText(out / "estimate.csv");
  EXPECT_EQ(VolLines(csv), 1 + 4 * 12);
  // After one observation MLE is 0 or 1 and Bayes (1 + c) / 3.
  std::istringstream rows(csv);
  std::string line;
  std::getline(rows, line);
  bool saw_mle = false;
  while (std::getline(rows, line)) {
    if (line.rfind("MLE,1,", 0) == 0) {
      saw_mle = true;
      const std::string run0 = line.substr(line.rfind(',') + 1);
      EXPECT_TRUE(run0 == "0" || run0 == "1") << line;
    }
    if (line.rfind("Bayes,1,", 0) == 0) {
      const double run0 = std::stod(line.substr(line.rfind(',') + 1));
      EXPECT_TRUE(std::abs(run0 - 1.0 / 3) < 1e-12 || std::abs(run0 - 2.0 / 3) < 1e-12) << line;
    }
  }
  EXPECT_TRUE(saw_mle);
  if (!sera::testing::GnuplotInstalled()) GTEST_SKIP() << "gnuplot not installed: the plot is not checked";
  EXPECT_TRUE(std::filesystem::exists(out / "estimate.png"));
}

}  // namespace
