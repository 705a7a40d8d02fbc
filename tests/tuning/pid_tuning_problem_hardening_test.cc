// The tuning problem's objectives recomputed from the raw recorded flight,
// by the seed's definitions of §5.4.2 written out here, not through the
// Metrics code the problem uses: G1 = sum over k = 1..K of the squared
// tracking errors (m and degrees; roll and pitch against the cascade's
// phi_d, theta_d), G2 = sum over k = 1..K of 1/2 (w(k) - w(k-1))^2.
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "sera/tuning/pid_tuning_problem.h"
#include "tests/tuning/seed_tuning_problem.h"

namespace sera::tuning {
namespace {


using test_fixtures::MakeProblem;

struct Objectives {
  double g1 = 0.0, g2 = 0.0;
};

Objectives FromTrajectory(const Trajectory& t) {
  constexpr double kDegPerRad = 180.0 / std::numbers::pi;
  Objectives o;
  for (int k = 1; k < t.size(); ++k) {
    for (int i = 0; i < t.q.cols(); ++i) {
      double e = t.reference(k, i) - t.q(k, i);
      if (i >= 3) e = std::remainder(e, 2.0 * std::numbers::pi) * kDegPerRad;
      o.g1 += e * e;
    }
    for (int j = 0; j < t.w.cols(); ++j) {
      const double dw = t.w(k, j) - t.w(k - 1, j);
      o.g2 += 0.5 * dw * dw;
    }
  }
  return o;
}

TEST(PidTuningProblemHardening, ObjectivesAreG1AndG2OfTheRecordedFlight) {
  const PidTuningProblem p = MakeProblem(6.0);
  for (const char* set : {"set3", "set4"}) {
    const Eigen::VectorXd gains = PidGains::Named(set, 3).ToVector();
    Eigen::VectorXd f(2), g(1);
    ASSERT_TRUE(p.Evaluate(gains, f, g)) << set;
    const SimulationResult flight = p.Simulate(gains);
    ASSERT_EQ(flight.status, SimulationStatus::kCompleted) << set;
    // 6 s at 0.02 s: samples k = 0..300.
    ASSERT_EQ(flight.trajectory.size(), 301) << set;
    const Objectives o = FromTrajectory(flight.trajectory);
    EXPECT_NEAR(f[0], o.g1, 1e-9 * o.g1) << set;
    EXPECT_NEAR(f[1], o.g2, 1e-9 * o.g2) << set;
    EXPECT_GT(o.g1, 0.0) << set;
    EXPECT_GT(o.g2, 0.0) << set;
    EXPECT_EQ(g[0], 0.0) << set;
  }
}

}  // namespace
}  // namespace sera::tuning
