// The neural environment model of (3.4): the network, the Ceres fit and the
// p_e estimate from replayed plus simulated transitions.
#include "sera/learning/neural_change_model.h"

#include <cmath>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "sera/learning/random.h"

namespace sera::learning {
namespace {

TEST(ChangeNetwork, StartsAsThePriorP0) {
  const ChangeNetwork net(16, 4, 6);
  EXPECT_EQ(net.num_parameters(), 16 * 4 + 4 + 7 * 4 + 7);
  Rng rng(3);
  const std::vector<double> theta = net.InitialParameters(0.3, 0.5, rng);
  std::vector<double> x(16, 0.0);
  x[1] = x[6] = x[11] = x[12] = 1.0;
  std::vector<double> mu(7);
  net.Forward(theta.data(), x.data(), mu.data());
  EXPECT_NEAR(mu[0], 0.7, 1e-12);
  for (int m = 1; m <= 6; ++m) EXPECT_NEAR(mu[m], 0.3 / 6, 1e-12);
  EXPECT_THROW(net.InitialParameters(1.0, 0.5, rng), std::invalid_argument);
  EXPECT_THROW(ChangeNetwork(16, 0, 6), std::invalid_argument);
}

// A known network (the teacher) labels random inputs with its own outputs;
// a least-squares fit from a perturbed start must recover its parameters
// (θ is locally identifiable: no two hidden units alike, W2 non-zero).
TEST(FitChangeNetwork, RecoversAKnownNetworksParameters) {
  const ChangeNetwork net(3, 3, 4);
  Rng rng(11);
  std::vector<double> teacher(static_cast<std::size_t>(net.num_parameters()));
  for (double& v : teacher) v = 2.0 * rng.Uniform01() - 1.0;
  std::vector<NetworkSample> samples;
  for (int k = 0; k < 300; ++k) {
    NetworkSample s{{0.0, 0.0, 0.0}, std::vector<double>(5)};  // M + 1 = 5 outputs
    for (double& v : s.input) v = 4.0 * rng.Uniform01() - 2.0;
    net.Forward(teacher.data(), s.input.data(), s.target.data());
    samples.push_back(s);
  }
  std::vector<double> theta = teacher;
  for (double& v : theta) v += 0.2 * (2.0 * rng.Uniform01() - 1.0);
  NetworkFitOptions options;
  options.max_iterations = 200;
  options.function_tolerance = 1e-16;
  const NetworkFitSummary fit = FitChangeNetwork(net, samples, options, nullptr, theta);
  ASSERT_TRUE(fit.usable) << fit.message;
  EXPECT_GT(fit.initial_cost, 1e-4);
  EXPECT_LT(fit.final_cost, 1e-14);
  for (std::size_t i = 0; i < theta.size(); ++i) EXPECT_NEAR(theta[i], teacher[i], 1e-5) << i;
}

TEST(FitChangeNetwork, ThePriorHoldsTheParameters) {
  const ChangeNetwork net(2, 2, 1);
  Rng rng(2);
  const std::vector<double> start = net.InitialParameters(0.5, 1.0, rng);
  const std::vector<NetworkSample> samples = {{{1.0, 0.0}, {0.0, 1.0}}, {{0.0, 1.0}, {0.0, 1.0}}};
  const int p = net.num_parameters();
  const NetworkPrior strong{1e4 * Eigen::MatrixXd::Identity(p, p), start};
  NetworkFitOptions options;
  std::vector<double> a = start, b = start;
  FitChangeNetwork(net, samples, options, nullptr, a);
  FitChangeNetwork(net, samples, options, &strong, b);
  double moved_a = 0.0, moved_b = 0.0;
  for (std::size_t i = 0; i < start.size(); ++i) {
    moved_a = std::max(moved_a, std::abs(a[i] - start[i]));
    moved_b = std::max(moved_b, std::abs(b[i] - start[i]));
  }
  EXPECT_GT(moved_a, 0.5);    // free: drives "changed" toward probability 1
  EXPECT_LT(moved_b, 1e-6);   // held at the center
  std::vector<double> mu(2);
  net.Forward(a.data(), samples[0].input.data(), mu.data());
  EXPECT_GT(mu[1], 0.9);
  const NetworkPrior wrong_size{Eigen::MatrixXd::Identity(2, 2), start};
  EXPECT_THROW(FitChangeNetwork(net, samples, options, &wrong_size, b), std::invalid_argument);
  std::vector<double> wrong(3);
  EXPECT_THROW(FitChangeNetwork(net, samples, options, nullptr, wrong), std::invalid_argument);
}

std::vector<EnvironmentTransition> Stream(int n, double p, std::uint64_t seed) {
  Rng rng(seed);
  std::vector<EnvironmentTransition> out;
  for (int i = 0; i < n; ++i) {
    std::vector<double> x(4, 0.0);
    x[static_cast<std::size_t>(rng.UniformInt(4))] = 1.0;
    out.push_back({x, rng.Bernoulli(p) ? 1 + rng.UniformInt(3) : 0, 3});
  }
  return out;
}

TEST(NeuralChangeModel, EstimateStartsAtP0AndIsDeterministicGivenItsSeed) {
  NeuralChangeModelOptions options;
  options.replay = 3;
  NeuralChangeModel a(options, 9), b(options, 9), c(options, 10);
  EXPECT_DOUBLE_EQ(a.ChangeProbability(), 0.5);
  EXPECT_DOUBLE_EQ(a.PredictedChangeProbability(std::vector<double>(4, 0.0)), 0.5);
  bool differs = false;
  for (const EnvironmentTransition& t : Stream(30, 0.3, 4)) {
    a.Observe(t);
    b.Observe(t);
    c.Observe(t);
    EXPECT_EQ(a.ChangeProbability(), b.ChangeProbability());
    differs = differs || a.ChangeProbability() != c.ChangeProbability();
    EXPECT_GE(a.ChangeProbability(), 0.0);
    EXPECT_LE(a.ChangeProbability(), 1.0);
    EXPECT_TRUE(a.last_fit().usable);
  }
  EXPECT_TRUE(differs);  // the Monte Carlo draws come from the seed
  EXPECT_EQ(a.num_observations(), 30);
}

// The estimate is the MLE over K real plus K·S simulated transitions: with
// S = 0 it is exactly the replay window's share of changes.
TEST(NeuralChangeModel, WithoutSimulationItCountsTheReplayWindow) {
  NeuralChangeModelOptions options;
  options.replay = 4;
  options.simulated_samples = 0;
  NeuralChangeModel model(options, 1);
  const int outcomes[] = {1, 0, 0, 2, 0, 0, 0, 3};
  std::vector<int> window;
  for (int o : outcomes) {
    model.Observe({{1.0, 0.0}, o, 3});
    window.push_back(o != 0);
    if (window.size() > 4) window.erase(window.begin());
    double share = 0.0;
    for (int c : window) share += c;
    EXPECT_DOUBLE_EQ(model.ChangeProbability(), share / static_cast<double>(window.size()));
  }
}

// Memory: with memory 1 one more experience after forty moves the network
// by about 1/40; with memory 0 (a constant pull ρ) by 1/(1 + ρ).
TEST(NeuralChangeModel, TheMemoryKeepsOlderExperience) {
  NeuralChangeModelOptions with_memory, without;
  with_memory.replay = without.replay = 1;
  without.memory = 0.0;
  NeuralChangeModel a(with_memory, 5), b(without, 5);
  for (int k = 0; k < 40; ++k) {
    a.Observe({{1.0}, 1, 2});
    b.Observe({{1.0}, 1, 2});
  }
  const std::vector<double> x = {1.0};
  const double a_before = a.PredictedChangeProbability(x);
  const double b_before = b.PredictedChangeProbability(x);
  EXPECT_GT(a_before, 0.9);  // 40 changes and ρ = 2 pseudo-experiences at 0.5
  EXPECT_GT(b_before, 0.9);
  a.Observe({{1.0}, 0, 2});
  b.Observe({{1.0}, 0, 2});
  EXPECT_LT(a_before - a.PredictedChangeProbability(x), 0.05);
  EXPECT_GT(b_before - b.PredictedChangeProbability(x), 0.2);
}

TEST(NeuralChangeModel, RejectsBadOptionsAndMismatchedTransitions) {
  NeuralChangeModelOptions bad;
  bad.replay = 0;
  std::string why;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_NE(why.find("replay"), std::string::npos);
  EXPECT_THROW(NeuralChangeModel(bad, 1), std::invalid_argument);
  NeuralChangeModel model(NeuralChangeModelOptions{}, 1);
  model.Observe({{1.0, 0.0}, 0, 3});
  EXPECT_THROW(model.Observe({{1.0, 0.0, 0.0}, 0, 3}), std::invalid_argument);
  EXPECT_THROW(model.Observe({{1.0, 0.0}, 0, 4}), std::invalid_argument);
  EXPECT_THROW(model.Observe({{1.0, 0.0}, 5, 3}), std::invalid_argument);
}

}  // namespace
}  // namespace sera::learning
