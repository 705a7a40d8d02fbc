#pragma once
// The value-of-learning experiments of seed §3.6 (Table 3.1, Figures
// 3.3-3.6): a robot whose environment keeps changing decides at each time
// step whether to re-learn; always learning and no learning are the
// baselines.

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "sera/learning/environment_model.h"
#include "sera/learning/neural_change_model.h"
#include "sera/learning/q_learning.h"
#include "sera/learning/statistics.h"
#include "sera/learning/value_of_learning.h"
#include "sera/models/changing_environment.h"

namespace sera::learning {

// When the robot learns.
enum class VolStrategy {
  kAlways,       // re-learn at every time step
  kNever,        // learn only after a failure (the failure check)
  kOptimistic,   // VOL, eq. (3.5) with the optimistic I_G, I_C
  kRealistic,    // ... realistic
  kPessimistic,  // ... pessimistic
};
inline constexpr VolStrategy kAllVolStrategies[] = {VolStrategy::kAlways, VolStrategy::kNever,
                                                    VolStrategy::kOptimistic, VolStrategy::kRealistic,
                                                    VolStrategy::kPessimistic};
// "always", "never", "optimistic", "realistic", "pessimistic".
std::string_view VolStrategyName(VolStrategy strategy);
std::optional<VolStrategy> ParseVolStrategy(std::string_view name);
// The form of a VOL strategy; nullopt for the baselines.
std::optional<VolForm> FormOf(VolStrategy strategy);

// Which environment-change model VOL uses.
enum class ChangeModelKind { kMle, kNeural, kBayes };
inline constexpr ChangeModelKind kAllChangeModels[] = {ChangeModelKind::kMle,
                                                       ChangeModelKind::kNeural,
                                                       ChangeModelKind::kBayes};
// "mle", "nn", "bayes".
std::string_view ChangeModelName(ChangeModelKind kind);
std::optional<ChangeModelKind> ParseChangeModel(std::string_view name);

// The settings of one VOL experiment; defaults are §3.6.1's (γ 0.99, α 0.2,
// ε 0.1, ε_safety 0, 100 time steps) with p_e = 0.3 (Figure 3.3's).
struct VolSettings {
  int steps = 100;                  // time steps T of a run, 1..100000
  double change_probability = 0.3;  // p_e, the truth the robot does not know, [0, 1]
  QLearningParams learning{0.2, 0.99, 0.1, 0.0};
  double safety = 0.0;  // ε_safety of (3.5), finite
  // A learning phase (and the initial one) runs Q-learning episodes until the
  // greedy policy has reached the goal along a shortest path, with a unique
  // argmax on the way, at the end of this many consecutive episodes
  // (ConvergenceCheck of the reset issue), 1..max_learning_episodes.
  int converge_window = 10;
  int max_learning_episodes = 5000;  // a phase that has not converged stops here
  int max_steps_per_episode = 50;    // 1..10^6
  // How a learning phase after t = 0 starts: false continues Q-learning from
  // the current Q-table (the seed's cost indicator counts failures of "the
  // action following the current policy" during learning, so the current
  // policy is what learning starts from); true clears it and learns a new
  // policy from scratch.
  bool relearn_from_scratch = false;
  NeuralChangeModelOptions nn;
  double bayes_prior_a = 1.0;  // Beta(a, b) prior of the Bayes model
  double bayes_prior_b = 1.0;
  double mle_no_data_estimate = 0.5;  // (3.3) before the first observation
  // Empty: changes drawn with change_probability. Otherwise one entry per
  // time step, 0 (no change) or the change m in 1..M, for scripted timelines.
  std::vector<int> scripted_changes;
  // How |a_d|/|A| of the cost indicator is read (value_of_learning.h).
  DangerousShare dangerous_share = DangerousShare::kSingleAction;
  // How a tie of the net gain with ε_safety is decided (value_of_learning.h):
  // strictly above by default, as the seed's conclusion and Figure 3.6.
  NetGainRule net_gain_rule = NetGainRule::kAbove;

