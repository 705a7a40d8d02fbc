#include "sera/learning/neural_change_model.h"

#include <array>
#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>

#include <ceres/ceres.h>
#include <ceres/dynamic_autodiff_cost_function.h>
#include <ceres/normal_prior.h>

namespace sera::learning {
namespace {

constexpr int kMaxHidden = 64;
// Derivatives per pass of Ceres' dynamic autodiff.
constexpr int kStride = 8;

// One sample's residuals of (3.4): μ_θ(x) - y.
struct SampleResidual {
  const ChangeNetwork* network;
  const NetworkSample* sample;

  template <class T>
  bool operator()(T const* const* parameters, T* residuals) const {
    network->Forward(parameters[0], sample->input.data(), residuals);
    const double scale = std::sqrt(sample->weight);
    for (int k = 0; k < network->num_outputs(); ++k) {
      residuals[k] = scale * (residuals[k] - T(sample->target[static_cast<std::size_t>(k)]));
    }
    return true;
  }
};

}  // namespace

ChangeNetwork::ChangeNetwork(int num_inputs, int num_hidden, int num_changes)
    : inputs_(num_inputs), hidden_(num_hidden), changes_(num_changes) {
  if (num_inputs < 1) {
    throw std::invalid_argument("network inputs: expected >= 1, got " + std::to_string(num_inputs));
  }
  if (num_hidden < 1 || num_hidden > kMaxHidden) {
    throw std::invalid_argument("network hidden units: expected 1.." + std::to_string(kMaxHidden) +
                                ", got " + std::to_string(num_hidden));
  }
  if (num_changes < 1) {
    throw std::invalid_argument("network changes M: expected >= 1, got " +
                                std::to_string(num_changes));
  }
}

template <class T>
void ChangeNetwork::Forward(const T* theta, const double* x, T* out) const {
  using std::tanh;
  const int outputs = num_outputs();
  const T* w1 = theta;
  const T* b1 = w1 + hidden_ * inputs_;
  const T* w2 = b1 + hidden_;
  const T* b2 = w2 + outputs * hidden_;
  std::array<T, kMaxHidden> h;
  for (int j = 0; j < hidden_; ++j) {
    T a = b1[j];
    for (int d = 0; d < inputs_; ++d) {
      if (x[d] != 0.0) a += w1[j * inputs_ + d] * x[d];  // inputs are mostly one-hot
    }
    h[static_cast<std::size_t>(j)] = tanh(a);
  }
  for (int k = 0; k < outputs; ++k) {
    T z = b2[k];
    for (int j = 0; j < hidden_; ++j) z += w2[k * hidden_ + j] * h[static_cast<std::size_t>(j)];
    out[k] = z;
  }
}

template void ChangeNetwork::Forward<double>(const double*, const double*, double*) const;

std::vector<double> ChangeNetwork::InitialParameters(double p0, double scale, Rng& rng) const {
  if (!(p0 > 0.0 && p0 < 1.0)) {
    throw std::invalid_argument("initial change probability p0: expected (0, 1), got " +
                                std::to_string(p0));
  }
  std::vector<double> theta(static_cast<std::size_t>(num_parameters()), 0.0);
  const double spread = scale / std::sqrt(static_cast<double>(inputs_));
  for (int i = 0; i < hidden_ * inputs_; ++i) {
    theta[static_cast<std::size_t>(i)] = spread * (2.0 * rng.Uniform01() - 1.0);
  }
  const int b2 = output_bias_offset();
  theta[static_cast<std::size_t>(b2)] = 1.0 - p0;
  for (int m = 1; m <= changes_; ++m) theta[static_cast<std::size_t>(b2 + m)] = p0 / changes_;
  return theta;
}

namespace {

void CheckSample(const ChangeNetwork& network, const NetworkSample& s) {
  if (!(s.weight > 0.0) || !std::isfinite(s.weight)) {
    throw std::invalid_argument("FitChangeNetwork: a sample weight must be finite and > 0");
  }
  if (static_cast<int>(s.input.size()) != network.num_inputs() ||
      static_cast<int>(s.target.size()) != network.num_outputs()) {
    throw std::invalid_argument("FitChangeNetwork: a sample has " + std::to_string(s.input.size()) +
                                " inputs and " + std::to_string(s.target.size()) +
                                " targets, the network " + std::to_string(network.num_inputs()) +
                                " and " + std::to_string(network.num_outputs()));
  }
}

std::unique_ptr<ceres::DynamicAutoDiffCostFunction<SampleResidual, kStride>> SampleCost(
    const ChangeNetwork& network, const NetworkSample& sample) {
  auto cost = std::make_unique<ceres::DynamicAutoDiffCostFunction<SampleResidual, kStride>>(
      new SampleResidual{&network, &sample});
  cost->AddParameterBlock(network.num_parameters());
  cost->SetNumResiduals(network.num_outputs());
  return cost;
}

}  // namespace

NetworkFitSummary FitChangeNetwork(const ChangeNetwork& network,
                                   std::span<const NetworkSample> samples,
                                   const NetworkFitOptions& options, const NetworkPrior* prior,
                                   std::vector<double>& theta) {
  const int p = network.num_parameters();
  if (static_cast<int>(theta.size()) != p) {
    throw std::invalid_argument("FitChangeNetwork: theta has " + std::to_string(theta.size()) +
                                " entries, the network " + std::to_string(p));
  }
  if (options.max_iterations < 1) {
    throw std::invalid_argument("FitChangeNetwork: max_iterations must be >= 1");
  }
  if (prior != nullptr &&
      (prior->sqrt_information.rows() != p || prior->sqrt_information.cols() != p ||
       static_cast<int>(prior->center.size()) != p)) {
    throw std::invalid_argument("FitChangeNetwork: the prior needs a " + std::to_string(p) + "x" +
                                std::to_string(p) + " square root of information and a center of " +
                                std::to_string(p));
  }
  for (const NetworkSample& s : samples) CheckSample(network, s);
  NetworkFitSummary summary;
  if (samples.empty() && prior == nullptr) {
    summary.usable = true;
    summary.message = "nothing to fit";
    return summary;
  }
  ceres::Problem problem;
  problem.AddParameterBlock(theta.data(), p);
  for (const NetworkSample& s : samples) {
    problem.AddResidualBlock(SampleCost(network, s).release(), nullptr, theta.data());
  }
  if (prior != nullptr) {
    const ceres::Matrix a = prior->sqrt_information;
    const ceres::Vector b = Eigen::Map<const Eigen::VectorXd>(prior->center.data(), p);
    problem.AddResidualBlock(new ceres::NormalPrior(a, b), nullptr, theta.data());
  }
  ceres::Solver::Options solver;
  solver.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
  solver.max_num_iterations = options.max_iterations;
  solver.function_tolerance = options.function_tolerance;
  solver.logging_type = ceres::SILENT;
  solver.minimizer_progress_to_stdout = false;
  solver.num_threads = 1;
  ceres::Solver::Summary result;
  ceres::Solve(solver, &problem, &result);
  summary.initial_cost = result.initial_cost;
  summary.final_cost = result.final_cost;
  summary.iterations = static_cast<int>(result.iterations.size());
  summary.usable = result.IsSolutionUsable();
  summary.message = result.message;
  return summary;
}

bool NeuralChangeModelOptions::IsValid(std::string* why) const {
  auto fail = [why](const std::string& message) {
    if (why != nullptr) *why = message;
    return false;
  };
  if (replay < 1 || replay > 1000) {
    return fail("replay: expected K in 1..1000, got " + std::to_string(replay));
  }
  if (hidden < 1 || hidden > kMaxHidden) {
    return fail("hidden: expected 1.." + std::to_string(kMaxHidden) + ", got " +
                std::to_string(hidden));
  }
  if (simulated_samples < 0 || simulated_samples > 10000) {
    return fail("simulated_samples: expected 0..10000, got " + std::to_string(simulated_samples));
  }
  if (!(memory >= 0.0 && memory <= 1.0)) {
    return fail("memory: expected [0, 1], got " + std::to_string(memory));
  }
  if (!(prior_weight > 0.0) || !std::isfinite(prior_weight)) {
    return fail("prior_weight: expected a finite number > 0, got " + std::to_string(prior_weight));
  }
  if (!(initial_change_probability > 0.0 && initial_change_probability < 1.0)) {
    return fail("initial_change_probability: expected (0, 1), got " +
                std::to_string(initial_change_probability));
  }
  if (!(init_scale >= 0.0) || !std::isfinite(init_scale)) {
    return fail("init_scale: expected a finite number >= 0, got " + std::to_string(init_scale));
  }
  if (max_iterations < 1 || max_iterations > 10000) {
    return fail("max_iterations: expected 1..10000, got " + std::to_string(max_iterations));
  }
  return true;
}

NeuralChangeModel::NeuralChangeModel(const NeuralChangeModelOptions& options, std::uint64_t seed)
    : options_(options), rng_(seed), estimate_(options.initial_change_probability) {
  std::string why;
  if (!options_.IsValid(&why)) throw std::invalid_argument("neural change model: " + why);
}

double NeuralChangeModel::PredictedChangeProbability(std::span<const double> x) const {
  if (!network_) return options_.initial_change_probability;
  if (static_cast<int>(x.size()) != network_->num_inputs()) {
    throw std::invalid_argument("neural change model: input of size " + std::to_string(x.size()) +
                                ", expected " + std::to_string(network_->num_inputs()));
  }
  std::vector<double> mu(static_cast<std::size_t>(network_->num_outputs()));
  network_->Forward(theta_.data(), x.data(), mu.data());
  return std::clamp(1.0 - mu[0], 0.0, 1.0);
}

NetworkSample NeuralChangeModel::SampleOf(const EnvironmentTransition& t) const {
  NetworkSample s{t.features, std::vector<double>(static_cast<std::size_t>(t.num_changes + 1), 0.0)};
  s.target[static_cast<std::size_t>(t.outcome)] = 1.0;
  return s;
}

void NeuralChangeModel::Observe(const EnvironmentTransition& t) {
  CheckTransition(t);
  if (!network_) {
    if (t.features.empty()) throw std::invalid_argument("neural change model: empty features");
    network_.emplace(static_cast<int>(t.features.size()), options_.hidden, t.num_changes);
    theta_ = network_->InitialParameters(options_.initial_change_probability, options_.init_scale,
                                         rng_);
  } else if (static_cast<int>(t.features.size()) != network_->num_inputs() ||
             t.num_changes != network_->num_changes()) {
    throw std::invalid_argument("neural change model: transition with " +
                                std::to_string(t.features.size()) + " features and M = " +
                                std::to_string(t.num_changes) + ", expected " +
                                std::to_string(network_->num_inputs()) + " and " +
                                std::to_string(network_->num_changes()));
  }
  replay_.push_back(t);
  if (static_cast<int>(replay_.size()) > options_.replay) replay_.pop_front();
  ++observations_;

  // 1. Fit (3.4) over the replay buffer at weight 1/K, pulled toward θ_{t-1}
  // with λ_t = ρ + memory·(n_t - |buffer|/K).
  const double k = static_cast<double>(options_.replay);
  std::vector<NetworkSample> samples;
  samples.reserve(replay_.size());
  for (const EnvironmentTransition& r : replay_) {
    samples.push_back(SampleOf(r));
    samples.back().weight = 1.0 / k;
  }
  const int p = network_->num_parameters();
  const double absorbed = observations_ - static_cast<double>(replay_.size()) / k;
  const double weight = options_.prior_weight + options_.memory * absorbed;
  const NetworkPrior prior{std::sqrt(weight) * Eigen::MatrixXd::Identity(p, p), theta_};
  NetworkFitOptions fit;
  fit.max_iterations = options_.max_iterations;
  const std::vector<double> previous = theta_;
  last_fit_ = FitChangeNetwork(*network_, samples, fit, &prior, theta_);
  if (!last_fit_.usable) theta_ = previous;  // keep the last good network

  // 2.-3. Simulate from μ_θ at the replayed inputs and count with (3.3).
  std::vector<double> mu(static_cast<std::size_t>(network_->num_outputs()));
  long changes = 0, total = 0;
  for (const EnvironmentTransition& r : replay_) {
    changes += r.changed() ? 1 : 0;
    ++total;
    network_->Forward(theta_.data(), r.features.data(), mu.data());
    const double q = std::clamp(1.0 - mu[0], 0.0, 1.0);
    for (int k = 0; k < options_.simulated_samples; ++k) changes += rng_.Bernoulli(q) ? 1 : 0;
    total += options_.simulated_samples;
  }
  estimate_ = static_cast<double>(changes) / static_cast<double>(total);
}

}  // namespace sera::learning
