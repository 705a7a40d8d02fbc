// The change-probability estimators of §3.5.1 against their closed forms,
// and all three converging to p_e on long runs.
#include "sera/learning/environment_model.h"

#include <cmath>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "sera/learning/beta_distribution.h"
#include "sera/learning/vol_experiment.h"
#include "sera/models/dynamic_block_stacking.h"

namespace sera::learning {
namespace {

EnvironmentTransition T(int outcome) { return {{1.0, 0.0}, outcome, 6}; }

TEST(MleChangeModel, IsTheChangedShareOfEquation33) {
  MleChangeModel mle;
  EXPECT_DOUBLE_EQ(mle.ChangeProbability(), 0.5);  // no data: the documented value
  const int outcomes[] = {0, 3, 0, 0, 6, 0, 1};
  int changed = 0;
  for (int k = 0; k < 7; ++k) {
    mle.Observe(T(outcomes[k]));
    changed += outcomes[k] != 0;
    EXPECT_DOUBLE_EQ(mle.ChangeProbability(), static_cast<double>(changed) / (k + 1)) << k;
  }
  EXPECT_EQ(mle.changed(), 3);
  EXPECT_EQ(mle.unchanged(), 4);
  EXPECT_EQ(mle.num_observations(), 7);
  EXPECT_DOUBLE_EQ(MleChangeModel(0.2).ChangeProbability(), 0.2);
  EXPECT_THROW(MleChangeModel(1.5), std::invalid_argument);
}

TEST(BayesChangeModel, PosteriorMeanIsClosedForm) {
  BayesChangeModel uniform;
  EXPECT_DOUBLE_EQ(uniform.ChangeProbability(), 0.5);
  BayesChangeModel b(2.0, 3.0);
  for (int o : {1, 0, 0, 2, 0}) b.Observe(T(o));
  EXPECT_DOUBLE_EQ(b.posterior_a(), 4.0);
  EXPECT_DOUBLE_EQ(b.posterior_b(), 6.0);
  EXPECT_DOUBLE_EQ(b.ChangeProbability(), 0.4);  // (2 + 2) / (5 + 5)
  EXPECT_THROW(BayesChangeModel(0.0, 1.0), std::invalid_argument);
}

TEST(BayesChangeModel, CredibleIntervalIsTheBetaQuantiles) {
  // Beta(1 + 0, 1 + n): CDF 1 - (1 - x)^(n+1), so the quantile is closed form.
  BayesChangeModel b;
  for (int k = 0; k < 4; ++k) b.Observe(T(0));
  const BayesChangeModel::Interval i = b.CredibleInterval(0.9);
  EXPECT_NEAR(i.lower, 1.0 - std::pow(0.95, 1.0 / 5.0), 1e-10);
  EXPECT_NEAR(i.upper, 1.0 - std::pow(0.05, 1.0 / 5.0), 1e-10);
  EXPECT_THROW(b.CredibleInterval(1.0), std::invalid_argument);
}

TEST(BetaDistribution, CdfAndQuantileMatchClosedForms) {
  for (double x : {0.0, 0.1, 0.37, 0.5, 0.9, 1.0}) {
    EXPECT_NEAR(RegularizedIncompleteBeta(1.0, 1.0, x), x, 1e-13);
    EXPECT_NEAR(RegularizedIncompleteBeta(3.0, 1.0, x), x * x * x, 1e-13);
    EXPECT_NEAR(RegularizedIncompleteBeta(1.0, 4.0, x), 1.0 - std::pow(1.0 - x, 4.0), 1e-13);
    EXPECT_NEAR(RegularizedIncompleteBeta(2.0, 2.0, x), 3 * x * x - 2 * x * x * x, 1e-13);
  }
  // Symmetric Beta: median 1/2; Beta(0.5, 0.5) is the arcsine law.
  EXPECT_NEAR(BetaQuantile(7.5, 7.5, 0.5), 0.5, 1e-12);
  const double pi = std::acos(-1.0);
  EXPECT_NEAR(RegularizedIncompleteBeta(0.5, 0.5, 0.25), 2.0 / pi * std::asin(0.5), 1e-12);
  EXPECT_NEAR(BetaQuantile(3.0, 1.0, 0.125), 0.5, 1e-12);
  EXPECT_NEAR(BetaQuantile(40.0, 60.0, RegularizedIncompleteBeta(40.0, 60.0, 0.43)), 0.43, 1e-10);
  EXPECT_THROW(RegularizedIncompleteBeta(-1.0, 1.0, 0.5), std::invalid_argument);
  EXPECT_THROW(RegularizedIncompleteBeta(1.0, 1.0, 1.5), std::invalid_argument);
  EXPECT_THROW(BetaQuantile(1.0, 1.0, -0.1), std::invalid_argument);
}

TEST(EnvironmentChangeModel, RejectsMalformedTransitions) {
  MleChangeModel mle;
  EXPECT_THROW(mle.Observe({{1.0}, 7, 6}), std::invalid_argument);
  EXPECT_THROW(mle.Observe({{1.0}, -1, 6}), std::invalid_argument);
  EXPECT_THROW(mle.Observe({{1.0}, 0, 0}), std::invalid_argument);
  BayesChangeModel bayes;
  EXPECT_THROW(bayes.Observe({{1.0}, 9, 6}), std::invalid_argument);
}

TEST(EnvironmentChangeModel, EveryEstimatorConvergesToPeOnLongRuns) {
  const models::DynamicBlockStacking env;
  VolSettings settings;
  const EstimatorSpec specs[] = {{"MLE", ChangeModelKind::kMle, 4},
                                 {"NN K=1", ChangeModelKind::kNeural, 1},
                                 {"NN K=4", ChangeModelKind::kNeural, 4},
                                 {"Bayes", ChangeModelKind::kBayes, 4}};
  for (double pe : {0.1, 0.3}) {
    settings.change_probability = pe;
    constexpr int kEpisodes = 800;
    const auto estimates = RunEstimation(env, specs, settings, kEpisodes, 2, 5);
    for (std::size_t m = 0; m < std::size(specs); ++m) {
      for (const std::vector<double>& run : estimates[m]) {
        ASSERT_EQ(run.size(), static_cast<std::size_t>(kEpisodes));
        // MLE and Bayes: 3.5 binomial standard deviations after 800
        // observations (0.037 at 0.3). The network is noisier: its replayed
        // experiences weigh K-fold, its hidden layer moves with every fit and
        // its Monte Carlo draws add sd ~0.01, so it gets 0.06. Both are far
        // from where every estimator starts (0.5).
        const double tolerance = specs[m].kind == ChangeModelKind::kNeural
                                     ? 0.06
                                     : 3.5 * std::sqrt(pe * (1 - pe) / kEpisodes) + 0.005;
        EXPECT_NEAR(run.back(), pe, tolerance) << specs[m].label << " at p_e " << pe;
      }
    }
  }
}

}  // namespace
}  // namespace sera::learning
