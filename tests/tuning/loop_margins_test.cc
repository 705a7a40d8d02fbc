// Margins of textbook loops with known answers (tuning/loop_margins.h).
#include "sera/tuning/loop_margins.h"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>
#include <unsupported/Eigen/MatrixFunctions>

namespace sera::tuning {
namespace {

constexpr double kPi = std::numbers::pi;
double Db(double factor) { return 20.0 * std::log10(factor); }

DiscreteSiso Scalar(double a, double b, double c, double t) {
  return {Eigen::MatrixXd::Constant(1, 1, a), Eigen::VectorXd::Constant(1, b), Eigen::RowVectorXd::Constant(1, c), 0.0,
          t};
}

// L = K T / (z - 1): the closed-loop pole is 1 - K T, so the loop is stable
// for 0 < K T < 2 (gain margin 2 / (K T), at the Nyquist frequency). |L| = 1
// where 2 sin(theta / 2) = K T, theta = w T; there arg L = -(pi + theta) / 2.
TEST(LoopMargins, DiscreteIntegratorMatchesItsClosedForm) {
  const double t = 0.02, k = 10.0;
  const LoopMargins m = ComputeMargins(Scalar(1.0, 1.0, k * t, t));
  const double theta = 2.0 * std::asin(k * t / 2.0);
  const double pm_rad = kPi / 2.0 - theta / 2.0;
  EXPECT_NEAR(m.gain_margin_db, Db(2.0 / (k * t)), 1e-9);
  EXPECT_NEAR(m.phase_crossover_rad_s, kPi / t, 1e-9);
  EXPECT_NEAR(m.crossover_rad_s, theta / t, 1e-7);
  EXPECT_NEAR(m.phase_margin_deg, pm_rad * 180.0 / kPi, 1e-7);
  EXPECT_NEAR(m.delay_margin_s, pm_rad / (theta / t), 1e-8);
}

// L = k / z: |L| = k everywhere (no gain crossover), -k at the Nyquist
// frequency; |(1 - L) / (2 (1 + L))| peaks there at (1 + k) / (2 (1 - k)).
TEST(LoopMargins, OneSampleDelayHasGainAndDiskMarginsOnly) {
  const double k = 0.4, t = 0.01;
  const LoopMargins m = ComputeMargins(Scalar(0.0, 1.0, k, t));
  EXPECT_NEAR(m.gain_margin_db, Db(1.0 / k), 1e-9);
  EXPECT_TRUE(std::isinf(m.phase_margin_deg));
  EXPECT_TRUE(std::isinf(m.delay_margin_s));
  const double alpha = 2.0 * (1.0 - k) / (1.0 + k);
  EXPECT_NEAR(m.disk_margin, alpha, 1e-9);
  EXPECT_NEAR(m.disk_gain_margin_db, Db((2.0 + alpha) / (2.0 - alpha)), 1e-8);
  EXPECT_NEAR(m.disk_phase_margin_deg, 2.0 * std::atan(alpha / 2.0) * 180.0 / kPi, 1e-8);
}

// A gain above the margin: the loop k / z with k > 1 is unstable, and its
// gain margin is negative in dB (the gain must fall to stabilise it).
TEST(LoopMargins, UnstableDelayLoopHasNegativeGainMargin) {
  const LoopMargins m = ComputeMargins(Scalar(0.0, 1.0, 2.5, 0.01));
  EXPECT_NEAR(m.gain_margin_db, Db(1.0 / 2.5), 1e-9);
  EXPECT_LT(m.gain_margin_db, 0.0);
}

// L = -c / (z - a): real and negative at w = 0, L(1) = -c / (1 - a); the
// closed-loop pole a + k c leaves the unit circle at k = (1 - a) / c. At the
// Nyquist frequency L = c / (1 + a) > 0 is no crossover.
TEST(LoopMargins, CountsAPhaseCrossoverAtZeroFrequency) {
  const double a = 0.5, c = 0.3;
  const LoopMargins m = ComputeMargins(Scalar(a, 1.0, -c, 0.02));
  EXPECT_NEAR(m.gain_margin_db, Db((1.0 - a) / c), 1e-9);
  EXPECT_EQ(m.phase_crossover_rad_s, 0.0);
}

// 0.5 / (s (s + 1)^2) held at 0.02 s (continuous: gain margin 4 at 1 rad/s).
// Octave 7.3 with control 3.4.0, L = c2d(tf(0.5, [1 2 1 0]), 0.02), fzero
// on freqresp(L, w) (TolX 1e-14): |L| = 1 at 0.42385282625148 rad/s with
// 180 + arg L = 43.8175569401 deg; Im L = 0 at 0.990147225308746 rad/s with
// 1/|L| = 3.9218224342614. (Octave's own margin(L, 1e-6), from polynomial
// roots, gives 43.8179264729 deg at 0.423849044435 rad/s, where
// |L| = 1.0000116: its roots are off, not the crossover.)
TEST(LoopMargins, HeldThirdOrderLoopMatchesOctave) {
  Eigen::MatrixXd ac(3, 3);
  ac << 0, 1, 0, 0, 0, 1, 0, -1, -2;
  Eigen::MatrixXd aug = Eigen::MatrixXd::Zero(4, 4);
  aug.topLeftCorner(3, 3) = ac * 0.02;
  aug(2, 3) = 0.02;
  const Eigen::MatrixXd e = aug.exp();
  DiscreteSiso loop{e.topLeftCorner(3, 3), e.block(0, 3, 3, 1), Eigen::RowVector3d(0.5, 0, 0), 0.0, 0.02};
  const LoopMargins m = ComputeMargins(loop);
  EXPECT_NEAR(m.gain_margin_db, Db(3.9218224342614), 1e-9);
  EXPECT_NEAR(m.phase_crossover_rad_s, 0.990147225308746, 1e-9);
  EXPECT_NEAR(m.phase_margin_deg, 43.8175569401, 1e-8);
  EXPECT_NEAR(m.crossover_rad_s, 0.42385282625148, 1e-9);
}

TEST(LoopMargins, RefusesMismatchedSizesAndNonFiniteEntries) {
  DiscreteSiso bad = Scalar(1.0, 1.0, 1.0, 0.02);
  bad.b = Eigen::VectorXd::Ones(2);
  EXPECT_THROW(ComputeMargins(bad), std::invalid_argument);
  DiscreteSiso nan = Scalar(std::nan(""), 1.0, 1.0, 0.02);
  EXPECT_THROW(ComputeMargins(nan), std::invalid_argument);
  EXPECT_THROW(ComputeMargins(Scalar(1.0, 1.0, 1.0, 0.0)), std::invalid_argument);
}

}  // namespace
}  // namespace sera::tuning
