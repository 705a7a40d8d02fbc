// The claims of ch. 2 (toolbox/jobs/reflect_claims.h, issue 23 item 5):
// every rule on cases built to hold and to fail; every verdict of a study
// recomputed from the numbers it prints by this file's own reading of the
// rule; and a study built so that claim 1 fails.
#include "sera/toolbox/jobs/reflect_claims.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace sera::toolbox {
namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

TEST(ClaimJudge, EveryRuleHoldsAndFailsOnHandCases) {
  EXPECT_EQ(Judge(ClaimRule::kIncreasing, {0.1, 0.2, 0.3}, {}), ClaimVerdict::kHolds);
  EXPECT_EQ(Judge(ClaimRule::kIncreasing, {0.1, 0.1, 0.3}, {}), ClaimVerdict::kDoesNotHold);
  EXPECT_EQ(Judge(ClaimRule::kDecreasing, {3, 2, 1}, {}), ClaimVerdict::kHolds);
  EXPECT_EQ(Judge(ClaimRule::kDecreasing, {3, 4, 1}, {}), ClaimVerdict::kDoesNotHold);
  EXPECT_EQ(Judge(ClaimRule::kAtMost, {1, 2}, {2}), ClaimVerdict::kHolds);
  EXPECT_EQ(Judge(ClaimRule::kAtMost, {1, 2.5}, {2}), ClaimVerdict::kDoesNotHold);
  EXPECT_EQ(Judge(ClaimRule::kBelow, {1, 2}, {2, 3}), ClaimVerdict::kHolds);
  EXPECT_EQ(Judge(ClaimRule::kBelow, {1, 3}, {2, 3}), ClaimVerdict::kDoesNotHold);
  EXPECT_EQ(Judge(ClaimRule::kAbove, {3}, {2}), ClaimVerdict::kHolds);
  EXPECT_EQ(Judge(ClaimRule::kAbove, {2}, {2}), ClaimVerdict::kDoesNotHold);
  EXPECT_EQ(Judge(ClaimRule::kWithin, {0.9, 1.0}, {0.9, 1.0}), ClaimVerdict::kHolds);
  EXPECT_EQ(Judge(ClaimRule::kWithin, {0.89}, {0.9, 1.0}), ClaimVerdict::kDoesNotHold);
  EXPECT_EQ(Judge(ClaimRule::kSetEquals, {0.3, 0.25}, {0.25, 0.3}), ClaimVerdict::kHolds);
  EXPECT_EQ(Judge(ClaimRule::kSetEquals, {0.2, 0.25, 0.3}, {0.25, 0.3}), ClaimVerdict::kDoesNotHold);
  EXPECT_EQ(Judge(ClaimRule::kSetEquals, {}, {0.1}), ClaimVerdict::kNotChecked);  // nothing to judge
  EXPECT_EQ(Judge(ClaimRule::kAtMost, {kNan}, {1}), ClaimVerdict::kNotChecked);
  EXPECT_EQ(Judge(ClaimRule::kBelow, {1, 2, 3}, {1, 2}), ClaimVerdict::kNotChecked);  // sizes do not match
  EXPECT_EQ(Judge(ClaimRule::kIncreasing, {1}, {}), ClaimVerdict::kNotChecked);
}

// This file's own reading of each rule, written apart from Judge.
bool RuleHolds(const Claim& c) {
  const auto& x = c.lhs;
  const auto& y = c.rhs;
  auto at = [&](std::size_t i) { return y.size() == 1 ? y[0] : y[i]; };
  bool ok = true;
  switch (c.rule) {
    case ClaimRule::kIncreasing:
      for (std::size_t i = 1; i < x.size(); ++i) ok &= x[i] > x[i - 1];
      return ok;
    case ClaimRule::kDecreasing:
      for (std::size_t i = 1; i < x.size(); ++i) ok &= x[i] < x[i - 1];
      return ok;
    case ClaimRule::kAtMost:
      for (std::size_t i = 0; i < x.size(); ++i) ok &= !(x[i] > at(i));
      return ok;
    case ClaimRule::kBelow:
      for (std::size_t i = 0; i < x.size(); ++i) ok &= x[i] < at(i);
      return ok;
    case ClaimRule::kAbove:
      for (std::size_t i = 0; i < x.size(); ++i) ok &= x[i] > at(i);
      return ok;
    case ClaimRule::kWithin:
      for (double v : x) ok &= v >= y[0] && v <= y[1];
      return ok;
    case ClaimRule::kSetEquals: {
      std::vector<double> a = x, b = y;
      std::sort(a.begin(), a.end());
      std::sort(b.begin(), b.end());
      if (a.size() != b.size()) return false;
      for (std::size_t i = 0; i < a.size(); ++i) ok &= std::abs(a[i] - b[i]) < 1e-9;
      return ok;
    }
  }
  return false;
}

