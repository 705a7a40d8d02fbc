// Running and aggregating a study with a fake case runner: folders and
// completion markers, resume skipping, failures recorded, refusal of changed
// cases, indicators against hand computations, order independence.
#include "sera/toolbox/study/study_runner.h"

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "sera/toolbox/io/atomic_file.h"
#include "sera/toolbox/study/study_aggregate.h"

namespace sera::toolbox {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

// Method "a" returns the front {(0, 1), (1, 0)}, method "b" {(0.5, 0.5)}
// shifted by 0.1 per seed above 1; a case id containing fail_on throws,
// one containing stop_on reports an interruption.
class FakeRunner final : public CaseRunner {
 public:
  std::string fail_on = "#", stop_on = "#", empty_on = "#";
  std::vector<std::string> ran;
  CaseOutcome Run(const Study& study, const StudyCase& c, const fs::path& folder, int, const std::atomic<bool>*) override {
    ran.push_back(c.id);
    EXPECT_TRUE(fs::exists(folder / "case.json"));
    EXPECT_TRUE(fs::exists(folder / "config.yaml"));
    if (c.id.find(fail_on) != std::string::npos) throw std::runtime_error("scripted failure");
    CaseOutcome o;
    if (c.id.find(stop_on) != std::string::npos) {
      o.status = "interrupted";
      return o;
    }
    o.objective_names = {"g1", "g2"};
    if (study.methods[c.method].kind == StudyMethodKind::kMpc) {  // one point; misses a hard goal at 0.2 kg
      o.front.resize(2, 1);
      o.front << 0.2, 0.2;
      o.details["hard_goal_violation"] = c.id.find("payload_kg=0.2") != std::string::npos ? 0.5 : 0.0;
      return o;
    }
    if (c.id.find(empty_on) != std::string::npos) {  // no point flies and meets the hard goals
      o.front.resize(2, 0);
      return o;
    }
    const double shift = 0.1 * (static_cast<double>(c.seed) - 1.0);
    if (study.methods[c.method].label == "a") {
      o.front.resize(2, 2);
      o.front << 0 + shift, 1 + shift, 1 + shift, 0 + shift;
    } else {
      o.front.resize(2, 1);
      o.front << 0.5 + shift, 0.5 + shift;
    }
    o.evaluations = 100;
    o.wall_time_s = 1.5;
    return o;
  }
};

const char* kStudy = R"(
name: fake
grid: {payload_kg: [0, 0.2]}
methods:
  - {nsga2: {label: a, population: 4, generations: 1}}
  - {nsga2: {label: b, population: 4, generations: 1}}
seeds: [1, 2, 3]
)";

fs::path AbsentStudyDir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("sera_study_" + name);
  fs::remove_all(dir);
  return dir;
}

StudyRunStats RunCases(const Study& s, const fs::path& out, CaseRunner& runner, CaseScheduler* scheduler = nullptr) {
  StudyRunOptions o;
  o.out = out;
  o.runner = &runner;
  o.scheduler = scheduler;
  return RunStudyCases(s, o);
}

TEST(StudyRunner, WritesCaseFoldersWithMarkerLast) {
  const Study s = ParseStudy(kStudy, ".", "fake.yaml");
  const fs::path out = AbsentStudyDir("folders");
  PrepareStudyFolder(s, out, false);
  FakeRunner runner;
  const StudyRunStats stats = RunCases(s, out, runner);
  EXPECT_EQ(stats.ran, 12);
  for (const auto& c : s.cases) {
    const fs::path dir = out / "cases" / c.id;
    EXPECT_TRUE(fs::exists(dir / "done")) << c.id;
    EXPECT_EQ(ReadWholeFile(dir / "done"), SpecFingerprint(c.spec) + "\n");
    EXPECT_THAT(ReadWholeFile(dir / "config.yaml"), HasSubstr("arm overrides"));
  }
  const CaseOutcome o = ReadCaseOutcome(out, s.cases[0]);
  EXPECT_EQ(o.front.cols(), 2);
  EXPECT_EQ(o.evaluations, 100);
}

