#pragma once
// Approximate value iteration with a value linear in features (seed §2.3.2,
// eqs. (2.2)-(2.5)): Q(s, a) = θ_a^T F(s), one weight vector per action, so
// that Q(s, a) = r(s) + γ Σ_s' P_sa(s') V(s') — the inner term of (2.4)-(2.5)
// — is estimated from observed transitions, and π(s) = argmax_a Q(s, a).
// This is fitted Q-iteration (Ernst, Geurts & Wehenkel 2005; Ng's CS229 notes
// on fitted value iteration use the same linear form): model-free, so the
// environment needs no snapshot/restore.
//
// Agent-style, for a loop someone else owns: per decision epoch Act() picks
// an ε-greedy action and Observe() stores (F(s), a, R, F(s'), end) in a
// replay buffer; EndEpisode() refits every θ_a by ridge least squares on
// targets y = R + γ max_a' θ_a'^T F(s') (no bootstrap at an end) and updates
// the convergence test: the largest weight change relative to the largest
// weight stays below `convergence_tolerance` for `convergence_window`
// consecutive episodes (A24 of the notes).
//
//   learning::LinearFittedQ q(5, 9, learning::LinearAviOptions{});
//   learning::Rng rng(1);
//   int a = q.Act(features, rng);
//   q.Observe(features, a, reward, next_features, /*end=*/false);
//   q.EndEpisode();
//   if (q.Converged()) { /* stop learning */ }

#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "sera/learning/random.h"

namespace sera::learning {

struct LinearAviOptions {
  double gamma = 0.99;    // discount per decision epoch (L145, L228), [0, 1]
  double epsilon = 0.1;   // ε-greedy exploration (A13), [0, 1]
  double ridge = 1e-6;    // λ of (X^T X + λ I) θ = X^T y, >= 0
  int replay_capacity = 50000;  // transitions kept (oldest dropped first), >= 1
  int fits_per_episode = 1;     // fitting sweeps at EndEpisode, >= 1
  double convergence_tolerance = 1e-3;  // relative weight change, > 0
  int convergence_window = 10;          // consecutive episodes, >= 1

  // False with a reason naming the field and its range.
  bool IsValid(std::string* why) const;
};

class LinearFittedQ {
 public:
  // Throws std::invalid_argument for num_features < 1, num_actions < 1 or
  // invalid options. Weights start at zero.
  LinearFittedQ(int num_features, int num_actions, const LinearAviOptions& options);

  int num_features() const { return num_features_; }
  int num_actions() const { return num_actions_; }
  const LinearAviOptions& options() const { return options_; }

  // Q(s, a) for every a; `features` has num_features() entries.
  std::vector<double> ActionValues(std::span<const double> features) const;
  // argmax_a Q(s, a), the lowest index on ties (deterministic evaluation).
  int Greedy(std::span<const double> features) const;
  // ε-greedy: a uniform random action with probability ε, else Greedy.
  int Act(std::span<const double> features, Rng& rng) const;

  // Stores one transition; `end` marks a failure or the end of the task (no
  // bootstrap from `next_features`).
  void Observe(std::span<const double> features, int action, double reward,
               std::span<const double> next_features, bool end);
  // Refits the weights (fits_per_episode sweeps) and updates the convergence
  // test. Returns the relative weight change of the last sweep (infinity when
  // the weights were all zero before it).
  double EndEpisode();
  bool Converged() const { return streak_ >= options_.convergence_window; }
  // Restarts the convergence test (the streak back to 0).
  void ResetConvergence() { streak_ = 0; }
  void ClearReplay();
  // Zero weights, empty replay, convergence restarted.
  void Clear();

  // num_actions() x num_features(): row a is θ_a.
  const Eigen::MatrixXd& weights() const { return theta_; }
  // Throws std::invalid_argument on a size mismatch.
  void SetWeights(const Eigen::MatrixXd& theta);
  int replay_size() const { return size_; }

 private:
  double FitOnce();

  int num_features_;
  int num_actions_;
  LinearAviOptions options_;
  Eigen::MatrixXd theta_;
  // Replay ring: features and next features row-wise.
  Eigen::MatrixXd replay_features_;
  Eigen::MatrixXd replay_next_;
  std::vector<int> replay_action_;
  std::vector<double> replay_reward_;
  std::vector<char> replay_end_;
  int size_ = 0;
  int next_ = 0;
  int streak_ = 0;
};

}  // namespace sera::learning
