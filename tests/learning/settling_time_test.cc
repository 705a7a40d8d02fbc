// The graded settling time and TC (2.7) on constructed error trajectories
// (issue 23, item 2): TC is monotone in the settling time and in the error,
// and continuous, where the hard band jumps.
#include "sera/learning/settling_time.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <stdexcept>

#include "sera/learning/termination_criterion.h"

namespace sera::learning {
namespace {

constexpr double kStep = 0.02, kDuration = 15.0;

using Trajectory = std::function<double(double)>;  // e(t), m

// TC of a flight whose position and end-effector errors are both e(t) along z
// (so max(|p - p_r|, |p_e - p_er|) = e(t)), errors taken at the end (A16).
double TcOf(const Trajectory& e, double band, double ramp, double* ts = nullptr) {
  SettlingMeter meter(band, ramp);
  const int n = static_cast<int>(std::lround(kDuration / kStep));
  for (int k = 0; k <= n; ++k) meter.Add(k * kStep, e(k * kStep));
  TerminationParameters p;
  TaskOutcome o;
  o.position_m = {0.0, 0.0, 0.3 + e(kDuration)};
  o.end_effector_m = {0.17, 0.0, 0.13 + e(kDuration)};
  o.settling_time_s = meter.GradedTime();
  if (ts) *ts = o.settling_time_s;
  return TerminationCriterion(o, p);
}

Trajectory Decay(double e0, double tau) {
  return [e0, tau](double t) { return e0 * std::exp(-t / tau); };
}
Trajectory Constant(double e) {
  return [e](double) { return e; };
}

TEST(SettlingMeter, HandCases) {
  // Constant 1.5 b with the ramp [b, 2b]: share 0.5 at every sample, so t_s = 0.5 T.
  double ts = 0.0;
  TcOf(Constant(0.015), 0.01, 1.0, &ts);
  EXPECT_NEAR(ts, 7.5, 1e-12);
  // Constant 1.8 b: t_s = 0.8 T = 12 s, TC = 20 (12 - 10)^2 + 80 (2 x 0.018^2).
  EXPECT_NEAR(TcOf(Constant(0.018), 0.01, 1.0, &ts), 80.0 + 80.0 * 2 * 0.018 * 0.018, 1e-9);
  EXPECT_NEAR(ts, 12.0, 1e-9);
  // Inside the band throughout: 0.
  TcOf(Constant(0.005), 0.01, 1.0, &ts);
  EXPECT_EQ(ts, 0.0);
  // A step that leaves 2b behind at 4 s exactly: graded and hard both near 4 s.
  SettlingMeter m(0.01, 1.0);
  for (int k = 0; k <= 750; ++k) m.Add(k * kStep, k * kStep < 4.0 - 1e-9 ? 0.05 : 0.0);
  EXPECT_NEAR(m.GradedTime(), 3.98, 1e-9);
  EXPECT_NEAR(m.HardTime(), 3.98, 1e-9);
  EXPECT_TRUE(m.InBandAtEnd());
}

TEST(SettlingMeter, GradedLiesBetweenTheHardTimesOfBothBandEdges) {
  for (double tau : {0.5, 1.0, 2.0, 4.0}) {
    const Trajectory e = Decay(0.2, tau);
    SettlingMeter graded(0.01, 1.0), inner(0.01, 0.0), outer(0.02, 0.0);
    for (int k = 0; k <= 750; ++k) {
      graded.Add(k * kStep, e(k * kStep));
      inner.Add(k * kStep, e(k * kStep));
      outer.Add(k * kStep, e(k * kStep));
    }
    EXPECT_LE(graded.GradedTime(), inner.HardTime() + 1e-12) << tau;
    EXPECT_GE(graded.GradedTime(), outer.HardTime() - 1e-12) << tau;
    EXPECT_GT(graded.GradedTime(), 0.0);
  }
}

TEST(SettlingMeter, RejectsBadInput) {
  EXPECT_THROW(SettlingMeter(0.0, 1.0), std::invalid_argument);
  EXPECT_THROW(SettlingMeter(0.01, -1.0), std::invalid_argument);
  SettlingMeter m(0.01, 1.0);
  EXPECT_THROW(m.Add(0.0, std::nan("")), std::invalid_argument);
  EXPECT_THROW(m.Add(0.0, -0.1), std::invalid_argument);
}

// Slower decays settle later: TC never falls as τ grows, and it runs from
// "settles quickly" (below TC_th) to "never settles" (above TC_th_max).
TEST(TerminationCriterionProperty, MonotoneInSettlingTime) {
  double previous = -1.0, first = 0.0, last = 0.0;
  for (double tau = 0.2; tau <= 8.0; tau += 0.01) {
    const double tc = TcOf(Decay(0.2, tau), 0.01, 1.0);
    EXPECT_GE(tc, previous - 1e-12) << "tau " << tau;
    if (previous < 0.0) first = tc;
    previous = last = tc;
  }
  EXPECT_LT(first, 0.7);
  EXPECT_GT(last, 0.95);
}

// A delayed decay: the same shape starting later settles later.
TEST(TerminationCriterionProperty, MonotoneInDelay) {
  double previous = -1.0;
  for (double delay = 0.0; delay <= 14.0; delay += 0.05) {
    const Trajectory e = [delay](double t) { return t < delay ? 0.1 : 0.1 * std::exp(-(t - delay) / 0.5); };
    const double tc = TcOf(e, 0.01, 1.0);
    EXPECT_GE(tc, previous - 1e-12) << "delay " << delay;
    previous = tc;
  }
  EXPECT_GT(previous, 0.95);
}

// A larger error everywhere never lowers TC.
TEST(TerminationCriterionProperty, MonotoneInError) {
  for (double tau : {0.5, 2.0, 5.0}) {
    double previous = -1.0;
    for (double scale = 0.01; scale <= 3.0; scale += 0.01) {
      const Trajectory base = Decay(0.1, tau);
      const double tc = TcOf([&](double t) { return scale * base(t); }, 0.01, 1.0);
      EXPECT_GE(tc, previous - 1e-12) << "tau " << tau << " scale " << scale;
      previous = tc;
    }
  }
  double previous = -1.0;
  for (double e = 0.0; e <= 0.05; e += 0.0001) {
    const double tc = TcOf(Constant(e), 0.01, 1.0);
    EXPECT_GE(tc, previous - 1e-12) << "offset " << e;
    previous = tc;
  }
}

// Continuity: on a fine grid of persistent offsets, no step of TC exceeds a
// few percent of its range; the hard band jumps the whole range in one step.
double LargestStep(double ramp) {
  double previous = TcOf(Constant(0.0), 0.01, ramp), largest = 0.0;
  for (double e = 0.00002; e <= 0.03; e += 0.00002) {
    const double tc = TcOf(Constant(e), 0.01, ramp);
    largest = std::max(largest, std::abs(tc - previous));
    previous = tc;
  }
  return largest;
}

TEST(TerminationCriterionProperty, ContinuousWhereTheHardBandJumps) {
  const double range = TcOf(Constant(0.03), 0.01, 1.0) - TcOf(Constant(0.0), 0.01, 1.0);
  ASSERT_GT(range, 400.0);  // 20 (15 - 10)^2 = 500 plus the accuracy term
  EXPECT_LT(LargestStep(1.0), 0.02 * range);
  EXPECT_GT(LargestStep(0.0), 0.9 * range);
}

}  // namespace
}  // namespace sera::learning