TEST(StudyRunner, ResumeSkipsFinishedAndRerunsUnfinished) {
  const Study s = ParseStudy(kStudy, ".", "fake.yaml");
  const fs::path out = AbsentStudyDir("resume");
  PrepareStudyFolder(s, out, false);
  FakeRunner first;
  first.stop_on = "payload_kg=0.2__a__seed=2";  // interrupted in the middle
  const StudyRunStats a = RunCases(s, out, first);
  EXPECT_TRUE(a.stopped);
  EXPECT_EQ(a.ran, 7);
  EXPECT_FALSE(fs::exists(out / "cases" / "payload_kg=0.2__a__seed=2" / "done"));
  // Without --resume the folder is refused; with it only the rest runs.
  EXPECT_THROW(PrepareStudyFolder(s, out, false), std::invalid_argument);
  PrepareStudyFolder(s, out, true);
  FakeRunner second;
  const StudyRunStats b = RunCases(s, out, second);
  EXPECT_EQ(b.skipped, 7);
  EXPECT_EQ(b.ran, 5);
  ASSERT_FALSE(second.ran.empty());
  EXPECT_EQ(second.ran.front(), "payload_kg=0.2__a__seed=2");
  FakeRunner third;
  EXPECT_EQ(RunCases(s, out, third).ran, 0);
  EXPECT_TRUE(third.ran.empty());
}

TEST(StudyRunner, FailedCaseIsRecordedAndTheStudyGoesOn) {
  const Study s = ParseStudy(kStudy, ".", "fake.yaml");
  const fs::path out = AbsentStudyDir("failed");
  PrepareStudyFolder(s, out, false);
  FakeRunner runner;
  runner.fail_on = "payload_kg=0__b__seed=1";
  const StudyRunStats stats = RunCases(s, out, runner);
  EXPECT_EQ(stats.ran, 12);
  EXPECT_EQ(stats.failed, 1);
  const CaseOutcome o = ReadCaseOutcome(out, s.cases[3]);
  EXPECT_EQ(o.status, "failed");
  EXPECT_EQ(o.error, "scripted failure");
  const AggregateResult r = AggregateStudy(s, out);
  EXPECT_EQ(r.failed, 1);
  EXPECT_EQ(r.finished, 11);
  EXPECT_THAT(ReadWholeFile(out / "study.csv"), HasSubstr("failed"));
  EXPECT_THAT(ReadWholeFile(out / "report.md"), HasSubstr("scripted failure"));
}

TEST(StudyRunner, ChangedStudyRefusesTheChangedCasesNamingTheChange) {
  const Study s = ParseStudy(kStudy, ".", "fake.yaml");
  const fs::path out = AbsentStudyDir("changed");
  PrepareStudyFolder(s, out, false);
  FakeRunner runner;
  RunCases(s, out, runner);
  std::string text = kStudy;
  const std::string before = "label: b, population: 4, generations: 1";
  text.replace(text.find(before), before.size(), "label: b, population: 4, generations: 2");
  const Study changed = ParseStudy(text, ".", "fake.yaml");
  try {
    PrepareStudyFolder(changed, out, true);
    FAIL() << "a changed case was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("6 case(s)"));
    EXPECT_THAT(e.what(), HasSubstr("payload_kg=0__b__seed=1"));
    EXPECT_THAT(e.what(), HasSubstr("/method/generations: was 1, now 2"));
    EXPECT_THAT(e.what(), ::testing::Not(HasSubstr("__a__")));
  }
  // Adding a seed leaves the started cases alone: accepted.
  std::string more = kStudy;
  more.replace(more.find("[1, 2, 3]"), 9, "[1, 2, 3, 4]");
  EXPECT_NO_THROW(PrepareStudyFolder(ParseStudy(more, ".", "fake.yaml"), out, true));
}

