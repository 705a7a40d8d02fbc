#pragma once
// Environment-change models of value of learning (seed §3.5.1): what the
// robot believes about how often its environment changes. One interface, so
// that value of learning (and later the self-reflective strategy) takes any
// of them: the MLE of eq. (3.3), the Beta-Bernoulli posterior (the seed's
// own future work, §4.7), and the neural model of eq. (3.4)
// (learning/neural_change_model.h).
//
// The seed numbers ch. 3's equations (2.1)-(2.5); this code cites them as
// (3.1)-(3.5), the chapter they are in.

#include <memory>
#include <string>
#include <vector>

namespace sera::learning {

// One observed step of the environment: what the robot knew before it acted
// and what it found after. The change models see no more than this.
struct EnvironmentTransition {
  // Encoding of (s^e_{t-1}, s_{t-1}, a_{t-1}), the network's input of (3.4).
  // The dynamic block stacking passes s^e_{t-1} only: its changes do not
  // depend on the robot's state and action (§3.5.1 removes them too).
  std::vector<double> features;
  // s^e_t as the index of the opponent's action that produced it from
  // s^e_{t-1}: 0 = unchanged, m in 1..num_changes = change m.
  int outcome = 0;
  int num_changes = 1;  // M

  bool changed() const { return outcome != 0; }
};

// The interface: observe transitions, estimate the change probability p_e.
//
//   std::unique_ptr<EnvironmentChangeModel> model = std::make_unique<MleChangeModel>();
//   model->Observe({features, /*outcome=*/0, /*num_changes=*/6});
//   model->Observe({features, /*outcome=*/3, 6});
//   double p = model->ChangeProbability();   // 0.5
class EnvironmentChangeModel {
 public:
  virtual ~EnvironmentChangeModel() = default;

  // "mle", "bayes", "nn".
  virtual std::string name() const = 0;
  // Learns from one transition. Throws std::invalid_argument when the
  // transition is malformed (outcome outside 0..num_changes, or a feature
  // size or M other than the first transition's).
  virtual void Observe(const EnvironmentTransition& transition) = 0;
  // p̂_e, in [0, 1]; a documented prior value before any observation.
  virtual double ChangeProbability() const = 0;
  // Transitions observed so far.
  virtual int num_observations() const = 0;
  virtual std::unique_ptr<EnvironmentChangeModel> Clone() const = 0;
};

// Throws std::invalid_argument unless 0 <= outcome <= num_changes and
// num_changes >= 1.
void CheckTransition(const EnvironmentTransition& transition);

// Maximum likelihood, eq. (3.3): p̂_e = n_c / (n_c + n_uc), with n_c the
// changed and n_uc the unchanged observations. Undefined without data; it
// then returns `no_data_estimate` (0.5 unless set).
class MleChangeModel final : public EnvironmentChangeModel {
 public:
  explicit MleChangeModel(double no_data_estimate = 0.5);

  std::string name() const override { return "mle"; }
  void Observe(const EnvironmentTransition& transition) override;
  double ChangeProbability() const override;
  int num_observations() const override { return changed_ + unchanged_; }
  std::unique_ptr<EnvironmentChangeModel> Clone() const override {
    return std::make_unique<MleChangeModel>(*this);
  }

  int changed() const { return changed_; }      // n_c
  int unchanged() const { return unchanged_; }  // n_uc

 private:
  double no_data_estimate_;
  int changed_ = 0;
  int unchanged_ = 0;
};

// Beta-Bernoulli: prior Beta(a0, b0) on p_e, posterior
// Beta(a0 + n_c, b0 + n_uc); ChangeProbability() is the posterior mean
// (a0 + n_c) / (a0 + b0 + n), and CredibleInterval() the equal-tailed
// interval. Beta(1, 1) (uniform) unless set; a0 = b0 -> 0 recovers (3.3).
class BayesChangeModel final : public EnvironmentChangeModel {
 public:
  explicit BayesChangeModel(double prior_a = 1.0, double prior_b = 1.0);

  std::string name() const override { return "bayes"; }
  void Observe(const EnvironmentTransition& transition) override;
  double ChangeProbability() const override;
  int num_observations() const override { return changed_ + unchanged_; }
  std::unique_ptr<EnvironmentChangeModel> Clone() const override {
    return std::make_unique<BayesChangeModel>(*this);
  }

  double posterior_a() const { return prior_a_ + changed_; }
  double posterior_b() const { return prior_b_ + unchanged_; }
  struct Interval {
    double lower = 0.0;
    double upper = 1.0;
  };
  // The central `level` credible interval of the posterior, level in (0, 1).
  Interval CredibleInterval(double level = 0.95) const;

 private:
  double prior_a_;
  double prior_b_;
  int changed_ = 0;
  int unchanged_ = 0;
};

}  // namespace sera::learning
