#include "sera/learning/self_reflection.h"

#include <stdexcept>

namespace sera::learning {
namespace {

void Validate(const SelfReflectionSettings& settings) {
  std::string why;
  if (!settings.IsValid(&why)) throw std::invalid_argument(why);
}

}  // namespace

bool SelfReflectionSettings::IsValid(std::string* why) const {
  if (!necessity.IsValid(why)) return false;
  if (!termination.IsValid(why)) return false;
  if (episode_max_init < 1) {
    if (why) *why = "episode_max_init: expected >= 1, got " + std::to_string(episode_max_init);
    return false;
  }
  if (!(b >= 0.0) || b > 1e6) {
    if (why) *why = "b: expected [0, 1e6], got " + std::to_string(b);
    return false;
  }
  if (episode_max_fixed < 0) {
    if (why) *why = "episode_max_fixed: expected >= 0, got " + std::to_string(episode_max_fixed);
    return false;
  }
  if (tc_check_every < 1) {
    if (why) *why = "tc_check_every: expected >= 1, got " + std::to_string(tc_check_every);
    return false;
  }
  return true;
}

namespace {

// Figure 2.1; `every_change_new` treats every situation as new (α is still
// read and reported).
ReflectionReport Reflect(ReflectiveLearner& learner, const SelfReflectionSettings& settings, Rng& rng,
                         bool every_change_new) {
  Validate(settings);
  const TerminationParameters& tp = settings.termination;
  ReflectionReport report;
  report.monitored = learner.ExecuteGreedy();
  report.monitoring_flights = 1;
  report.monitoring_failures = report.monitored.outcome.crashed ? 1 : 0;
  report.alpha = NecessityDegree(report.monitored.reading, settings.necessity);
  report.tc_before = TerminationCriterion(report.monitored.outcome, tp);
  report.new_situation = every_change_new || IsNewSituation(report.alpha, settings.necessity.alpha_threshold);
  report.episode_max = MaxEpisodes(report.alpha, settings.episode_max_init, settings.b,
                                   settings.necessity.alpha_threshold);
  if (!report.new_situation) {
    report.deployed = report.monitored;
    report.status = ReflectionStatus::kNotNew;
    report.tc = 0.0;
    return report;
  }
  if (settings.episode_max_fixed > 0) report.episode_max = settings.episode_max_fixed;

  // The policy before learning is the first candidate for deployment.
  learner.SavePolicy();
  double best_tc = report.tc_before;
  TaskExecution best = report.monitored;
  if (settings.relearn_fresh) learner.ResetPolicy();
  learner.BeginLearning();
  bool finished = false;
  for (long long e = 1; e <= report.episode_max; ++e) {
    if (learner.RunEpisode(rng).failed) ++report.failures;
    report.episodes = e;
    const bool converged = learner.Converged();
    if (e % settings.tc_check_every == 0 || e == report.episode_max || converged) {
      TaskExecution run = learner.ExecuteGreedy();
      ++report.monitoring_flights;
      if (run.outcome.crashed) ++report.monitoring_failures;
      const double tc = TerminationCriterion(run.outcome, tp);
      report.tc_history.push_back({e, tc});
      if (tc < best_tc) {
        best_tc = tc;
        best = run;
        learner.SavePolicy();
      }
      if (tc <= tp.tc_threshold) {
        finished = true;
        break;
      }
    }
    if (converged) {
      report.converged = true;
      break;
    }
  }
  // A finished reflection deploys the policy that met TC_th (it is also the
  // best seen, since everything before it was above TC_th).
  learner.RestorePolicy();
  report.tc = best_tc;
  report.deployed = best;
  report.status = finished ? ReflectionStatus::kFinished : ClassifyTermination(best_tc, tp);
  return report;
}

}  // namespace

ReflectionReport SelfReflect(ReflectiveLearner& learner, const SelfReflectionSettings& settings, Rng& rng) {
  return Reflect(learner, settings, rng, /*every_change_new=*/false);
}

ReflectionReport RelearnUntilTc(ReflectiveLearner& learner, const SelfReflectionSettings& settings, Rng& rng) {
  return Reflect(learner, settings, rng, /*every_change_new=*/true);
}

ReflectionReport AlwaysRelearn(ReflectiveLearner& learner, const SelfReflectionSettings& settings,
                               long long episode_cap, Rng& rng) {
  Validate(settings);
  if (episode_cap < 1) {
    throw std::invalid_argument("episode_cap: expected >= 1, got " + std::to_string(episode_cap));
  }
  const TerminationParameters& tp = settings.termination;
  ReflectionReport report;
  report.monitored = learner.ExecuteGreedy();
  report.alpha = NecessityDegree(report.monitored.reading, settings.necessity);
  report.tc_before = TerminationCriterion(report.monitored.outcome, tp);
  report.new_situation = true;
  report.episode_max = episode_cap;
  if (settings.relearn_fresh) learner.ResetPolicy();
  learner.BeginLearning();
  for (long long e = 1; e <= episode_cap; ++e) {
    if (learner.RunEpisode(rng).failed) ++report.failures;
    report.episodes = e;
    if (learner.Converged()) {
      report.converged = true;
      break;
    }
  }
  report.deployed = learner.ExecuteGreedy();
  report.tc = TerminationCriterion(report.deployed.outcome, tp);
  report.tc_history.push_back({report.episodes, report.tc});
  report.status = ClassifyTermination(report.tc, tp);
  return report;
}

MissionCost& MissionCost::operator+=(const MissionCost& o) {
  episodes += o.episodes;
  learning_failures += o.learning_failures;
  monitoring_flights += o.monitoring_flights;
  monitoring_failures += o.monitoring_failures;
  deployed_flights += o.deployed_flights;
  deployed_failures += o.deployed_failures;
  return *this;
}

MissionCost CostOf(const ReflectionReport& report) {
  MissionCost c;
  c.episodes = report.episodes;
  c.learning_failures = report.failures;
  c.monitoring_flights = report.monitoring_flights;
  c.monitoring_failures = report.monitoring_failures;
  c.deployed_flights = 1;
  c.deployed_failures = report.deployed.outcome.crashed ? 1 : 0;
  return c;
}

}  // namespace sera::learning