TEST(StudyAggregate, IndicatorsAgainstHandComputation) {
  const Study s = ParseStudy(kStudy, ".", "fake.yaml");
  const fs::path out = AbsentStudyDir("indicators");
  PrepareStudyFolder(s, out, false);
  FakeRunner runner;
  RunCases(s, out, runner);
  const std::vector<CaseIndicators> ind = ComputeIndicators(s, out);
  // Group payload 0: seed 1 fronts A = {(0,1), (1,0)}, B = {(0.5,0.5)} are the
  // best; seeds 2, 3 are dominated copies. Pooled front {(0,1), (0.5,0.5),
  // (1,0)}: ideal (0,0), nadir (1,1), so normalisation is the identity.
  // HV(A) against (1.1, 1.1) = 0.11 + 0.11 - 0.01 = 0.21, HV(B) = 0.6^2;
  // IGD(A) = (0 + sqrt(0.5) + 0) / 3, IGD(B) = 2 sqrt(0.5) / 3.
  EXPECT_NEAR(ind[0].hypervolume, 0.21, 1e-12);
  EXPECT_NEAR(ind[3].hypervolume, 0.36, 1e-12);
  EXPECT_NEAR(ind[0].igd, std::sqrt(0.5) / 3, 1e-12);
  EXPECT_NEAR(ind[3].igd, 2 * std::sqrt(0.5) / 3, 1e-12);
  // Seed 2 of A: {(0.1,1.1), (1.1,0.1)} touches the reference: HV 0.
  EXPECT_NEAR(ind[1].hypervolume, 0.0, 1e-12);
  // Seed 2 of B: (0.6, 0.6): 0.5^2.
  EXPECT_NEAR(ind[4].hypervolume, 0.25, 1e-12);
  ASSERT_EQ(ind[3].knee.size(), 2);
  EXPECT_DOUBLE_EQ(ind[3].knee[0], 0.5);

  const AggregateResult r = AggregateStudy(s, out);
  EXPECT_EQ(r.finished, 12);
  const std::string summary = ReadWholeFile(out / "summary.csv");
  // B's hypervolumes 0.36, 0.25, 0.16: mean 0.2566..., median 0.25.
  EXPECT_THAT(summary, HasSubstr("payload_kg=0,b,hypervolume,3,0.256666666666666"));
  const std::string tests = ReadWholeFile(out / "tests.csv");
  // Hypervolume: A's 0.21, 0, 0 against B's 0.36, 0.25, 0.16 has a tie:
  // mid-ranks 1.5, 1.5, 4 for A, U = 7 - 6 = 1. Of the C(6, 3) = 20 ways to
  // give A three of the mid-ranks 1.5, 1.5, 3, 4, 5, 6, two have U <= 1
  // (1.5 + 1.5 + 3 and 1.5 + 1.5 + 4), so the exact p = 2 * 2 / 20 = 0.2
  // (the normal approximation would say 0.184, below what 3 seeds allow).
  EXPECT_THAT(tests, HasSubstr("payload_kg=0,hypervolume,a,b,3,3,1,0.2,exact,"));
  // IGD: every A below every B, U = 0, exact two-sided p = 2 / C(6, 3) = 0.1;
  // one pair per family, so Holm leaves it.
  EXPECT_THAT(tests, HasSubstr("payload_kg=0,igd,a,b,3,3,0,0.1,exact,0.1,no difference"));
  EXPECT_TRUE(fs::exists(out / "attainment" / "payload_kg=0__a.csv"));
  EXPECT_THAT(ReadWholeFile(out / "report.md"), HasSubstr("Wilcoxon"));
}

