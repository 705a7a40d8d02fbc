// The verdict of `sera compare --seeds K` on hand-made runs: the expected
// p-values, Holm adjustments and effect sizes are worked out by hand from
// the exact rank-sum distribution (two samples of n with no overlap: the
// two-sided p is 2 / C(2n, n)), not read from the code under test.
#include "sera/toolbox/study/compare_verdict.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace sera::toolbox {
namespace {

CompareRun VerdictRun(const std::string& method, std::uint64_t seed, std::vector<double> soft, bool met = true) {
  CompareRun r;
  r.method = method;
  r.seeded = true;
  r.seed = seed;
  r.flies = true;
  r.meets_hard_goals = met;
  if (!met) r.missed.push_back({"settling_time", 1.4, "settling: link 1 settles at 14 s > 10 s"});
  r.soft = std::move(soft);
  return r;
}

const CriterionVerdict& VerdictCriterion(const CompareVerdict& v, const std::string& name) {
  for (const CriterionVerdict& c : v.criteria)
    if (c.criterion == name) return c;
  throw std::runtime_error("no criterion " + name);
}

// Three tuners, five seeds each. Tracking: the samples do not overlap, so
// every pair's exact two-sided p is 2 / C(10, 5) = 2 / 252, Holm over the
// three pairs 3 x 2 / 252 = 0.0238 <= 0.05: nsga2 wins with A = 1.
// Smoothness: the samples interleave (medians 7, 8, 9): nothing significant.
TEST(CompareVerdict, OneGoalSignificantAndOneNot) {
  std::vector<CompareRun> runs;
  const std::vector<std::vector<double>> tracking = {{1, 2, 3, 4, 5}, {6, 7, 8, 9, 10}, {11, 12, 13, 14, 15}};
  const std::vector<std::vector<double>> smoothness = {{1, 4, 7, 10, 13}, {2, 5, 8, 11, 14}, {3, 6, 9, 12, 15}};
  const std::vector<std::string> methods = {"nsga2", "nlopt", "ipopt"};
  for (size_t m = 0; m < methods.size(); ++m)
    for (int k = 0; k < 5; ++k) runs.push_back(VerdictRun(methods[m], 1 + k, {tracking[m][k], smoothness[m][k]}));
  CompareRun set4 = VerdictRun("set4", 0, {0.5, 0.5});  // better than all, but a reference row: never ranked
  set4.seeded = false;
  runs.push_back(set4);
  const CompareVerdict v = DecideCompareVerdict(runs, {"tracking", "smoothness"});
  EXPECT_EQ(v.seeds, 5);
  EXPECT_EQ(v.seeded, methods);
  EXPECT_EQ(v.reference_rows, std::vector<std::string>{"set4"});

  const CriterionVerdict& t = VerdictCriterion(v, "tracking");
  EXPECT_EQ(t.leader, "nsga2");
  EXPECT_EQ(t.winner, "nsga2");
  ASSERT_EQ(t.pairs.size(), 3u);
  for (const VerdictPair& p : t.pairs) {
    EXPECT_NEAR(p.p, 2.0 / 252.0, 1e-12) << p.a << " " << p.b;
    EXPECT_NEAR(p.p_holm, 3.0 * 2.0 / 252.0, 1e-12) << p.a << " " << p.b;
    EXPECT_DOUBLE_EQ(p.effect_a, 1.0) << p.a << " " << p.b;  // a's runs all smaller (better) than b's
  }
  EXPECT_NE(t.text.find("nsga2 wins"), std::string::npos) << t.text;
  EXPECT_NE(t.text.find("median nsga2 3, nlopt 8, ipopt 13"), std::string::npos) << t.text;

  const CriterionVerdict& s = VerdictCriterion(v, "smoothness");
  EXPECT_EQ(s.leader, "nsga2");
  EXPECT_TRUE(s.winner.empty());
  EXPECT_NE(s.text.find("no difference is significant at this number of seeds"), std::string::npos) << s.text;
  for (const VerdictPair& p : s.pairs) EXPECT_GT(p.p_holm, 0.05) << p.a << " " << p.b;

  // Every run met every hard goal: a tie, no leader.
  const CriterionVerdict& h = VerdictCriterion(v, "hard_goals_met");
  EXPECT_TRUE(h.leader.empty());
  EXPECT_TRUE(h.winner.empty());
}

// A run that misses a hard goal is worse on every soft goal than any run
// that meets them all, however good its value: 4 seeds, no overlap, the one
// pair's exact p is 2 / C(8, 4) = 2 / 70 = 0.0286 <= 0.05.
TEST(CompareVerdict, AMissedHardGoalNeverWins) {
  std::vector<CompareRun> runs;
  for (int k = 0; k < 4; ++k) runs.push_back(VerdictRun("nsga2", 1 + k, {5.0}));
  for (int k = 0; k < 4; ++k) runs.push_back(VerdictRun("nlopt", 1 + k, {1.0}, false));
  const CompareVerdict v = DecideCompareVerdict(runs, {"tracking"});
  const CriterionVerdict& t = VerdictCriterion(v, "tracking");
  EXPECT_EQ(t.winner, "nsga2");
  ASSERT_EQ(t.pairs.size(), 1u);
  EXPECT_NEAR(t.pairs[0].p_holm, 2.0 / 70.0, 1e-12);
  EXPECT_NE(t.text.find("nlopt missed"), std::string::npos) << t.text;
  const CriterionVerdict& h = VerdictCriterion(v, "hard_goals_met");
  EXPECT_EQ(h.winner, "nsga2");
  EXPECT_DOUBLE_EQ(h.pairs[0].effect_a, 1.0);
  const nlohmann::json j = CompareVerdictJson(v);
  EXPECT_EQ(j["criteria"][1]["samples"]["nlopt"]["median"], "missed");
  const nlohmann::json run = CompareRunJson(runs.back(), {"tracking"});
  EXPECT_EQ(run["meets_hard_goals"], false);
  EXPECT_EQ(run["missed"][0]["goal"], "settling_time");
  EXPECT_DOUBLE_EQ(run["missed"][0]["normalised"].get<double>(), 1.4);
}

// One seed: no exact two-sided p can fall below 2 / C(2, 1) = 1; the
// verdict says so rather than naming the leader as the winner.
TEST(CompareVerdict, OneSeedCannotTell) {
  const std::vector<CompareRun> runs = {VerdictRun("nsga2", 1, {1.0}), VerdictRun("nlopt", 1, {2.0})};
  const CompareVerdict v = DecideCompareVerdict(runs, {"tracking"});
  const CriterionVerdict& t = VerdictCriterion(v, "tracking");
  EXPECT_EQ(t.leader, "nsga2");
  EXPECT_TRUE(t.winner.empty());
  EXPECT_NE(t.text.find("with 1 seed per method no two-sided p can fall below 1"), std::string::npos) << t.text;
}

TEST(CompareVerdict, RefusesRunsWhoseSoftGoalsDoNotMatch) {
  const std::vector<CompareRun> runs = {VerdictRun("nsga2", 1, {1.0, 2.0})};
  EXPECT_THROW(DecideCompareVerdict(runs, {"tracking"}), std::invalid_argument);
}

// The common reference: ideal (1, 1) and nadir (3, 3) over the pooled
// points (1, 3) and (3, 1); normalised they are (0, 1) and (1, 0), each
// dominating 1.1 x 0.1 = 0.11 of the box up to (1.1, 1.1); a run without a
// point scores 0.
TEST(CompareVerdict, HypervolumesShareOneReference) {
  std::vector<CompareRun> runs = {VerdictRun("nsga2", 1, {1, 3}), VerdictRun("nlopt", 1, {3, 1}), VerdictRun("ipopt", 1, {9, 9}, false)};
  runs[0].front = Eigen::MatrixXd(2, 1);
  runs[0].front << 1, 3;
  runs[1].front = Eigen::MatrixXd(2, 1);
  runs[1].front << 3, 1;
  runs[2].front = Eigen::MatrixXd(2, 0);
  const CommonReference ref = MeasureHypervolumes(runs);
  EXPECT_EQ(ref.ideal, Eigen::Vector2d(1, 1));
  EXPECT_EQ(ref.nadir, Eigen::Vector2d(3, 3));
  EXPECT_TRUE(ref.Point().isApprox(Eigen::Vector2d(3.2, 3.2)));
  EXPECT_NEAR(runs[0].hypervolume, 0.11, 1e-12);
  EXPECT_NEAR(runs[1].hypervolume, 0.11, 1e-12);
  EXPECT_EQ(runs[2].hypervolume, 0.0);
}

}  // namespace
}  // namespace sera::toolbox
