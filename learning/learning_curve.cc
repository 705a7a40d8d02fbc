#include "sera/learning/learning_curve.h"

#include <stdexcept>
#include <string>

namespace sera::learning {

LearningCurve LearnAndCheck(ReflectiveLearner& learner, const TerminationParameters& termination,
                            long long episodes, int check_every, Rng& rng) {
  std::string why;
  if (!termination.IsValid(&why)) throw std::invalid_argument(why);
  if (episodes < 1) throw std::invalid_argument("episodes: expected >= 1, got " + std::to_string(episodes));
  if (check_every < 1) throw std::invalid_argument("check_every: expected >= 1, got " + std::to_string(check_every));
  LearningCurve c;
  learner.BeginLearning();
  for (long long e = 1; e <= episodes; ++e) {
    const EpisodeResult episode = learner.RunEpisode(rng);
    c.episode_failed.push_back(episode.failed ? 1 : 0);
    c.episode_return.push_back(episode.episode_return);
    c.episodes = e;
    if (e % check_every == 0 || e == episodes) {
      c.checks.push_back({e, TerminationCriterion(learner.ExecuteGreedy().outcome, termination)});
    }
  }
  return c;
}

double SettledFraction(const LearningCurve& curve, double tc_threshold, double after_share) {
  int n = 0, settled = 0;
  for (const TcCheck& check : curve.checks) {
    if (static_cast<double>(check.episode) <= after_share * static_cast<double>(curve.episodes) && after_share > 0.0) continue;
    ++n;
    settled += check.tc <= tc_threshold;
  }
  return n == 0 ? 0.0 : static_cast<double>(settled) / n;
}

}  // namespace sera::learning