TEST(StudyAggregate, GroupWithoutAnyUsablePointIsReportedNotDropped) {
  const Study s = ParseStudy(kStudy, ".", "fake.yaml");
  const fs::path out = AbsentStudyDir("empty_group");
  PrepareStudyFolder(s, out, false);
  FakeRunner runner;
  runner.empty_on = "payload_kg=0.2";  // every case of the second group
  RunCases(s, out, runner);
  const std::vector<CaseIndicators> ind = ComputeIndicators(s, out);
  for (size_t i = 0; i < s.cases.size(); ++i) {
    if (s.cases[i].group != 1) continue;
    EXPECT_EQ(ind[i].hypervolume, 0.0) << s.cases[i].id;  // nothing usable: no volume
    EXPECT_TRUE(std::isnan(ind[i].igd)) << s.cases[i].id;  // no pooled front to measure against
  }
  AggregateStudy(s, out);
  const std::string report = ReadWholeFile(out / "report.md");
  // The group keeps its rows, with all 3 of each method's fronts empty.
  EXPECT_THAT(report, HasSubstr("| payload_kg=0.2 | a | 3 | 3 | 0 [0] |"));
  EXPECT_THAT(report, HasSubstr("| payload_kg=0.2 | b | 3 | 3 | 0 [0] |"));
  EXPECT_THAT(report, HasSubstr("| payload_kg=0 | a | 3 | 0 |"));
}

TEST(StudyAggregate, MpcMissingAHardGoalCoversNoHypervolume) {
  const Study with_mpc = ParseStudy(R"(
name: fake_mpc
grid: {payload_kg: [0, 0.2]}
methods:
  - {nsga2: {label: a, population: 4, generations: 1}}
  - {nsga2: {label: b, population: 4, generations: 1}}
  - mpc
seeds: [1, 2, 3]
)", ".", "fake.yaml");
  const fs::path out = AbsentStudyDir("mpc_hard_goals");
  PrepareStudyFolder(with_mpc, out, false);
  FakeRunner runner;
  RunCases(with_mpc, out, runner);
  const std::vector<CaseIndicators> ind = ComputeIndicators(with_mpc, out);
  int checked = 0;
  for (size_t i = 0; i < with_mpc.cases.size(); ++i) {
    if (with_mpc.methods[with_mpc.cases[i].method].kind != StudyMethodKind::kMpc) continue;
    // Both groups pool {(0,1), (0.5,0.5), (1,0)}: normalisation is the identity,
    // so (0.2, 0.2) covers (1.1 - 0.2)^2 = 0.81 when it meets the hard goals.
    EXPECT_NEAR(ind[i].hypervolume, with_mpc.cases[i].group == 0 ? 0.81 : 0.0, 1e-12) << with_mpc.cases[i].id;
    ++checked;
  }
  EXPECT_EQ(checked, 2);
}

// Hands out the cases last first.
class ReverseScheduler final : public CaseScheduler {
 public:
  explicit ReverseScheduler(int n) : next_(n - 1) {}
  std::optional<int> Next() override { return next_ >= 0 ? std::optional<int>(next_--) : std::nullopt; }
  int Remaining() const override { return next_ + 1; }

 private:
  int next_;
};

TEST(StudyAggregate, TablesDoNotDependOnTheOrderCasesRan) {
  const Study s = ParseStudy(kStudy, ".", "fake.yaml");
  const fs::path a = AbsentStudyDir("order_a"), b = AbsentStudyDir("order_b");
  PrepareStudyFolder(s, a, false);
  PrepareStudyFolder(s, b, false);
  FakeRunner ra, rb;
  RunCases(s, a, ra);
  ReverseScheduler reverse(static_cast<int>(s.cases.size()));
  RunCases(s, b, rb, &reverse);
  EXPECT_EQ(rb.ran.front(), s.cases.back().id);
  AggregateStudy(s, a);
  AggregateStudy(s, b);
  for (const char* f : {"study.csv", "summary.csv", "tests.csv", "attainment/payload_kg=0.2__b.csv"})
    EXPECT_EQ(ReadWholeFile(a / f), ReadWholeFile(b / f)) << f;
}

}  // namespace
}  // namespace sera::toolbox
