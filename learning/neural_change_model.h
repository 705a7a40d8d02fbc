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

#include <Eigen/Core>

#include "sera/learning/environment_model.h"
#include "sera/learning/random.h"

namespace sera::learning {

// The network: one tanh hidden layer and a linear output for each of the
// M + 1 states reachable from s^e_{t-1} (unchanged, or after the opponent's
// action m):
//
//   h = tanh(W1 x + b1),   μ_θ(x) = W2 h + b2   (M + 1 outputs).
//
// s^e_t enters (3.4) as the one-hot vector of its index among those M + 1
// states, so (3.4) is a least-squares regression of that vector on x: its
// minimiser is the conditional probability of each next state, μ_θ(x)_0
// estimates the probability that nothing changes and 1 - μ_θ(x)_0 the change
// probability (clipped to [0, 1] where it is used as one). The outputs are
// linear, not a softmax, so that (3.4) stays quadratic in the output layer
// and its curvature in the output biases is 1 per experience whatever θ is
// (a softmax saturates, and a saturated network is moved by one experience
// as much as by a hundred; see NeuralChangeModel).
//
// θ is one flat vector: W1 (hidden x inputs, row-major), b1 (hidden),
// W2 ((M+1) x hidden, row-major), b2 (M+1). Forward() is templated on the
// scalar so Ceres differentiates it with Jets.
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
  int num_parameters() const {
    return hidden_ * inputs_ + hidden_ + num_outputs() * hidden_ + num_outputs();
  }
  // Index in θ of b2, the output biases.
  int output_bias_offset() const { return hidden_ * inputs_ + hidden_ + num_outputs() * hidden_; }

  // μ_θ(x): `theta` of size num_parameters(), `x` of size num_inputs(),
  // `out` of size num_outputs().
  template <class T>
  void Forward(const T* theta, const double* x, T* out) const;

  // W1 uniform in ±scale/sqrt(inputs) (from `rng`), b1 = 0, W2 = 0 and
  // b2 = (1 - p0, p0/M, ..., p0/M): every input gets the prediction
  // "unchanged with 1 - p0, each change with p0/M". The network starts as
  // the prior "p_e = p0".
  std::vector<double> InitialParameters(double p0, double scale, Rng& rng) const;

 private:
  int inputs_, hidden_, changes_;
};

// One training pair of (3.4): input x and target vector (one-hot of the
// observed outcome, or any vector for synthetic tests), and its weight in
// the sum of squares (> 0).
struct NetworkSample {
  std::vector<double> input;
  std::vector<double> target;
  double weight = 1.0;
};

struct NetworkFitOptions {
  int max_iterations = 50;  // Levenberg-Marquardt iterations, >= 1
  double function_tolerance = 1e-12;
};

// A Gaussian prior on θ as the quadratic (1/2)·||R (θ - center)||²; R is the
// square root of the information matrix (num_parameters() square).
struct NetworkPrior {
  Eigen::MatrixXd sqrt_information;
  std::vector<double> center;
};

struct NetworkFitSummary {
  double initial_cost = 0.0;  // Ceres cost (half the sum of squared residuals)
  double final_cost = 0.0;
  int iterations = 0;
  bool usable = false;  // Ceres reports a usable solution
  std::string message;
};

// Minimises (1/2)·Σ_k w_k ||μ_θ(x_k) - y_k||² (+ the prior's quadratic, when
// `prior` is not null) over θ, starting from and writing back into `theta`,
// with Ceres' Levenberg-Marquardt. The network's residuals are
// differentiated automatically (ceres::DynamicAutoDiffCostFunction over
// Forward<Jet>); the prior is Ceres' own linear ceres::NormalPrior.
// Single-threaded, silent. Throws std::invalid_argument for sizes that do not
// match the network.
NetworkFitSummary FitChangeNetwork(const ChangeNetwork& network,
                                   std::span<const NetworkSample> samples,
                                   const NetworkFitOptions& options, const NetworkPrior* prior,
                                   std::vector<double>& theta);

