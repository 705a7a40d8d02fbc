#pragma once
// The neural environment model of seed §3.5.1, eq. (3.4): a small network
// μ_θ(s^e_{t-1}, s_{t-1}, a_{t-1}) -> s^e_t fitted by least squares to the
// last K experiences with Ceres (automatic differentiation), and the change
// probability p_e estimated from it by counting changes over the K replayed
// experiences plus samples simulated from the network.

#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "learning/environment_model.h"
#include "learning/random.h"

namespace sera::learning {

// The network: one tanh hidden layer and a softmax over the M + 1 states
// reachable from s^e_{t-1} (unchanged, or after the opponent's action m):
//
//   h = tanh(W1 x + b1),   z_0 = 0,   z_m = (W2 h + b2)_m (m = 1..M),
//   μ_θ(x) = softmax(z),
//
// so μ_θ(x)_0 is the predicted probability that nothing changes and
// 1 - μ_θ(x)_0 the predicted change probability. z_0 is pinned to 0 because
// softmax is invariant to a common shift of its logits; with the pin, θ is
// locally identifiable (a fit can recover a known network's parameters).
// s^e_t enters (3.4) as the one-hot vector of its index among those M + 1
// states, so (3.4) is the Brier score, whose minimiser is the true
// conditional distribution.
//
// θ is one flat vector: W1 (hidden x inputs, row-major), b1 (hidden),
// W2 (M x hidden, row-major), b2 (M). Forward() is templated on the scalar
// so Ceres differentiates it with Jets.
//
//   ChangeNetwork net(/*inputs=*/16, /*hidden=*/4, /*changes=*/6);
//   std::vector<double> theta = net.InitialParameters(/*p0=*/0.5, /*scale=*/0.5, rng);
//   std::vector<double> mu(net.num_outputs());
//   net.Forward(theta.data(), x.data(), mu.data());   // mu[0] == 0.5
class ChangeNetwork {
 public:
  ChangeNetwork(int num_inputs, int num_hidden, int num_changes);

  int num_inputs() const { return inputs_; }
  int num_hidden() const { return hidden_; }
  int num_changes() const { return changes_; }
  int num_outputs() const { return changes_ + 1; }
  int num_parameters() const { return hidden_ * inputs_ + hidden_ + changes_ * hidden_ + changes_; }

  // μ_θ(x): `theta` of size num_parameters(), `x` of size num_inputs(),
  // `out` of size num_outputs() (probabilities summing to 1).
  template <class T>
  void Forward(const T* theta, const double* x, T* out) const;

  // W1 uniform in ±scale/sqrt(inputs) (from `rng`), b1 = 0, W2 = 0 and b2 so
  // that every input gets the same prediction: unchanged with 1 - p0, each
  // change with p0 / M. The network starts as the prior "p_e = p0".
  std::vector<double> InitialParameters(double p0, double scale, Rng& rng) const;

 private:
  int inputs_, hidden_, changes_;
};

// One training pair of (3.4): input x and target vector (one-hot of the
// observed outcome, or any distribution for synthetic tests).
struct NetworkSample {
  std::vector<double> input;
  std::vector<double> target;
};

struct NetworkFitOptions {
  int max_iterations = 50;  // Levenberg-Marquardt iterations, >= 1
  // Proximal pull (weight/2)·||θ - center||², 0 = none: see NeuralChangeModel.
  double proximal_weight = 0.0;
  double function_tolerance = 1e-12;
};

struct NetworkFitSummary {
  double initial_cost = 0.0;  // Ceres cost (half the sum of squared residuals)
  double final_cost = 0.0;
  int iterations = 0;
  bool usable = false;  // Ceres reports a usable solution
  std::string message;
};

// Minimises Σ_k ||μ_θ(x_k) - y_k||² (+ the proximal term around `center`,
// which must have num_parameters() entries when proximal_weight > 0) over θ,
// starting from and writing back into `theta`, with Ceres' Levenberg-Marquardt
// and automatic differentiation (ceres::DynamicAutoDiffCostFunction over
// Forward<Jet>). Single-threaded, silent. Throws std::invalid_argument for
// sizes that do not match the network.
NetworkFitSummary FitChangeNetwork(const ChangeNetwork& network,
                                   std::span<const NetworkSample> samples,
                                   const NetworkFitOptions& options,
                                   std::span<const double> center, std::vector<double>& theta);

struct NeuralChangeModelOptions {
  int replay = 4;              // K, experiences replayed in each fit, 1..1000
  int hidden = 4;              // hidden units, 1..64
  // Simulated transitions drawn from μ_θ for each replayed experience,
  // 0..10000. Their Monte Carlo noise, sd sqrt(p(1-p)/(K(1+S))), is the
  // estimate's error floor: 256 keeps it near 0.014 for K = 4.
  int simulated_samples = 256;
  // λ0 of the proximal weight λ_t = λ0·K·n_t (n_t = transitions observed so
  // far), >= 0; 0 fits the last K experiences alone, as (3.4) is written.
  // See NeuralChangeModel for the default.
  double memory = 0.04;
  double initial_change_probability = 0.5;  // p0 of the initial network, in (0, 1)
  double init_scale = 0.5;                  // W1 spread, >= 0
  int max_iterations = 20;                  // per fit, >= 1

