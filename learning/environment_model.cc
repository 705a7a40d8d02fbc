#include "sera/learning/environment_model.h"

#include <cmath>
#include <stdexcept>

#include "sera/learning/beta_distribution.h"

namespace sera::learning {

void CheckTransition(const EnvironmentTransition& t) {
  if (t.num_changes < 1) {
    throw std::invalid_argument("transition: num_changes (M) must be >= 1, got " +
                                std::to_string(t.num_changes));
  }
  if (t.outcome < 0 || t.outcome > t.num_changes) {
    throw std::invalid_argument("transition: outcome expected 0.." + std::to_string(t.num_changes) +
                                ", got " + std::to_string(t.outcome));
  }
}

MleChangeModel::MleChangeModel(double no_data_estimate) : no_data_estimate_(no_data_estimate) {
  if (!(no_data_estimate >= 0.0 && no_data_estimate <= 1.0)) {
    throw std::invalid_argument("MLE no_data_estimate: expected [0, 1], got " +
                                std::to_string(no_data_estimate));
  }
}

void MleChangeModel::Observe(const EnvironmentTransition& t) {
  CheckTransition(t);
  if (t.changed()) {
    ++changed_;
  } else {
    ++unchanged_;
  }
}

double MleChangeModel::ChangeProbability() const {
  const int n = changed_ + unchanged_;
  if (n == 0) return no_data_estimate_;
  return static_cast<double>(changed_) / static_cast<double>(n);  // eq. (3.3)
}

BayesChangeModel::BayesChangeModel(double prior_a, double prior_b)
    : prior_a_(prior_a), prior_b_(prior_b) {
  if (!(prior_a > 0.0) || !(prior_b > 0.0) || !std::isfinite(prior_a) || !std::isfinite(prior_b)) {
    throw std::invalid_argument("Bayes prior Beta(a, b): expected finite a > 0 and b > 0");
  }
}

void BayesChangeModel::Observe(const EnvironmentTransition& t) {
  CheckTransition(t);
  if (t.changed()) {
    ++changed_;
  } else {
    ++unchanged_;
  }
}

double BayesChangeModel::ChangeProbability() const {
  return posterior_a() / (posterior_a() + posterior_b());
}

BayesChangeModel::Interval BayesChangeModel::CredibleInterval(double level) const {
  if (!(level > 0.0 && level < 1.0)) {
    throw std::invalid_argument("credible interval level: expected (0, 1), got " +
                                std::to_string(level));
  }
  const double tail = 0.5 * (1.0 - level);
  return {BetaQuantile(posterior_a(), posterior_b(), tail),
          BetaQuantile(posterior_a(), posterior_b(), 1.0 - tail)};
}

}  // namespace sera::learning
