// Box-constrained QP: known answers and the KKT conditions on random problems.
#include "sera/solvers/box_qp.h"

#include <random>

#include <Eigen/Cholesky>

#include <gtest/gtest.h>

namespace sera::solvers {
namespace {

TEST(BoxQp, UnconstrainedSolutionIsTheNewtonPoint) {
  Eigen::MatrixXd h(2, 2);
  h << 4, 1, 1, 3;
  const Eigen::VectorXd g = Eigen::Vector2d(1, 2);
  const Eigen::VectorXd inf = Eigen::VectorXd::Constant(2, 1e30);
  const BoxQpResult r = SolveBoxQp(h, g, -inf, inf, {});
  ASSERT_EQ(r.status, BoxQpStatus::kConverged);
  EXPECT_LT((r.x - h.ldlt().solve(-g)).norm(), 1e-12);
}

TEST(BoxQp, HandCaseWithOneActiveBound) {
  // min (x-2)^2 + (y+1)^2 on [0,1] x [0,1]: x = 1, y = 0.
  const Eigen::MatrixXd h = 2.0 * Eigen::MatrixXd::Identity(2, 2);
  const Eigen::VectorXd g = Eigen::Vector2d(-4, 2);
  const BoxQpResult r = SolveBoxQp(h, g, Eigen::Vector2d(0, 0), Eigen::Vector2d(1, 1), {});
  ASSERT_EQ(r.status, BoxQpStatus::kConverged);
  EXPECT_NEAR(r.x[0], 1.0, 1e-12);
  EXPECT_NEAR(r.x[1], 0.0, 1e-12);
  EXPECT_EQ(r.active_bounds, 2);
}

TEST(BoxQp, RandomProblemsSatisfyKkt) {
  std::mt19937 rng(3);
  std::normal_distribution<double> normal;
  for (int trial = 0; trial < 50; ++trial) {
    const int n = 70;
    Eigen::MatrixXd a(n, n);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) a(i, j) = normal(rng);
    const Eigen::MatrixXd h = a.transpose() * a + 0.1 * Eigen::MatrixXd::Identity(n, n);
    Eigen::VectorXd g(n), lower(n), upper(n);
    for (int i = 0; i < n; ++i) {
      g[i] = 10 * normal(rng);
      lower[i] = -std::abs(normal(rng));
      upper[i] = std::abs(normal(rng));
    }
    const BoxQpResult r = SolveBoxQp(h, g, lower, upper, {});
    ASSERT_EQ(r.status, BoxQpStatus::kConverged) << trial;
    const Eigen::VectorXd grad = h * r.x + g;
    for (int i = 0; i < n; ++i) {
      ASSERT_GE(r.x[i], lower[i]);
      ASSERT_LE(r.x[i], upper[i]);
      const double scale = 1e-6 * (1 + g.lpNorm<Eigen::Infinity>());
      if (r.x[i] > lower[i] && r.x[i] < upper[i]) {
        EXPECT_NEAR(grad[i], 0.0, scale);
      } else if (r.x[i] == lower[i]) {
        EXPECT_GE(grad[i], -scale);
      } else {
        EXPECT_LE(grad[i], scale);
      }
    }
  }
}

TEST(BoxQp, IterationLimitIsReported) {
  const Eigen::MatrixXd h = Eigen::MatrixXd::Identity(3, 3);
  BoxQpOptions options;
  options.max_iterations = 1;
  const BoxQpResult r =
      SolveBoxQp(h, Eigen::Vector3d(-5, 5, -5), Eigen::Vector3d(-1, -1, -1), Eigen::Vector3d(1, 1, 1), {}, options);
  (void)r;  // H = I: one step may land on the solution; the limit must show where it cannot.
  // A coupled Hessian: one iteration cannot reach the minimiser, so the
  // result must say kMaxIterations (not converged), and more iterations must
  // reach -H^-1 g (the bounds are inactive).
  Eigen::Matrix3d coupled;
  coupled << 4, 1, 0.5, 1, 3, 1, 0.5, 1, 2;
  const Eigen::Vector3d g(-1, 0.5, -0.25);
  const BoxQpResult limited =
      SolveBoxQp(coupled, g, Eigen::Vector3d(-10, -10, -10), Eigen::Vector3d(10, 10, 10), {}, options);
  EXPECT_EQ(limited.status, BoxQpStatus::kMaxIterations) << ToString(limited.status);
  EXPECT_EQ(limited.iterations, 1);
  EXPECT_GT(limited.projected_gradient_norm, 1e-8);
  // Given enough iterations, the same problem converges to the interior minimiser -H^-1 g.
  BoxQpOptions enough;
  enough.max_iterations = 200;
  const BoxQpResult solved =
      SolveBoxQp(coupled, g, Eigen::Vector3d(-10, -10, -10), Eigen::Vector3d(10, 10, 10), {}, enough);
  EXPECT_EQ(solved.status, BoxQpStatus::kConverged);
  const Eigen::Vector3d expected = -coupled.ldlt().solve(g);
  EXPECT_LT((solved.x - expected).norm(), 1e-6);
  EXPECT_THROW(SolveBoxQp(h, Eigen::Vector3d::Zero(), Eigen::Vector3d(1, 1, 1), Eigen::Vector3d(0, 0, 0), {}),
               std::invalid_argument);
}

TEST(BoxQp, NonFiniteDataFailsInsteadOfConverging) {
  // A NaN gradient made every |grad_i| vanish from the max, so the start
  // point was reported converged; the MPC then flew that input.
  const Eigen::MatrixXd h = Eigen::MatrixXd::Identity(2, 2);
  const Eigen::Vector2d lower(-1, -1), upper(1, 1), start(0.5, -0.5);
  for (const double bad : {std::nan(""), std::numeric_limits<double>::infinity()}) {
    const BoxQpResult r = SolveBoxQp(h, Eigen::Vector2d(bad, 1.0), lower, upper, start, {});
    EXPECT_EQ(r.status, BoxQpStatus::kFailed) << bad;
    Eigen::MatrixXd h_bad = h;
    h_bad(0, 1) = h_bad(1, 0) = bad;
    EXPECT_EQ(SolveBoxQp(h_bad, Eigen::Vector2d(1.0, 1.0), lower, upper, start, {}).status, BoxQpStatus::kFailed)
        << bad;
  }
}

}  // namespace
}  // namespace sera::solvers