struct NeuralChangeModelOptions {
  int replay = 4;  // K, experiences replayed in each fit, 1..1000
  int hidden = 4;  // hidden units, 1..64
  // Simulated transitions drawn from μ_θ for each replayed experience,
  // 0..10000. Their Monte Carlo noise, sd sqrt(p(1-p)/(K(1+S))), is part of
  // the estimate's error: 256 keeps it near 0.014 for K = 4 at p_e 0.3.
  int simulated_samples = 256;
  // How much the experiences that have left the replay buffer count in the
  // pull toward the previous network, [0, 1] (see NeuralChangeModel): 1 keeps
  // them all, 0 forgets them at a constant rate.
  double memory = 1.0;
  // ρ, the pull's weight before any experience has left the buffer, > 0:
  // ρ experiences' worth of the initial network (see NeuralChangeModel).
  double prior_weight = 2.0;
  double initial_change_probability = 0.5;  // p0 of the initial network, in (0, 1)
  double init_scale = 0.5;                  // W1 spread, >= 0
  int max_iterations = 20;                  // per fit, 1..10000

  // False with a reason naming the field and its range.
  bool IsValid(std::string* why) const;
};

// The neural environment model of (3.4), with p_e estimated as §3.5.1 says.
//
// After each observed transition:
//  1. Fit. θ_t minimises (3.4) over the last K experiences (the replay
//     buffer), each weighted 1/K, plus (λ_t/2)·||θ - θ_{t-1}||², starting
//     from θ_{t-1}, with λ_t = ρ + memory·(n_t - |buffer|/K) (n_t
//     experiences so far). Each experience is replayed in K fits at weight
//     1/K, so it counts once in all; the pull toward θ_{t-1} stands for all
//     that earlier fits absorbed. (3.4) has curvature 1 per unit weight in
//     each output bias, so with memory 1 the output biases follow the
//     running mean of the one-hot targets with ρ pseudo-experiences at p0
//     (the running share of changes with a prior, as Beta-Bernoulli),
//     exactly for K = 1 and with each experience entering over K steps for
//     K > 1. The hidden layer gets the same pull, so its steps shrink like
//     1/n_t too (stochastic approximation) and the network settles. With
//     memory 0 (λ_t = ρ) it keeps refitting the last K experiences and its
//     estimate never settles.
//  2. Simulate. For each replayed input x_k, draw `simulated_samples`
//     transitions from μ_θ(x_k): "changed" with probability 1 - μ_θ(x_k)_0,
//     clipped to [0, 1].
//  3. Count. p̂_e = (changes among the K replayed real transitions + changes
//     among the simulated ones) / (K + K·simulated_samples), the MLE (3.3)
//     over the enlarged sample.
//
// Why it moves faster than (3.3) early on, and what that costs: the
// simulated samples outnumber the real ones, so p̂_e follows the network's
// prediction, and the network starts at p0 and is held near it by ρ: after one observation p̂_e is a blend of p0 and that observation
// instead of (3.3)'s 0 or 1. That is shrinkage toward a prior, the same
// mechanism as BayesChangeModel with a prior mean p0, not extra information:
// the simulated samples carry nothing that the experiences and the prior did
// not. It helps when p0 is near the truth and hurts when it is far; the Monte
// Carlo draws add their own noise. `sera learn vol-estimate` measures it
// against MLE and Bayes.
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
  // The network's own predicted change probability 1 - μ_θ(x)_0 at `x`,
  // clipped to [0, 1] (p0 before the first observation, whatever x).
  double PredictedChangeProbability(std::span<const double> x) const;
  // The last fit (initial_cost == final_cost == 0 before any).
  const NetworkFitSummary& last_fit() const { return last_fit_; }
  const std::vector<double>& parameters() const { return theta_; }

 private:
  NetworkSample SampleOf(const EnvironmentTransition& t) const;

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
