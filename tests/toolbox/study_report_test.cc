// What a study's report decides, on hand-made results: the one hypervolume
// reference shared by every group, the method picked in each group (or
// "cannot tell"), and the p-value sentence against the test table.
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "tests/toolbox/study_fixture.h"
#include "sera/toolbox/io/atomic_file.h"
#include "sera/toolbox/study/study_aggregate.h"
#include "sera/toolbox/study/study_pick.h"
#include "sera/toolbox/study/study_runner.h"
#include "sera/toolbox/study/study_summary.h"

namespace sera::toolbox {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

// Each case's front (2 x K objectives "g1", "g2") from a function of the case.
class FrontRunner final : public CaseRunner {
 public:
  explicit FrontRunner(std::function<Eigen::MatrixXd(const StudyCase&)> front) : front_(std::move(front)) {}
  CaseOutcome Run(const Study&, const StudyCase& c, const fs::path&, int, const std::atomic<bool>*) override {
    CaseOutcome o;
    o.objective_names = {"g1", "g2"};
    o.front = front_(c);
    o.evaluations = 10;
    return o;
  }

 private:
  std::function<Eigen::MatrixXd(const StudyCase&)> front_;
};

fs::path RunFakeStudy(const Study& study, const std::string& name, CaseRunner& runner) {
  return test_fixtures::RunStudyWith(study, "sera_study_report_" + name, runner);
}

Eigen::MatrixXd Points(std::initializer_list<std::pair<double, double>> points) {
  Eigen::MatrixXd f(2, points.size());
  int k = 0;
  for (const auto& [a, b] : points) f.col(k++) << a, b;
  return f;
}

// Two groups whose fronts have one shape, group 0's dominating group 1's.
// Normalised per group, both would score alike; on one reference the
// dominating group must score higher, by the hand-computed volumes.
TEST(StudyReference, OneReferenceForEveryGroupRanksADominatingGroupHigher) {
  const Study study = ParseStudy(R"(
name: two_groups
grid: {payload_kg: [0, 0.2]}
methods:
  - {nsga2: {label: a, population: 4, generations: 1}}
seeds: [1, 2]
)", ".", "fake.yaml");
  FrontRunner runner([](const StudyCase& c) {
    return c.group == 0 ? Points({{1, 2}, {2, 1}}) : Points({{2, 3}, {3, 2}});
  });
  const fs::path out = RunFakeStudy(study, "reference", runner);
  const std::vector<CaseIndicators> ind = ComputeIndicators(study, out);
  const std::vector<StudyReference> references = StudyReferences(study, ind);
  ASSERT_EQ(references.size(), 1u);
  // Over both pooled fronts: ideal (1, 1), nadir (3, 3); the reference point
  // 1 + 1.1 * 2 = 3.2 in each objective.
  EXPECT_EQ(references[0].ideal, Eigen::Vector2d(1, 1));
  EXPECT_EQ(references[0].nadir, Eigen::Vector2d(3, 3));
  EXPECT_NEAR(references[0].Point()[0], 3.2, 1e-12);
  // Group 0 normalised: (0, 0.5), (0.5, 0) against (1.1, 1.1):
  // 2 * 1.1 * 0.6 - 0.6^2 = 0.96. Group 1: (0.5, 1), (1, 0.5):
  // 2 * 0.6 * 0.1 - 0.1^2 = 0.11.
  for (size_t i = 0; i < study.cases.size(); ++i)
    EXPECT_NEAR(ind[i].hypervolume, study.cases[i].group == 0 ? 0.96 : 0.11, 1e-12) << study.cases[i].id;
  AggregateStudy(study, out);
  const std::string report = ReadWholeFile(out / "report.md");
  EXPECT_THAT(report, HasSubstr("one reference for the whole study"));
  EXPECT_THAT(report, HasSubstr("| g1 | 1 | 3 | 3.2 |"));
}

// A study whose groups tune different objectives has no common scale: its
// references are one per set, and the trend across groups is not drawn.
TEST(StudyReference, GroupsTuningOtherObjectivesGetTheirOwnReference) {
  const Study study = ParseStudy(R"(
name: two_objective_sets
grid: {payload_kg: [0, 0.2]}
methods:
  - {nsga2: {label: a, population: 4, generations: 1}}
seeds: [1]
)", ".", "fake.yaml");
  class Runner final : public CaseRunner {
   public:
    CaseOutcome Run(const Study&, const StudyCase& c, const fs::path&, int, const std::atomic<bool>*) override {
      CaseOutcome o;
      o.objective_names = c.group == 0 ? std::vector<std::string>{"g1", "g2"} : std::vector<std::string>{"tracking", "smoothness"};
      o.front = c.group == 0 ? Points({{1, 2}, {2, 1}}) : Points({{20, 30}, {30, 20}});
      return o;
    }
  } runner;
  const fs::path out = RunFakeStudy(study, "two_sets", runner);
  const std::vector<CaseIndicators> ind = ComputeIndicators(study, out);
  EXPECT_EQ(StudyReferences(study, ind).size(), 2u);
  EXPECT_NEAR(ind[0].hypervolume, 2 * 1.1 * 0.1 - 0.01, 1e-12);  // (0, 1), (1, 0): each on its own set's reference
  EXPECT_NEAR(ind[1].hypervolume, ind[0].hypervolume, 1e-12);
  AggregateStudy(study, out);
  EXPECT_FALSE(fs::exists(out / "hypervolume_vs_payload_kg.png"));
  EXPECT_THAT(ReadWholeFile(out / "report.md"), HasSubstr("share no reference"));
}

// Hand-made aggregate results of one group: methods a and b, each case one
// point with the given hypervolume (a case with hypervolume < 0 kept no
// point: it missed a hard goal).
struct HandMade {
  Study study;
  std::vector<CaseIndicators> indicators;
  StudyTables tables;
};

HandMade MakeResults(const std::string& seeds, const std::vector<double>& hv_a, const std::vector<double>& hv_b) {
  HandMade h;
  h.study = ParseStudy("name: pick\nmethods:\n  - {nsga2: {label: a, population: 4, generations: 1}}\n"
                       "  - {nsga2: {label: b, population: 4, generations: 1}}\n  - mpc\nseeds: " + seeds + "\n",
                       ".", "fake.yaml");
  size_t a = 0, b = 0;
  for (const StudyCase& c : h.study.cases) {
    CaseIndicators x;
    x.finished = true;
    x.outcome.objective_names = {"g1", "g2"};
    const std::string& label = h.study.methods[c.method].label;
    // The MPC row: the best point of all, never picked.
    const double hv = label == "a" ? hv_a.at(a++) : label == "b" ? hv_b.at(b++) : 1.2;
    x.outcome.front = hv < 0 ? Eigen::MatrixXd(2, 0) : Points({{1 - hv, 1 - hv}});
    x.hypervolume = std::max(hv, 0.0);
    x.igd = 0.0;
    h.indicators.push_back(x);
  }
  h.tables = SummarizeGroups(h.study, h.indicators, {"g1", "g2"});
  return h;
}

TEST(StudyPick, SignificantLeaderIsPicked) {
  // Every a above every b over 5 seeds: exact two-sided p = 2 / C(10, 5) =
  // 0.0079, one pair in the family, so Holm leaves it below 0.05.
  const HandMade h = MakeResults("[1, 2, 3, 4, 5]", {0.90, 0.91, 0.92, 0.93, 0.94}, {0.5, 0.6, 0.7, 0.8, 0.85});
  const std::vector<GroupPick> picks = PickMethods(h.study, h.indicators, h.tables);
  ASSERT_EQ(picks.size(), 1u);
  EXPECT_EQ(picks[0].verdict, PickVerdict::kPick);
  ASSERT_GE(picks[0].method, 0);
  EXPECT_EQ(h.study.methods[picks[0].method].label, "a");
  EXPECT_THAT(picks[0].reason, HasSubstr("the highest median hypervolume, 0.92, significantly above b's 0.7 "
                                          "(Holm-corrected Wilcoxon p = 0.007937)"));
  EXPECT_THAT(picks[0].reason, HasSubstr("(a 5 of 5, b 5 of 5)"));
}

TEST(StudyPick, NoSignificantDifferenceCannotTell) {
  // The same order over 3 seeds: p = 2 / C(6, 3) = 0.1, the smallest 3 runs allow.
  HandMade h = MakeResults("[1, 2, 3]", {0.90, 0.91, 0.92}, {0.5, 0.6, 0.7});
  GroupPick pick = PickMethods(h.study, h.indicators, h.tables)[0];
  EXPECT_EQ(pick.verdict, PickVerdict::kCannotTell);
  EXPECT_EQ(h.study.methods[pick.method].label, "a");  // the leader, named but not picked
  EXPECT_THAT(pick.reason, HasSubstr("not significant (Holm-corrected Wilcoxon p = 0.1)"));
  EXPECT_THAT(pick.reason, HasSubstr("more seeds are needed"));
  // Interleaved over 5 seeds: a's median leads (0.7 against 0.65), U = 15 of 25.
  h = MakeResults("[1, 2, 3, 4, 5]", {0.5, 0.7, 0.9, 0.6, 0.8}, {0.55, 0.65, 0.75, 0.85, 0.45});
  pick = PickMethods(h.study, h.indicators, h.tables)[0];
  EXPECT_EQ(pick.verdict, PickVerdict::kCannotTell);
  EXPECT_THAT(pick.reason, HasSubstr("not significant"));
  EXPECT_THAT(pick.reason, Not(HasSubstr("more seeds")));  // 5 runs a side could have shown it
}

TEST(StudyPick, HardGoalsComeFirst) {
  // a keeps a point in 1 of 3 runs only: b is the pick without a test.
  HandMade h = MakeResults("[1, 2, 3]", {-1, 0.99, -1}, {0.5, 0.6, 0.7});
  GroupPick pick = PickMethods(h.study, h.indicators, h.tables)[0];
  EXPECT_EQ(pick.verdict, PickVerdict::kPick);
  EXPECT_EQ(h.study.methods[pick.method].label, "b");
  EXPECT_THAT(pick.reason, HasSubstr("the only tuner"));
  EXPECT_THAT(pick.reason, HasSubstr("a 1 of 3, b 3 of 3"));
  // Neither in most runs: no pick, whatever the MPC row scores.
  h = MakeResults("[1, 2, 3]", {-1, 0.99, -1}, {-1, -1, 0.7});
  pick = PickMethods(h.study, h.indicators, h.tables)[0];
  EXPECT_EQ(pick.verdict, PickVerdict::kNone);
  EXPECT_EQ(pick.method, -1);
}

// The report's p cells (column 6 of the tests table) and the floor its
// sentence states, read back from report.md.
std::vector<double> ReportedPValues(const std::string& report, double* floor) {
  const std::string lead = "the smallest p an exact test can give is ";
  const size_t at = report.find(lead);
  *floor = at == std::string::npos ? -1 : std::stod(report.substr(at + lead.size()));
  std::vector<double> p;
  std::istringstream lines(report.substr(report.find("## Wilcoxon")));
  for (std::string line; std::getline(lines, line) && line.rfind("## MPC", 0) != 0;) {
    if (line.rfind("| base |", 0) != 0) continue;
    std::vector<std::string> cells;
    std::istringstream c(line);
    for (std::string cell; std::getline(c, cell, '|');) cells.push_back(cell);
    p.push_back(std::stod(cells.at(6)));
  }
  return p;
}

TEST(StudyReport, PValueSentenceAgreesWithTheTable) {
  for (const char* seeds : {"[1, 2, 3]", "[1, 2, 3, 4, 5]"}) {
    const Study study = ParseStudy(std::string("name: p_text\nmethods:\n  - {nsga2: {label: a, population: 4, generations: 1}}\n"
                                               "  - {nsga2: {label: b, population: 4, generations: 1}}\nseeds: ") +
                                       seeds + "\n",
                                   ".", "fake.yaml");
    // Every a point dominates every b point: the largest U a sample size allows.
    FrontRunner runner([](const StudyCase& c) {
      const double s = 0.01 * static_cast<double>(c.seed);
      return c.method == 0 ? Points({{0.2 - s, 0.2 - s}}) : Points({{0.6 + s, 0.6 + s}});
    });
    const fs::path out = RunFakeStudy(study, std::string("p_text_") + (seeds[8] ? "5" : "3"), runner);
    AggregateStudy(study, out);
    const std::string report = ReadWholeFile(out / "report.md");
    double floor = 0;
    const std::vector<double> p = ReportedPValues(report, &floor);
    ASSERT_EQ(p.size(), 2u) << report;  // hypervolume and IGD
    const bool three = std::string(seeds) == "[1, 2, 3]";
    EXPECT_NEAR(floor, three ? 0.1 : 2.0 / 252, 1e-4) << report;
    for (double v : p) EXPECT_GE(v, floor - 1e-4) << report;
    EXPECT_EQ(report.find("no difference can be significant") != std::string::npos, three) << report;
    // With 5 seeds a separates from b: the pick follows the table.
    if (!three) EXPECT_THAT(report, HasSubstr("| base | **a** |"));
    else EXPECT_THAT(report, HasSubstr("| base | cannot tell |"));
  }
}

}  // namespace
}  // namespace sera::toolbox
