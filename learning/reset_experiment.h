#pragma once
// The recovery experiments of seed §4.6 (Tables 4.1-4.4, Figures 4.6-4.7):
// one seeded run of a method until convergence, repeated seeded runs in
// parallel, and their mean ± standard deviation.

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "sera/learning/q_learning.h"
#include "sera/learning/run_loop.h"
#include "sera/learning/statistics.h"
#include "sera/models/discrete_environment.h"

namespace sera::learning {

// The methods compared in ch. 4.
enum class ResetMethod {
  kStandard,              // Q-learning, a manual reset after every failure
  kFailurePrevention,     // FP, eq. (4.7)
  kMultiStateRecovery,    // MSR, eqs. (4.3)-(4.6)
  kSelfRecoverableReset,  // SRR = FP + MSR, Algorithm 1
  kResetPolicy,           // Eysenbach et al. 2018 (Table 4.1)
};
inline constexpr ResetMethod kAllResetMethods[] = {
    ResetMethod::kStandard, ResetMethod::kFailurePrevention, ResetMethod::kMultiStateRecovery,
    ResetMethod::kSelfRecoverableReset, ResetMethod::kResetPolicy};

// "standard", "fp", "msr", "srr", "reset-policy".
std::string_view MethodName(ResetMethod method);
std::optional<ResetMethod> ParseResetMethod(std::string_view name);

// Settings of one experiment; defaults are the seed's 4x4-maze set-up
// (§4.6.1, Table 4.1: N = 3, 200 steps per episode).
struct ResetExperimentSettings {
  QLearningParams learning = QLearningParams::Maze();
  int recovery_limit = 3;    // N of MSR/SRR, 1..kMaxRecoveryLimit
  int max_steps = 200;       // per episode, recovery moves included, 1..10^7
  int max_episodes = 5000;   // a run stops here if it has not converged, 1..10^7
  // Convergence (see ConvergenceCheck): the greedy policy on a shortest path
  // at the end of this many consecutive episodes; 0 = never stop early.
  int converge_window = 10;
  double q_min = 0.4;            // reset-policy abort threshold
  double reset_initial_q = 1.0;  // reset-policy optimistic Q_reset

  static constexpr int kMaxRecoveryLimit = 1000;

  // False with a reason naming the field and its allowed range.
  bool IsValid(std::string* why) const;
};

// One seeded run of `method` on a private copy of `env`, until convergence
// or settings.max_episodes. Throws std::invalid_argument for invalid
// settings, an environment whose goal cannot be reached, or the reset-policy
// method on an environment whose start cannot be reached again (blocks).
RunCounts RunResetMethod(const models::DiscreteEnvironment& env, ResetMethod method,
                         const ResetExperimentSettings& settings, std::uint64_t seed);

// `runs` seeded runs, run i seeded with StreamSeed(seed, i) whatever the
// method (so methods are compared on the same seeds), in parallel with
// OpenMP on `threads` threads (0: OpenMP's default). The result does not
// depend on the thread count.
std::vector<RunCounts> RunResetMethodRepeated(const models::DiscreteEnvironment& env,
                                              ResetMethod method,
                                              const ResetExperimentSettings& settings, int runs,
                                              std::uint64_t seed, int threads = 0);

// True if the reset-policy baseline can run on `env`: the start state can be
// reached again, failure-free, from every state reachable from it.
bool StartReachableFromEverywhere(const models::DiscreteEnvironment& env);

// Statistics of repeated runs of one method.
struct ResetMethodSummary {
  ResetMethod method = ResetMethod::kStandard;
  int runs = 0;
  int converged_runs = 0;
  MeanSd resets;
  MeanSd failures;
  MeanSd episodes;  // episodes to converge (max_episodes where not converged)
  MeanSd total_steps;
  MeanSd recovery_steps;
  MeanSd greedy_path_length;  // over the runs whose final greedy policy reaches the goal
  int greedy_reaches_goal_runs = 0;
  int greedy_shortest_runs = 0;  // runs whose final greedy path is a shortest one
  int shortest_path_length = -1;
};

ResetMethodSummary SummarizeRuns(ResetMethod method, std::span<const RunCounts> runs,
                                 int shortest_path_length);

}  // namespace sera::learning