  // False with a reason naming the field and its range.
  bool IsValid(std::string* why) const;
};

// The neural environment model of (3.4), with p_e estimated as §3.5.1 says.
//
// After each observed transition:
//  1. Fit. θ_t minimises (3.4) summed over the last K experiences (the
//     replay buffer) plus (λ_t/2)·||θ - θ_{t-1}||², λ_t = λ0·K·n_t,
//     starting from θ_{t-1}. The proximal term makes each fit a
//     stochastic-approximation step of size ~1/n_t: the network keeps what
//     earlier windows taught it and its prediction settles as n_t grows.
//     Each experience is replayed in K fits, and (3.4)'s curvature per
//     experience along the direction that moves the predicted change
//     probability is c ≈ 2(1 + 1/M)·u²(1-u)²(1 + |h|²)/M (u = μ_0); with
//     λ0 ≈ c every experience ends up with a weight ≈ 1/n_t, so the
//     prediction tracks the running frequency of changes as (3.3) does.
//     For the block stacking (M = 6, u ≈ 0.5-0.7) c ≈ 0.035-0.05, hence the
//     default 0.04; `sera learn vol-estimate --nn-memory` shows that
//     larger values freeze the network near its start and smaller ones
//     forget. With λ0 = 0 the fit sees only K experiences and its estimate
//     never settles (variance ~ p(1-p)/K).
//  2. Simulate. For each replayed input x_k, draw `simulated_samples`
//     transitions from μ_θ(x_k): "changed" with probability 1 - μ_θ(x_k)_0.
//  3. Count. p̂_e = (changes among the K replayed real transitions + changes
//     among the simulated ones) / (K + K·simulated_samples), the MLE (3.3)
//     over the enlarged sample.
//
// Why it moves faster than (3.3) early on, and what that costs: the
// simulated samples outnumber the real ones, so p̂_e follows the network's
// prediction, and the network starts at p0 and is pulled toward θ_{t-1} by
// the proximal term: after one observation p̂_e is a blend of p0 and that
// observation instead of (3.3)'s 0 or 1. That is shrinkage toward a prior,
// the same mechanism as BayesChangeModel with a prior mean p0, not extra
// information: the simulated samples carry nothing the K real ones and θ_{t-1}
// did not. It helps when p0 is near the truth and hurts when it is far.
// `sera learn vol-estimate` measures it against MLE and Bayes.
//
// The Monte Carlo draws come from the generator seeded by `seed`; the model
// is deterministic given its seed and observations.
class NeuralChangeModel final : public EnvironmentChangeModel {
 public:
  NeuralChangeModel(const NeuralChangeModelOptions& options, std::uint64_t seed);

  std::string name() const override { return "nn"; }
  void Observe(const EnvironmentTransition& transition) override;
  double ChangeProbability() const override { return estimate_; }
  int num_observations() const override { return observations_; }
  std::unique_ptr<EnvironmentChangeModel> Clone() const override {
    return std::make_unique<NeuralChangeModel>(*this);
  }

  const NeuralChangeModelOptions& options() const { return options_; }
  // The network's own predicted change probability 1 - μ_θ(x)_0 at `x`
  // (p0 before the first observation, whatever x).
  double PredictedChangeProbability(std::span<const double> x) const;
  // The last fit (initial_cost == final_cost == 0 before any).
  const NetworkFitSummary& last_fit() const { return last_fit_; }
  const std::vector<double>& parameters() const { return theta_; }

 private:
  NeuralChangeModelOptions options_;
  Rng rng_;
  std::optional<ChangeNetwork> network_;  // built at the first observation (sizes)
  std::vector<double> theta_;
  std::deque<EnvironmentTransition> replay_;
  NetworkFitSummary last_fit_;
  int observations_ = 0;
  double estimate_;
};

}  // namespace sera::learning
