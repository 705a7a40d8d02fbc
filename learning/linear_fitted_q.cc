#include "sera/learning/linear_fitted_q.h"

#include "sera/models/field_error.h"
#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace sera::learning {
namespace {

using models::FailWith;
using models::FieldGot;

}  // namespace

bool LinearAviOptions::IsValid(std::string* why) const {
  if (!(gamma >= 0.0 && gamma <= 1.0)) return FailWith(why, "gamma", "[0, 1]", gamma);
  if (!(epsilon >= 0.0 && epsilon <= 1.0)) return FailWith(why, "epsilon", "[0, 1]", epsilon);
  if (!std::isfinite(ridge) || ridge < 0.0) return FailWith(why, "ridge", "a finite value >= 0", ridge);
  if (replay_capacity < 1) return FailWith(why, "replay_capacity", ">= 1", replay_capacity);
  if (fits_per_episode < 1) return FailWith(why, "fits_per_episode", ">= 1", fits_per_episode);
  if (!std::isfinite(convergence_tolerance) || convergence_tolerance <= 0.0) {
    return FailWith(why, "convergence_tolerance", "> 0", convergence_tolerance);
  }
  if (convergence_window < 1) return FailWith(why, "convergence_window", ">= 1", convergence_window);
  return true;
}

LinearFittedQ::LinearFittedQ(int num_features, int num_actions, const LinearAviOptions& options)
    : num_features_(num_features), num_actions_(num_actions), options_(options) {
  if (num_features < 1) {
    throw std::invalid_argument("num_features: expected >= 1, got " + std::to_string(num_features));
  }
  if (num_actions < 1) {
    throw std::invalid_argument("num_actions: expected >= 1, got " + std::to_string(num_actions));
  }
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument(why);
  theta_ = Eigen::MatrixXd::Zero(num_actions, num_features);
  replay_features_.resize(options.replay_capacity, num_features);
  replay_next_.resize(options.replay_capacity, num_features);
  replay_action_.assign(options.replay_capacity, 0);
  replay_reward_.assign(options.replay_capacity, 0.0);
  replay_end_.assign(options.replay_capacity, 0);
}

std::vector<double> LinearFittedQ::ActionValues(std::span<const double> features) const {
  if (static_cast<int>(features.size()) != num_features_) {
    throw std::invalid_argument("features: expected " + std::to_string(num_features_) +
                                " values, got " + std::to_string(features.size()));
  }
  const Eigen::Map<const Eigen::VectorXd> f(features.data(), num_features_);
  const Eigen::VectorXd q = theta_ * f;
  return std::vector<double>(q.data(), q.data() + num_actions_);
}

int LinearFittedQ::Greedy(std::span<const double> features) const {
  const std::vector<double> q = ActionValues(features);
  return static_cast<int>(std::max_element(q.begin(), q.end()) - q.begin());
}

int LinearFittedQ::Act(std::span<const double> features, Rng& rng) const {
  if (rng.Bernoulli(options_.epsilon)) return rng.UniformInt(num_actions_);
  return Greedy(features);
}

void LinearFittedQ::Observe(std::span<const double> features, int action, double reward,
                            std::span<const double> next_features, bool end) {
  if (static_cast<int>(features.size()) != num_features_ ||
      static_cast<int>(next_features.size()) != num_features_) {
    throw std::invalid_argument("features: expected " + std::to_string(num_features_) + " values");
  }
  if (action < 0 || action >= num_actions_) {
    throw std::invalid_argument("action: expected [0, " + std::to_string(num_actions_ - 1) +
                                "], got " + std::to_string(action));
  }
  if (!std::isfinite(reward)) throw std::invalid_argument("reward: expected a finite value");
  for (int j = 0; j < num_features_; ++j) {
    replay_features_(next_, j) = features[j];
    replay_next_(next_, j) = next_features[j];
  }
  replay_action_[next_] = action;
  replay_reward_[next_] = reward;
  replay_end_[next_] = end ? 1 : 0;
  next_ = (next_ + 1) % options_.replay_capacity;
  size_ = std::min(size_ + 1, options_.replay_capacity);
}

double LinearFittedQ::FitOnce() {
  // Targets from the weights before the sweep (one Bellman backup per sweep).
  // One product gives every Q(s', a'); the per-action normal equations are
  // then summed with plain loops, in replay order (no per-row temporaries:
  // this sweep runs after every episode over up to replay_capacity rows).
  const Eigen::MatrixXd old = theta_;
  const int nf = num_features_;
  const Eigen::MatrixXd next_q = replay_next_.topRows(size_) * old.transpose();  // size_ x actions
  std::vector<Eigen::MatrixXd> gram(num_actions_, Eigen::MatrixXd::Zero(nf, nf));
  std::vector<Eigen::VectorXd> rhs(num_actions_, Eigen::VectorXd::Zero(nf));
  std::vector<int> count(num_actions_, 0);
  std::vector<double> f(nf);
  for (int i = 0; i < size_; ++i) {
    for (int j = 0; j < nf; ++j) f[j] = replay_features_(i, j);
    double y = replay_reward_[i];
    if (!replay_end_[i]) y += options_.gamma * next_q.row(i).maxCoeff();
    const int a = replay_action_[i];
    Eigen::MatrixXd& g = gram[a];
    Eigen::VectorXd& b = rhs[a];
    for (int c = 0; c < nf; ++c) {
      const double fc = f[c];
      for (int r = 0; r < nf; ++r) g(r, c) += f[r] * fc;
      b[c] += y * fc;
    }
    ++count[a];
  }
  for (int a = 0; a < num_actions_; ++a) {
    if (count[a] == 0) continue;  // no data: keep what it was
    gram[a].diagonal().array() += options_.ridge;
    theta_.row(a) = gram[a].ldlt().solve(rhs[a]).transpose();
  }
  const double scale = old.cwiseAbs().maxCoeff();
  const double change = (theta_ - old).cwiseAbs().maxCoeff();
  if (scale == 0.0) return change == 0.0 ? 0.0 : std::numeric_limits<double>::infinity();
  return change / scale;
}

double LinearFittedQ::EndEpisode() {
  double change = 0.0;
  for (int k = 0; k < options_.fits_per_episode; ++k) change = FitOnce();
  if (size_ > 0 && change < options_.convergence_tolerance) {
    ++streak_;
  } else {
    streak_ = 0;
  }
  return change;
}

void LinearFittedQ::ClearReplay() {
  size_ = 0;
  next_ = 0;
}

void LinearFittedQ::Clear() {
  theta_.setZero();
  ClearReplay();
  streak_ = 0;
}

void LinearFittedQ::SetWeights(const Eigen::MatrixXd& theta) {
  if (theta.rows() != num_actions_ || theta.cols() != num_features_) {
    throw std::invalid_argument("weights: expected " + std::to_string(num_actions_) + " x " +
                                std::to_string(num_features_));
  }
  theta_ = theta;
}

}  // namespace sera::learning
