#pragma once
// A learning curve of a ReflectiveLearner (issue 23, items 1 and 6): learn
// for a fixed number of episodes with no TC stop, and evaluate the greedy
// policy with TC (2.7) every `check_every` episodes. It answers "does the
// learner learn the task?", which SelfReflect's first-crossing stop cannot:
// a reflection stops at the first greedy flight with TC <= TC_th, whether or
// not the policy keeps settling afterwards.
//
//   learning::LearningCurve c = learning::LearnAndCheck(task, termination, 300, 1, rng);
//   double share = learning::SettledFraction(c, termination.tc_threshold, 0.5);  // second half

#include <vector>

#include "sera/learning/random.h"
#include "sera/learning/self_reflection.h"

namespace sera::learning {

struct LearningCurve {
  std::vector<TcCheck> checks;       // greedy TC after episodes check_every, 2 check_every, ...
  std::vector<char> episode_failed;  // per learning episode
  std::vector<double> episode_return;  // per learning episode (EpisodeResult::episode_return)
  long long episodes = 0;
};

// Throws std::invalid_argument for episodes < 1, check_every < 1 or invalid
// parameters.
LearningCurve LearnAndCheck(ReflectiveLearner& learner, const TerminationParameters& termination,
                            long long episodes, int check_every, Rng& rng);

// The share of checks taken after `after_share` of the episodes (0: all of
// them, 0.5: the second half) whose TC <= tc_threshold; 0 when there is none.
double SettledFraction(const LearningCurve& curve, double tc_threshold, double after_share);

}  // namespace sera::learning
