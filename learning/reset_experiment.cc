#include "sera/learning/reset_experiment.h"

#include <cmath>
#include <deque>
#include <exception>
#include <memory>
#include <stdexcept>

#include <omp.h>

#include "sera/learning/reset_policy_learner.h"
#include "sera/learning/self_recoverable_learner.h"
#include "sera/models/block_stacking.h"
#include "sera/models/maze.h"
#include "sera/solvers/thread_count.h"

namespace sera::learning {
namespace {

SrrOptions OptionsFor(ResetMethod method, int recovery_limit) {
  switch (method) {
    case ResetMethod::kStandard:
      return SrrOptions::Standard();
    case ResetMethod::kFailurePrevention:
      return SrrOptions::FailurePrevention();
    case ResetMethod::kMultiStateRecovery:
      return SrrOptions::MultiStateRecovery(recovery_limit);
    case ResetMethod::kSelfRecoverableReset:
    case ResetMethod::kResetPolicy:
      break;
  }
  return SrrOptions::SelfRecoverableReset(recovery_limit);
}

// The episodes of one run, stopping at convergence; `episode` runs one
// episode and adds its steps and failures to `counts`.
template <class Env, class Learner, class Episode>
void RunEpisodes(Env& env, const Learner& learner, const ResetExperimentSettings& settings,
                 int shortest, RunCounts& counts, Episode&& episode) {
  ConvergenceCheck check(shortest, settings.converge_window);
  for (int e = 0; e < settings.max_episodes; ++e) {
    // The start of every episode: after the goal (not a reset) or after the
    // manual reset that the previous episode's end has counted.
    env.Reset();
    CountEpisodeEnd(episode(), counts);
    if (settings.converge_window > 0 && check.AfterEpisode(env, learner)) {
      counts.converged = true;
      counts.episodes_to_converge = counts.episodes;
      break;
    }
  }
  counts.greedy_path_length = GreedyPathLength(env, learner, env.num_states());
}

template <class Env>
RunCounts RunOnce(Env& env, ResetMethod method, const ResetExperimentSettings& settings,
                  int shortest, std::uint64_t seed) {
  Rng rng(seed);
  RunCounts counts;
  if (method == ResetMethod::kResetPolicy) {
    ResetPolicyLearner learner(env.num_states(), env.num_actions(), env.start_state(),
                               env.failure_reward(), settings.learning,
                               {settings.q_min, settings.reset_initial_q, 1.0});
    RunEpisodes(env, learner, settings, shortest, counts, [&] {
      return RunResetPolicyEpisode(env, learner, settings.max_steps, rng, counts);
    });
  } else {
    SelfRecoverableLearner learner(env.num_states(), env.num_actions(), settings.learning,
                                   OptionsFor(method, settings.recovery_limit));
    RunEpisodes(env, learner, settings, shortest, counts, [&] {
      return RunEpisode(env, learner, settings.max_steps, rng, counts);
    });
  }
  return counts;
}

}  // namespace

std::string_view MethodName(ResetMethod method) {
  switch (method) {
    case ResetMethod::kStandard:
      return "standard";
    case ResetMethod::kFailurePrevention:
      return "fp";
    case ResetMethod::kMultiStateRecovery:
      return "msr";
    case ResetMethod::kSelfRecoverableReset:
      return "srr";
    case ResetMethod::kResetPolicy:
      return "reset-policy";
  }
  return "?";
}

std::optional<ResetMethod> ParseResetMethod(std::string_view name) {
  for (ResetMethod m : kAllResetMethods) {
    if (MethodName(m) == name) return m;
  }
  return std::nullopt;
}

bool ResetExperimentSettings::IsValid(std::string* why) const {
  auto fail = [why](const std::string& message) {
    if (why != nullptr) *why = message;
    return false;
  };
  if (!learning.IsValid(why)) return false;
  if (recovery_limit < 1 || recovery_limit > kMaxRecoveryLimit) {
    return fail("recovery_limit: expected 1.." + std::to_string(kMaxRecoveryLimit) + ", got " +
                std::to_string(recovery_limit));
  }
  if (max_steps < 1 || max_steps > 10'000'000) {
    return fail("max_steps: expected 1..10000000, got " + std::to_string(max_steps));
  }
  if (max_episodes < 1 || max_episodes > 10'000'000) {
    return fail("max_episodes: expected 1..10000000, got " + std::to_string(max_episodes));
  }
  if (converge_window < 0 || converge_window > max_episodes) {
    return fail("converge_window: expected 0..max_episodes (" + std::to_string(max_episodes) +
                "), got " + std::to_string(converge_window));
  }
  if (!std::isfinite(q_min)) return fail("q_min: expected a finite number");
  if (!std::isfinite(reset_initial_q)) return fail("reset_initial_q: expected a finite number");
  return true;
}

bool StartReachableFromEverywhere(const models::DiscreteEnvironment& env) {
  // Forward BFS over failure-free transitions; states entered through a
  // terminal transition end the episode (the goal-to-start return is not the
  // reset policy's job), so only the others must lead back.
  const int n = env.num_states();
  std::vector<std::vector<int>> predecessors(static_cast<std::size_t>(n));
  std::vector<char> live(static_cast<std::size_t>(n), 0);
  std::deque<int> queue{env.start_state()};
  live[static_cast<std::size_t>(env.start_state())] = 1;
  while (!queue.empty()) {
    const int s = queue.front();
    queue.pop_front();
    const models::ActionMask available = env.available_actions(s);
    for (int a = 0; a < env.num_actions(); ++a) {
      if ((available >> a & 1u) == 0) continue;
      const models::StepResult r = env.Simulate(s, a);
      if (r.failure || r.terminal) continue;
      predecessors[static_cast<std::size_t>(r.next_state)].push_back(s);
      if (live[static_cast<std::size_t>(r.next_state)] == 0) {
        live[static_cast<std::size_t>(r.next_state)] = 1;
        queue.push_back(r.next_state);
      }
    }
  }
  // Reverse BFS from the start.
  std::vector<char> back(static_cast<std::size_t>(n), 0);
  queue.push_back(env.start_state());
  back[static_cast<std::size_t>(env.start_state())] = 1;
  while (!queue.empty()) {
    const int s = queue.front();
    queue.pop_front();
    for (int p : predecessors[static_cast<std::size_t>(s)]) {
      if (back[static_cast<std::size_t>(p)] == 0) {
        back[static_cast<std::size_t>(p)] = 1;
        queue.push_back(p);
      }
    }
  }
  for (int s = 0; s < n; ++s) {
    if (live[static_cast<std::size_t>(s)] != 0 && back[static_cast<std::size_t>(s)] == 0) {
      return false;
    }
  }
  return true;
}

RunCounts RunResetMethod(const models::DiscreteEnvironment& env, ResetMethod method,
                         const ResetExperimentSettings& settings, std::uint64_t seed) {
  std::vector<RunCounts> runs = RunResetMethodRepeated(env, method, settings, 1, seed, 1);
  return runs.front();
}

std::vector<RunCounts> RunResetMethodRepeated(const models::DiscreteEnvironment& env,
                                              ResetMethod method,
                                              const ResetExperimentSettings& settings, int runs,
                                              std::uint64_t seed, int threads) {
  std::string why;
  if (!settings.IsValid(&why)) throw std::invalid_argument(why);
  if (runs < 1) throw std::invalid_argument("runs: expected >= 1, got " + std::to_string(runs));
  const int shortest = models::ShortestPathLength(env);
  if (shortest < 0) {
    throw std::invalid_argument(env.name() + ": the goal cannot be reached from the start");
  }
  if (method == ResetMethod::kResetPolicy && !StartReachableFromEverywhere(env)) {
    throw std::invalid_argument(
        "method reset-policy: needs an environment whose own actions can bring the robot back "
        "to the start (a maze); " +
        env.name() + " cannot");
  }
  if (!solvers::ValidThreadCount(threads)) throw std::invalid_argument(solvers::ThreadCountError("threads", threads));
  std::vector<RunCounts> results(static_cast<std::size_t>(runs));
  std::exception_ptr error;
  const int team = threads > 0 ? threads : omp_get_max_threads();
#pragma omp parallel for schedule(dynamic, 1) num_threads(team)
  for (int i = 0; i < runs; ++i) {
    try {
      const std::uint64_t run_seed = StreamSeed(seed, static_cast<std::uint64_t>(i));
      std::unique_ptr<models::DiscreteEnvironment> copy = env.Clone();
      RunCounts counts;
      if (auto* maze = dynamic_cast<models::Maze*>(copy.get())) {
        counts = RunOnce(*maze, method, settings, shortest, run_seed);
      } else if (auto* blocks = dynamic_cast<models::BlockStacking*>(copy.get())) {
        counts = RunOnce(*blocks, method, settings, shortest, run_seed);
      } else {
        counts = RunOnce(*copy, method, settings, shortest, run_seed);
      }
      results[static_cast<std::size_t>(i)] = counts;
    } catch (...) {
#pragma omp critical(sera_reset_experiment_error)
      if (!error) error = std::current_exception();
    }
  }
  if (error) std::rethrow_exception(error);
  return results;
}

ResetMethodSummary SummarizeRuns(ResetMethod method, std::span<const RunCounts> runs,
                                 int shortest_path_length) {
  ResetMethodSummary s;
  s.method = method;
  s.runs = static_cast<int>(runs.size());
  s.shortest_path_length = shortest_path_length;
  std::vector<double> resets, failures, episodes, steps, recovery, greedy;
  for (const RunCounts& r : runs) {
    resets.push_back(static_cast<double>(r.resets));
    failures.push_back(static_cast<double>(r.failures));
    episodes.push_back(static_cast<double>(r.episodes));
    steps.push_back(static_cast<double>(r.total_steps));
    recovery.push_back(static_cast<double>(r.recovery_steps));
    if (r.converged) ++s.converged_runs;
    if (r.greedy_path_length >= 0) {
      greedy.push_back(r.greedy_path_length);
      ++s.greedy_reaches_goal_runs;
      if (r.greedy_path_length == shortest_path_length) ++s.greedy_shortest_runs;
    }
  }
  s.resets = Summarize(resets);
  s.failures = Summarize(failures);
  s.episodes = Summarize(episodes);
  s.total_steps = Summarize(steps);
  s.recovery_steps = Summarize(recovery);
  s.greedy_path_length = Summarize(greedy);
  return s;
}

}  // namespace sera::learning
