#include "sera/learning/vol_experiment.h"

#include <cmath>
#include <exception>
#include <stdexcept>

#include <omp.h>

#include "sera/learning/random.h"
#include "sera/learning/run_loop.h"
#include "sera/learning/self_recoverable_learner.h"
#include "sera/solvers/thread_count.h"

namespace sera::learning {
namespace {

// What one learning phase did.
struct Phase {
  int episodes = 0;
  int failures = 0;
  bool converged = false;
};

// Q-learning episodes (the reset issue's standard Q-learning: a failure ends
// the episode) from the current Q-table until the convergence check passes
// or the episode limit; the environment is left at its start state.
Phase LearningPhase(models::ChangingEnvironment& world, SelfRecoverableLearner& learner,
                    const VolSettings& settings, int shortest, Rng& rng) {
  Phase phase;
  ConvergenceCheck check(shortest, settings.converge_window);
  RunCounts counts;
  for (int e = 0; e < settings.max_learning_episodes; ++e) {
    world.Reset();
    RunEpisode(world, learner, settings.max_steps_per_episode, rng, counts);
    ++phase.episodes;
    if (check.AfterEpisode(world, learner)) {
      phase.converged = true;
      break;
    }
  }
  phase.failures = static_cast<int>(counts.failures);
  world.Reset();
  return phase;
}

// One greedy execution of the current policy in the real environment.
PolicyRollout Execute(models::ChangingEnvironment& world, const QLearner& policy) {
  PolicyRollout out;
  world.Reset();
  int s = world.state();
  for (int k = 0; k < world.num_states(); ++k) {
    const int a = policy.GreedyAction(s, world.available_actions(s));
    if (a < 0) break;
    const models::StepResult r = world.Step(a);
    ++out.steps;
    out.reward += r.reward;
    if (r.failure) {
      out.failure = true;
      break;
    }
    if (r.terminal) break;
    s = r.next_state;
  }
  world.Reset();
  return out;
}

int ShortestOrThrow(const models::ChangingEnvironment& env) {
  const int shortest = models::ShortestPathLength(env);
  if (shortest < 0) {
    throw std::invalid_argument(env.name() + ": the goal cannot be reached from the start");
  }
  return shortest;
}

template <class Body>
void ParallelRuns(int runs, int threads, Body&& body) {
  if (!solvers::ValidThreadCount(threads)) throw std::invalid_argument(solvers::ThreadCountError("threads", threads));
  std::exception_ptr error;
  const int team = threads > 0 ? threads : omp_get_max_threads();
#pragma omp parallel for schedule(dynamic, 1) num_threads(team)
  for (int i = 0; i < runs; ++i) {
    try {
      body(i);
    } catch (...) {
#pragma omp critical(sera_vol_experiment_error)
      if (!error) error = std::current_exception();
    }
  }
  if (error) std::rethrow_exception(error);
}

void CheckRuns(int runs) {
  if (runs < 1 || runs > 100000) {
    throw std::invalid_argument("runs: expected 1..100000, got " + std::to_string(runs));
  }
}

}  // namespace

const char* const kDecisionLabelDefinition =
    "learning was needed at step t exactly when the environment at t (after that step's "
    "change) makes the current policy's return lower than the best achievable return; the "
    "robot never sees this label";
const char* const kFailureLabelDefinition =
    "learning was needed at step t exactly when the current policy fails in the environment "
    "at t";

std::string_view VolStrategyName(VolStrategy strategy) {
  switch (strategy) {
    case VolStrategy::kAlways:
      return "always";
    case VolStrategy::kNever:
      return "never";
    case VolStrategy::kOptimistic:
      return "optimistic";
    case VolStrategy::kRealistic:
      return "realistic";
    case VolStrategy::kPessimistic:
      return "pessimistic";
  }
  return "?";
}

std::optional<VolStrategy> ParseVolStrategy(std::string_view name) {
  for (VolStrategy s : kAllVolStrategies) {
    if (VolStrategyName(s) == name) return s;
  }
  return std::nullopt;
}

std::optional<VolForm> FormOf(VolStrategy strategy) {
  switch (strategy) {
    case VolStrategy::kOptimistic:
      return VolForm::kOptimistic;
    case VolStrategy::kRealistic:
      return VolForm::kRealistic;
    case VolStrategy::kPessimistic:
      return VolForm::kPessimistic;
    case VolStrategy::kAlways:
    case VolStrategy::kNever:
      break;
  }
  return std::nullopt;
}

std::string_view ChangeModelName(ChangeModelKind kind) {
  switch (kind) {
    case ChangeModelKind::kMle:
      return "mle";
    case ChangeModelKind::kNeural:
      return "nn";
    case ChangeModelKind::kBayes:
      return "bayes";
  }
  return "?";
}

std::optional<ChangeModelKind> ParseChangeModel(std::string_view name) {
  for (ChangeModelKind k : kAllChangeModels) {
    if (ChangeModelName(k) == name) return k;
  }
  return std::nullopt;
}

bool VolSettings::IsValid(std::string* why) const {
  auto fail = [why](const std::string& message) {
    if (why != nullptr) *why = message;
    return false;
  };
  if (steps < 1 || steps > 100000) {
    return fail("steps: expected 1..100000, got " + std::to_string(steps));
  }
  if (!(change_probability >= 0.0 && change_probability <= 1.0)) {
    return fail("change_probability: expected [0, 1], got " + std::to_string(change_probability));
  }
  if (!learning.IsValid(why)) return false;
  if (!std::isfinite(safety)) return fail("safety: expected a finite number");
  if (max_learning_episodes < 1 || max_learning_episodes > 10'000'000) {
    return fail("max_learning_episodes: expected 1..10000000, got " +
                std::to_string(max_learning_episodes));
  }
  if (converge_window < 1 || converge_window > max_learning_episodes) {
    return fail("converge_window: expected 1..max_learning_episodes (" +
                std::to_string(max_learning_episodes) + "), got " + std::to_string(converge_window));
  }
  if (max_steps_per_episode < 1 || max_steps_per_episode > 1'000'000) {
    return fail("max_steps_per_episode: expected 1..1000000, got " +
                std::to_string(max_steps_per_episode));
  }
  std::string nn_why;
  if (!nn.IsValid(&nn_why)) return fail("nn." + nn_why);
  if (!(bayes_prior_a > 0.0) || !(bayes_prior_b > 0.0) || !std::isfinite(bayes_prior_a) ||
      !std::isfinite(bayes_prior_b)) {
    return fail("bayes_prior: expected finite a > 0 and b > 0");
  }
  if (!(mle_no_data_estimate >= 0.0 && mle_no_data_estimate <= 1.0)) {
    return fail("mle_no_data_estimate: expected [0, 1], got " + std::to_string(mle_no_data_estimate));
  }
  if (!scripted_changes.empty() && static_cast<int>(scripted_changes.size()) != steps) {
    return fail("scripted_changes: expected one entry per step (" + std::to_string(steps) +
                "), got " + std::to_string(scripted_changes.size()));
  }
  return true;
}

std::unique_ptr<EnvironmentChangeModel> MakeChangeModel(ChangeModelKind kind,
                                                        const VolSettings& settings,
                                                        std::uint64_t seed) {
  switch (kind) {
    case ChangeModelKind::kMle:
      return std::make_unique<MleChangeModel>(settings.mle_no_data_estimate);
    case ChangeModelKind::kNeural:
      return std::make_unique<NeuralChangeModel>(settings.nn, seed);
    case ChangeModelKind::kBayes:
      return std::make_unique<BayesChangeModel>(settings.bayes_prior_a, settings.bayes_prior_b);
  }
  throw std::invalid_argument("unknown change model");
}

VolRun RunVolWithModel(const models::ChangingEnvironment& env, VolStrategy strategy,
                       EnvironmentChangeModel* model, const VolSettings& settings,
                       std::uint64_t seed) {
  std::string why;
  if (!settings.IsValid(&why)) throw std::invalid_argument(why);
  const std::optional<VolForm> form = FormOf(strategy);
  if (form && model == nullptr) {
    throw std::invalid_argument("model: the " + std::string(VolStrategyName(strategy)) +
                                " strategy needs an environment-change model");
  }
  const int num_changes = env.num_changes();
  for (int m : settings.scripted_changes) {
    if (m < 0 || m > num_changes) {
      throw std::invalid_argument("scripted_changes: expected 0.." + std::to_string(num_changes) +
                                  ", got " + std::to_string(m));
    }
  }
  const int shortest = ShortestOrThrow(env);
  Rng change_rng(StreamSeed(seed, 0));
  Rng learn_rng(StreamSeed(seed, 1));
  std::unique_ptr<models::ChangingEnvironment> world = env.CloneChanging();
  std::unique_ptr<models::ChangingEnvironment> belief = env.CloneChanging();
  world->Reset();
  const double gamma = settings.learning.gamma;

  SelfRecoverableLearner learner(world->num_states(), world->num_actions(), settings.learning,
                                 SrrOptions::Standard());
  VolRun run;
  const Phase initial = LearningPhase(*world, learner, settings, shortest, learn_rng);
  run.initial_learning_episodes = initial.episodes;
  run.initial_learning_failures = initial.failures;

  std::vector<int> observed = world->environment_state();
  run.steps.resize(static_cast<std::size_t>(settings.steps));
  int agree = 0, agree_failure = 0;
  for (int t = 0; t < settings.steps; ++t) {
    VolStep& st = run.steps[static_cast<std::size_t>(t)];
    // 1. The opponent. Both numbers are drawn every step so that the change
    // sequence is the same for every strategy, whatever the robot does.
    const double u = change_rng.Uniform01();
    const int m = change_rng.UniformInt(num_changes) + 1;
    st.change = settings.scripted_changes.empty()
                    ? (u < settings.change_probability ? m : 0)
                    : settings.scripted_changes[static_cast<std::size_t>(t)];
    if (st.change != 0) world->ApplyChange(st.change);

    // 2. Ground truth, before the robot acts.
    const PolicyRollout now = RollOutGreedy(*world, learner.q());
    st.learning_needed = now.reward < OptimalReturn(*world, gamma) - 1e-9;
    st.policy_would_fail = now.failure;

    // 3. The robot's indicators, from what it believes.
    if (model != nullptr) {
      st.change_probability = model->ChangeProbability();
      belief->SetEnvironmentState(observed);
      st.indicators = ComputeIndicators(EvaluateIndicatorInputs(
          *belief, learner.q(), st.change_probability, settings.learning.epsilon, gamma,
          settings.dangerous_share));
    }
    if (strategy == VolStrategy::kAlways) {
      st.decided = true;
    } else if (strategy == VolStrategy::kNever) {
      st.decided = false;
    } else {
      st.decided = DecideToLearn(st.indicators.Gain(*form), st.indicators.Cost(*form),
                                 settings.safety, settings.net_gain_rule);  // eq. (3.5)
    }

    // 4. Learn, or act and let the failure check (§3.5.5) force learning.
    bool learn = st.decided;
    if (!st.decided) {
      const PolicyRollout executed = Execute(*world, learner.q());
      st.execution_reward = executed.reward;
      st.execution_failure = executed.failure;
      if (executed.failure) ++st.failures;
      st.forced = FailureCheckForcesLearning(st.decided, executed.failure);
      learn = st.forced;
    }
    if (learn) {
      if (settings.relearn_from_scratch) learner.mutable_q().Clear();
      const Phase phase = LearningPhase(*world, learner, settings, shortest, learn_rng);
      st.learning_episodes = phase.episodes;
      st.failures += phase.failures;
      if (!phase.converged) ++run.unconverged_learning_phases;
    }

    // 5. The robot has picked every position by now: it has seen s^e_t.
    const std::vector<int> after = world->environment_state();
    const int outcome = models::IdentifyChange(*world, observed, after);
    if (outcome < 0) throw std::logic_error("value of learning: more than one change in a step");
    if (model != nullptr) {
      model->Observe({world->EnvironmentFeatures(observed), outcome, num_changes});
    }
    observed = after;

    run.decisions_to_learn += st.decided ? 1 : 0;
    run.forced_learnings += st.forced ? 1 : 0;
    run.failures += st.failures;
    run.execution_failures += st.execution_failure ? 1 : 0;
    run.learning_episodes += st.learning_episodes;
    run.needed_steps += st.learning_needed ? 1 : 0;
    agree += st.decided == st.learning_needed ? 1 : 0;
    agree_failure += st.decided == st.policy_would_fail ? 1 : 0;
  }
  run.decision_accuracy = static_cast<double>(agree) / settings.steps;
  run.decision_accuracy_failure_label = static_cast<double>(agree_failure) / settings.steps;
  if (form) {
    std::vector<double> net;
    net.reserve(run.steps.size());
    for (const VolStep& st : run.steps) net.push_back(st.indicators.Net(*form));
    run.best_learning_step = BestLearningTime(net, settings.safety, settings.net_gain_rule);
  }
  return run;
}

VolRun RunVol(const models::ChangingEnvironment& env, VolStrategy strategy, ChangeModelKind kind,
              const VolSettings& settings, std::uint64_t seed) {
  std::string why;
  if (!settings.IsValid(&why)) throw std::invalid_argument(why);
  std::unique_ptr<EnvironmentChangeModel> model;
  if (FormOf(strategy)) model = MakeChangeModel(kind, settings, StreamSeed(seed, 2));
  return RunVolWithModel(env, strategy, model.get(), settings, seed);
}

std::vector<VolRun> RunVolRepeated(const models::ChangingEnvironment& env, VolStrategy strategy,
                                   ChangeModelKind kind, const VolSettings& settings, int runs,
                                   std::uint64_t seed, int threads) {
  CheckRuns(runs);
  std::string why;
  if (!settings.IsValid(&why)) throw std::invalid_argument(why);
  std::vector<VolRun> results(static_cast<std::size_t>(runs));
  ParallelRuns(runs, threads, [&](int i) {
    results[static_cast<std::size_t>(i)] =
        RunVol(env, strategy, kind, settings, StreamSeed(seed, static_cast<std::uint64_t>(i)));
  });
  return results;
}

VolSummary SummarizeVolRuns(std::span<const VolRun> runs) {
  VolSummary s;
  s.runs = static_cast<int>(runs.size());
  std::vector<double> decisions, accuracy, failures, forced, needed, accuracy_f, episodes;
  for (const VolRun& r : runs) {
    decisions.push_back(r.decisions_to_learn);
    accuracy.push_back(100.0 * r.decision_accuracy);
    failures.push_back(r.failures);
    forced.push_back(r.forced_learnings);
    needed.push_back(r.needed_steps);
    accuracy_f.push_back(100.0 * r.decision_accuracy_failure_label);
    episodes.push_back(r.learning_episodes);
    s.unconverged_learning_phases += r.unconverged_learning_phases;
  }
  s.decisions_to_learn = Summarize(decisions);
  s.decision_accuracy_pct = Summarize(accuracy);
  s.failures = Summarize(failures);
  s.forced_learnings = Summarize(forced);
  s.needed_steps = Summarize(needed);
  s.decision_accuracy_failure_label_pct = Summarize(accuracy_f);
  s.learning_episodes = Summarize(episodes);
  return s;
}

std::vector<IndicatorInputs> InitialPolicyIndicatorInputs(const models::ChangingEnvironment& env,
                                                          const VolSettings& settings, int runs,
                                                          std::uint64_t seed, int threads) {
  CheckRuns(runs);
  std::string why;
  if (!settings.IsValid(&why)) throw std::invalid_argument(why);
  const int shortest = ShortestOrThrow(env);
  std::vector<IndicatorInputs> inputs(static_cast<std::size_t>(runs));
  ParallelRuns(runs, threads, [&](int i) {
    const std::uint64_t run_seed = StreamSeed(seed, static_cast<std::uint64_t>(i));
    Rng learn_rng(StreamSeed(run_seed, 1));  // the VOL runs' initial learning
    std::unique_ptr<models::ChangingEnvironment> world = env.CloneChanging();
    SelfRecoverableLearner learner(world->num_states(), world->num_actions(), settings.learning,
                                   SrrOptions::Standard());
    LearningPhase(*world, learner, settings, shortest, learn_rng);
    inputs[static_cast<std::size_t>(i)] =
        EvaluateIndicatorInputs(*world, learner.q(), 0.0, 0.0, settings.learning.gamma,
                                settings.dangerous_share);
  });
  return inputs;
}

std::vector<std::vector<std::vector<double>>> RunEstimation(
    const models::ChangingEnvironment& env, std::span<const EstimatorSpec> models,
    const VolSettings& settings, int episodes, int runs, std::uint64_t seed, int threads) {
  CheckRuns(runs);
  if (episodes < 1 || episodes > 100000) {
    throw std::invalid_argument("episodes: expected 1..100000, got " + std::to_string(episodes));
  }
  if (models.empty()) throw std::invalid_argument("models: expected at least one estimator");
  std::string why;
  if (!settings.IsValid(&why)) throw std::invalid_argument(why);
  for (const EstimatorSpec& spec : models) {
    VolSettings s = settings;
    s.nn.replay = spec.replay;
    if (!s.IsValid(&why)) throw std::invalid_argument(spec.label + ": " + why);
  }
  std::vector<std::vector<std::vector<double>>> out(
      models.size(), std::vector<std::vector<double>>(static_cast<std::size_t>(runs)));
  const int num_changes = env.num_changes();
  ParallelRuns(runs, threads, [&](int i) {
    const std::uint64_t run_seed = StreamSeed(seed, static_cast<std::uint64_t>(i));
    Rng change_rng(StreamSeed(run_seed, 0));  // the VOL runs' changes
    std::vector<std::unique_ptr<EnvironmentChangeModel>> estimators;
    for (const EstimatorSpec& spec : models) {
      VolSettings s = settings;
      s.nn.replay = spec.replay;
      estimators.push_back(MakeChangeModel(spec.kind, s, StreamSeed(run_seed, 2)));
    }
    std::unique_ptr<models::ChangingEnvironment> world = env.CloneChanging();
    for (int e = 0; e < episodes; ++e) {
      const double u = change_rng.Uniform01();
      const int m = change_rng.UniformInt(num_changes) + 1;
      const std::vector<int> before = world->environment_state();
      const int change = u < settings.change_probability ? m : 0;
      if (change != 0) world->ApplyChange(change);
      const EnvironmentTransition t{world->EnvironmentFeatures(before), change, num_changes};
      for (std::size_t k = 0; k < estimators.size(); ++k) {
        estimators[k]->Observe(t);
        out[k][static_cast<std::size_t>(i)].push_back(estimators[k]->ChangeProbability());
      }
    }
  });
  return out;
}

}  // namespace sera::learning
