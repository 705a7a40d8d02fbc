// The AVI (fitted Q-iteration, linear in features) on a small synthetic MDP
// whose optimal Q is known by hand, in the tabular basis and in a skewed
// basis where the weights differ but Q is the same.
#include "sera/learning/linear_fitted_q.h"

#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Dense>
#include <gtest/gtest.h>

namespace sera::learning {
namespace {

// States 0, 1 and a goal; action 0 goes left (0 stays at 0), action 1 right.
// Reaching the goal from 1 pays 1 and ends the episode; everything else pays
// 0. With γ = 0.9: Q*(1, R) = 1, Q*(0, R) = γ = 0.9, Q*(0, L) = Q*(1, L) =
// γ V*(0) = 0.81.
constexpr double kGamma = 0.9;
const double kQStar[2][2] = {{0.81, 0.9}, {0.81, 1.0}};  // [state][action]

std::vector<double> Features(const Eigen::Matrix2d& basis, int state) {
  const Eigen::Vector2d f = basis.col(state);
  return {f(0), f(1)};
}

// Runs ε-greedy episodes from state 0 and returns the learner.
LinearFittedQ Learn(const Eigen::Matrix2d& basis, int episodes) {
  LinearAviOptions o;
  o.gamma = kGamma;
  o.epsilon = 0.5;
  o.ridge = 1e-10;
  o.fits_per_episode = 5;
  LinearFittedQ q(2, 2, o);
  Rng rng(7);
  for (int e = 0; e < episodes; ++e) {
    int s = 0;
    for (int step = 0; step < 20; ++step) {
      const std::vector<double> f = Features(basis, s);
      const int a = q.Act(f, rng);
      if (s == 1 && a == 1) {
        q.Observe(f, a, 1.0, f, /*end=*/true);
        break;
      }
      const int next = a == 1 ? 1 : 0;
      q.Observe(f, a, 0.0, Features(basis, next), false);
      s = next;
    }
    q.EndEpisode();
  }
  return q;
}

void ExpectOptimalQ(const LinearFittedQ& q, const Eigen::Matrix2d& basis) {
  for (int s = 0; s < 2; ++s) {
    const std::vector<double> values = q.ActionValues(Features(basis, s));
    for (int a = 0; a < 2; ++a) EXPECT_NEAR(values[a], kQStar[s][a], 1e-6) << s << " " << a;
    EXPECT_EQ(q.Greedy(Features(basis, s)), 1);  // right is optimal in both
  }
}

TEST(LinearFittedQ, RecoversTheKnownQInTheTabularBasis) {
  const Eigen::Matrix2d basis = Eigen::Matrix2d::Identity();
  const LinearFittedQ q = Learn(basis, 100);
  ExpectOptimalQ(q, basis);
  EXPECT_NEAR(q.weights()(1, 1), 1.0, 1e-6);
  EXPECT_TRUE(q.Converged());
}

TEST(LinearFittedQ, RecoversTheKnownQInASkewedBasis) {
  Eigen::Matrix2d basis;
  basis << 1.0, 0.5, 0.2, 1.0;  // column s is F(s)
  const LinearFittedQ q = Learn(basis, 100);
  ExpectOptimalQ(q, basis);
  // θ_a solves F^T θ_a = Q*(., a): θ_a = F^-T q_a.
  for (int a = 0; a < 2; ++a) {
    const Eigen::Vector2d qa(kQStar[0][a], kQStar[1][a]);
    const Eigen::Vector2d theta = basis.transpose().inverse() * qa;
    EXPECT_NEAR(q.weights()(a, 0), theta(0), 1e-6);
    EXPECT_NEAR(q.weights()(a, 1), theta(1), 1e-6);
  }
}

TEST(LinearFittedQ, HasNotConvergedAfterOneEpisode) {
  const LinearFittedQ q = Learn(Eigen::Matrix2d::Identity(), 1);
  EXPECT_FALSE(q.Converged());
}

TEST(LinearFittedQ, GreedyBreaksTiesByTheLowestIndexAndEpsilonZeroIsGreedy) {
  LinearFittedQ q(2, 3, LinearAviOptions{});
  const std::vector<double> f = {1.0, 2.0};
  EXPECT_EQ(q.Greedy(f), 0);
  Eigen::MatrixXd theta(3, 2);
  theta << 0, 0, 1, 0, 0, 0.5;  // Q = 0, 1, 1: tie between 1 and 2
  q.SetWeights(theta);
  EXPECT_EQ(q.Greedy(f), 1);
  LinearAviOptions greedy;
  greedy.epsilon = 0.0;
  LinearFittedQ g(2, 3, greedy);
  g.SetWeights(theta);
  Rng rng(3);
  for (int i = 0; i < 50; ++i) EXPECT_EQ(g.Act(f, rng), 1);
}

TEST(LinearFittedQ, FullExplorationDrawsEveryAction) {
  LinearAviOptions o;
  o.epsilon = 1.0;
  LinearFittedQ q(1, 4, o);
  Rng rng(5);
  std::vector<int> counts(4, 0);
  const std::vector<double> f = {1.0};
  for (int i = 0; i < 4000; ++i) ++counts[q.Act(f, rng)];
  for (int c : counts) EXPECT_NEAR(c, 1000, 120);
}

TEST(LinearFittedQ, ReplayKeepsOnlyTheNewestTransitions) {
  LinearAviOptions o;
  o.replay_capacity = 3;
  o.ridge = 0.0;
  o.gamma = 0.0;
  LinearFittedQ q(1, 1, o);
  const std::vector<double> f = {1.0};
  for (double r : {100.0, 1.0, 2.0, 3.0}) q.Observe(f, 0, r, f, true);
  EXPECT_EQ(q.replay_size(), 3);
  q.EndEpisode();
  // Least squares on the kept rewards 1, 2, 3: their mean.
  EXPECT_NEAR(q.weights()(0, 0), 2.0, 1e-12);
  q.Clear();
  EXPECT_EQ(q.replay_size(), 0);
  EXPECT_EQ(q.weights()(0, 0), 0.0);
}

TEST(LinearFittedQ, BadInputThrowsNamingTheField) {
  LinearAviOptions o;
  o.gamma = 1.5;
  try {
    LinearFittedQ q(2, 2, o);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("gamma"), std::string::npos);
  }
  EXPECT_THROW(LinearFittedQ(0, 2, LinearAviOptions{}), std::invalid_argument);
  EXPECT_THROW(LinearFittedQ(2, 0, LinearAviOptions{}), std::invalid_argument);
  LinearFittedQ q(2, 2, LinearAviOptions{});
  const std::vector<double> f = {1.0, 0.0};
  EXPECT_THROW(q.Observe(f, 2, 0.0, f, false), std::invalid_argument);
  EXPECT_THROW(q.Observe(f, 0, std::nan(""), f, false), std::invalid_argument);
  EXPECT_THROW(q.ActionValues(std::vector<double>{1.0}), std::invalid_argument);
  EXPECT_THROW(q.SetWeights(Eigen::MatrixXd::Zero(3, 2)), std::invalid_argument);
}

}  // namespace
}  // namespace sera::learning