  // False with a reason naming the field and its range.
  bool IsValid(std::string* why) const;
};

// The model of `kind` as VolSettings configures it; `seed` feeds the neural
// model's initial weights and simulations.
std::unique_ptr<EnvironmentChangeModel> MakeChangeModel(ChangeModelKind kind,
                                                        const VolSettings& settings,
                                                        std::uint64_t seed);

// One time step t of a run.
struct VolStep {
  int change = 0;  // the change that happened before the robot acted (0: none)
  double change_probability = 0.0;  // p̂_e the decision used
  Indicators indicators;            // all three forms, from the robot's belief
  bool decided = false;             // the strategy decided to learn
  bool execution_failure = false;   // not learning, the current policy failed
  bool forced = false;              // the failure check forced learning
  int learning_episodes = 0;        // episodes of this step's learning phase (0: none)
  int failures = 0;                 // every failure of this step (execution + learning)
  double execution_reward = 0.0;    // the return of the executed policy (not learning)
  // Ground truth the robot never sees, taken after the change and before the
  // robot acts: the current policy's return is below the best achievable.
  bool learning_needed = false;
  bool policy_would_fail = false;   // ... the current policy fails
};

// One run: T time steps.
struct VolRun {
  std::vector<VolStep> steps;
  int decisions_to_learn = 0;     // steps with decided
  int forced_learnings = 0;       // failure-check learnings
  int failures = 0;               // every failure in the T steps (learning included)
  int execution_failures = 0;
  int learning_episodes = 0;
  int unconverged_learning_phases = 0;
  int needed_steps = 0;           // steps with learning_needed
  double decision_accuracy = 0.0;               // share of steps with decided == learning_needed
  double decision_accuracy_failure_label = 0.0; // share with decided == policy_would_fail
  int best_learning_step = -1;    // eq. (3.5) over the run (VOL strategies), -1 if none
  int initial_learning_episodes = 0;  // before t = 0, same for every strategy; not counted above
  int initial_learning_failures = 0;
};

// One run of `strategy` with `model` (ignored by the baselines, may be null
// for them) on a private copy of `env` (its current s^e is the initial one).
// Seeds: the changes come from StreamSeed(seed, 0), learning from
// StreamSeed(seed, 1), so every strategy and model meets the same changes
// and starts from the same learned policy. Per time step t:
//   1. the environment changes with p_e (one uniformly drawn change m);
//   2. the labels are taken from the truth;
//   3. the robot computes I_G, I_C from its belief (last observed s^e,
//      current policy, p̂_e) and decides, eq. (3.5) (baselines: always/never);
//   4. learning: a Q-learning phase (warm-started from the current Q-table)
//      in the real environment, every failure counted; not learning: one
//      greedy execution; if it fails, the failure check (§3.5.5) counts the
//      failure and forces a learning phase;
//   5. the robot has seen every position by then (it picked each block), so
//      the transition s^e_{t-1} -> s^e_t goes to the model.
// Throws std::invalid_argument for invalid settings or a missing model.
VolRun RunVolWithModel(const models::ChangingEnvironment& env, VolStrategy strategy,
                       EnvironmentChangeModel* model, const VolSettings& settings,
                       std::uint64_t seed);

// RunVolWithModel with MakeChangeModel(kind, settings, StreamSeed(seed, 2)).
VolRun RunVol(const models::ChangingEnvironment& env, VolStrategy strategy, ChangeModelKind kind,
              const VolSettings& settings, std::uint64_t seed);

// `runs` runs, run i seeded with StreamSeed(seed, i) for every strategy and
// model, in parallel with OpenMP on `threads` threads (0: OpenMP's default);
// the result does not depend on the thread count.
std::vector<VolRun> RunVolRepeated(const models::ChangingEnvironment& env, VolStrategy strategy,
                                   ChangeModelKind kind, const VolSettings& settings, int runs,
                                   std::uint64_t seed, int threads = 0);

// Mean ± sd over runs (accuracies in percent).
struct VolSummary {
  int runs = 0;
  MeanSd decisions_to_learn;
  MeanSd decision_accuracy_pct;
  MeanSd failures;
  MeanSd forced_learnings;
  MeanSd needed_steps;
  MeanSd decision_accuracy_failure_label_pct;
  MeanSd learning_episodes;
  int unconverged_learning_phases = 0;  // summed over the runs
};
VolSummary SummarizeVolRuns(std::span<const VolRun> runs);

// The ground-truth label definitions, for printing beside the accuracies.
extern const char* const kDecisionLabelDefinition;
extern const char* const kFailureLabelDefinition;

// Figures 3.5 and 3.6: the indicators with p_e known (§3.6.1: "we assume
// the robot already knows the environment change probability"), for the
// policy learned in the initial environment. `runs` policies (run i's initial
// learning with StreamSeed(seed, i)); each returns the inputs at p_e = 0,
// ε = 0, to be varied by the caller.
std::vector<IndicatorInputs> InitialPolicyIndicatorInputs(const models::ChangingEnvironment& env,
                                                          const VolSettings& settings, int runs,
                                                          std::uint64_t seed, int threads = 0);

// Figure 3.3: the estimate of each model after each of `episodes` observed
// transitions of the environment changing with p_e. Result [model][run][e].
struct EstimatorSpec {
  std::string label;  // "MLE", "NN K=4", "Bayes"
  ChangeModelKind kind = ChangeModelKind::kMle;
  int replay = 4;     // K for the neural model
};
std::vector<std::vector<std::vector<double>>> RunEstimation(
    const models::ChangingEnvironment& env, std::span<const EstimatorSpec> models,
    const VolSettings& settings, int episodes, int runs, std::uint64_t seed, int threads = 0);

}  // namespace sera::learning