// A study of one run built by hand: the designed policy's monitored flights
// at 0.1..0.3 kg with CoG changes `cog` (m), every other case empty.
ReflectStudyResult HandStudy(const std::vector<double>& cog) {
  ReflectStudyResult r;
  r.settings.runs = 1;
  const int nw = static_cast<int>(r.settings.weights.size());
  r.monitor.assign(1, std::vector<learning::TaskExecution>(nw));
  for (int w = 0; w < nw; ++w) {
    r.monitor[0][w].reading.cog_change_m = cog[w];
    r.monitor[0][w].reading.end_effector_change_m = 0.1848;
    r.monitor[0][w].outcome.performance = 1.0 - 0.1 * w;
  }
  r.table23.assign(3, std::vector<std::vector<ReflectCase>>(1, std::vector<ReflectCase>(nw)));
  r.learning_checks.assign(1, std::vector<LearningCheck>(nw));
  r.fixed_true_tc.assign(nw, 0.0);
  r.fixed_designed_tc.assign(nw, 0.0);
  return r;
}

Claim Find(const std::vector<Claim>& claims, const std::string& id) {
  for (const Claim& c : claims) {
    if (c.id == id) return c;
  }
  ADD_FAILURE() << "no claim " << id;
  return {};
}

TEST(ReflectClaims, ClaimOneFollowsItsNumbersAndFailsWhenBuiltToFail) {
  const ReflectStudies independent{true, false, false};
  const std::vector<Claim> rising = ReflectClaims(HandStudy({0.01, 0.05, 0.1, 0.2, 0.3}), independent, nullptr);
  EXPECT_EQ(Find(rising, "1a").verdict, ClaimVerdict::kHolds);
  // Built to fail: the CoG change, and with it alpha, falls from 0.15 to 0.2 kg.
  const std::vector<Claim> falling = ReflectClaims(HandStudy({0.01, 0.1, 0.05, 0.2, 0.3}), independent, nullptr);
  const Claim c = Find(falling, "1a");
  EXPECT_EQ(c.verdict, ClaimVerdict::kDoesNotHold);
  ASSERT_EQ(c.lhs.size(), 5u);
  EXPECT_GT(c.lhs[1], c.lhs[2]);  // the printed numbers show the fall
  // Claim 13: performance falls in HandStudy by construction of the hand numbers.
  EXPECT_EQ(Find(falling, "13").verdict, ClaimVerdict::kHolds);
  // Not run: not checked, never a verdict.
  EXPECT_EQ(Find(falling, "18").verdict, ClaimVerdict::kNotChecked);
  EXPECT_EQ(Find(falling, "R2").verdict, ClaimVerdict::kNotChecked);
  // The stop rule's claims are reported as such, not as findings.
  EXPECT_EQ(Find(falling, "2").verdict, ClaimVerdict::kByConstruction);
  EXPECT_EQ(Find(falling, "8").verdict, ClaimVerdict::kByConstruction);
}

TEST(ReflectClaims, EveryVerdictFollowsFromItsNumbers) {
  for (const std::vector<double>& cog :
       {std::vector<double>{0.01, 0.05, 0.1, 0.2, 0.3}, std::vector<double>{0.3, 0.05, 0.1, 0.02, 0.3}}) {
    for (const Claim& c : ReflectClaims(HandStudy(cog), {true, false, false}, nullptr)) {
      if (c.verdict == ClaimVerdict::kHolds || c.verdict == ClaimVerdict::kDoesNotHold) {
        EXPECT_EQ(c.verdict == ClaimVerdict::kHolds, RuleHolds(c)) << c.id << " " << c.text;
        EXPECT_FALSE(c.lhs.empty()) << c.id;
      }
      EXPECT_FALSE(c.numbers.empty()) << c.id;
    }
  }
}

}  // namespace
}  // namespace sera::toolbox
