// The termination criterion (2.7) on hand cases in each time form, and the
// outcome classes of TC_th <= TC_th_max.
#include "sera/learning/termination_criterion.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

namespace sera::learning {
namespace {

// End effector 3 cm off in x, quadrotor 4 cm high, roll 0.01 rad:
// accuracy = 0.03^2 + 0.04^2 + 0.01^2 = 0.0026.
TaskOutcome Off(double settling_time_s) {
  TaskOutcome out;
  out.end_effector_m = {0.20, 0.0, 0.13};
  out.position_m = {0.0, 0.0, 0.34};
  out.attitude_rad = {0.01, 0.0, 0.0};
  out.settling_time_s = settling_time_s;
  out.settled = true;
  return out;
}

TEST(TerminationCriterion, OneSidedPunishesOnlyLateSettling) {
  TerminationParameters p;
  EXPECT_NEAR(TerminationCriterion(Off(12.0), p), 80 * 0.0026 + 20 * 4.0, 1e-12);
  EXPECT_NEAR(TerminationCriterion(Off(7.0), p), 80 * 0.0026, 1e-12);
}

TEST(TerminationCriterion, SymmetricIsThePrintedSquare) {
  TerminationParameters p;
  p.time_form = TimePenaltyForm::kSymmetric;
  EXPECT_NEAR(TerminationCriterion(Off(12.0), p), 80 * 0.0026 + 20 * 4.0, 1e-12);
  EXPECT_NEAR(TerminationCriterion(Off(7.0), p), 80 * 0.0026 + 20 * 9.0, 1e-12);
}

TEST(TerminationCriterion, RelativeDividesByTheReferenceTime) {
  TerminationParameters p;
  p.time_form = TimePenaltyForm::kRelative;
  EXPECT_NEAR(TerminationCriterion(Off(7.0), p), 80 * 0.0026 + 20 * 0.09, 1e-12);
  EXPECT_NEAR(TerminationCriterion(Off(15.0), p), 80 * 0.0026 + 20 * 0.25, 1e-12);
}

TEST(TerminationCriterion, WeightsSwapAccuracyAgainstTime) {
  TerminationParameters p;
  p.c1 = 20.0;
  p.c2 = 80.0;
  EXPECT_NEAR(TerminationCriterion(Off(10.5), p), 20 * 0.0026 + 80 * 0.25, 1e-12);
}

TEST(TerminationCriterion, OnTargetIsZeroAndACrashIsInfinite) {
  TerminationParameters p;
  TaskOutcome out;
  out.end_effector_m = p.end_effector_ref_m;
  out.position_m = p.position_ref_m;
  out.settling_time_s = 3.0;
  EXPECT_EQ(TerminationCriterion(out, p), 0.0);
  out.crashed = true;
  EXPECT_EQ(TerminationCriterion(out, p), std::numeric_limits<double>::infinity());
  EXPECT_EQ(ClassifyTermination(TerminationCriterion(out, p), p), ReflectionStatus::kUnstable);
}

TEST(ClassifyTermination, UsesBothThresholds) {
  TerminationParameters p;
  EXPECT_EQ(ClassifyTermination(0.7, p), ReflectionStatus::kFinished);
  EXPECT_EQ(ClassifyTermination(0.69, p), ReflectionStatus::kFinished);
  EXPECT_EQ(ClassifyTermination(0.74, p), ReflectionStatus::kStable);
  EXPECT_EQ(ClassifyTermination(0.95, p), ReflectionStatus::kStable);
  EXPECT_EQ(ClassifyTermination(0.96, p), ReflectionStatus::kUnstable);
  EXPECT_EQ(ReflectionStatusName(ReflectionStatus::kStable), "stable-not-finished");
}

TEST(TerminationParameters, ThresholdAboveItsMaximumIsRejected) {
  TerminationParameters p;
  p.tc_threshold = 1.0;
  std::string why;
  EXPECT_FALSE(p.IsValid(&why));
  EXPECT_NE(why.find("tc_threshold"), std::string::npos) << why;
  EXPECT_THROW(TerminationCriterion(Off(1.0), p), std::invalid_argument);
  p = {};
  p.c1 = -1.0;
  EXPECT_FALSE(p.IsValid(&why));
  EXPECT_NE(why.find("c1"), std::string::npos) << why;
  p = {};
  p.time_form = TimePenaltyForm::kRelative;
  p.settling_time_ref_s = 0.0;
  EXPECT_FALSE(p.IsValid(&why));
  p = {};
  EXPECT_TRUE(p.IsValid(&why));
  EXPECT_THROW(ParseTimePenaltyForm("quartic", "--tc-time"), std::invalid_argument);
  EXPECT_EQ(ParseTimePenaltyForm("relative", "x"), TimePenaltyForm::kRelative);
}

TEST(TerminationCriterion, NonFiniteOutcomeThrows) {
  TerminationParameters p;
  TaskOutcome out = Off(1.0);
  out.position_m[2] = std::nan("");
  EXPECT_THROW(TerminationCriterion(out, p), std::invalid_argument);
}

}  // namespace
}  // namespace sera::learning
