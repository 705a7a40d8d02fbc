#pragma once
// The self-reflective learning strategy (seed ch. 2, Figure 2.1): monitor the
// current policy in a situation, compute the necessity degree α (2.1); if the
// situation is new (α > α_th), re-learn for at most (2.6) episodes, evaluating
// the greedy policy with the termination criterion TC (2.7) as it goes, and
// stop at the first TC <= TC_th. Otherwise keep the policy: 0 episodes,
// 0 failures, TC := 0 (L187).
//
// Generic over the learner: anything that can run a learning episode, execute
// its greedy policy and keep one saved copy of its policy implements
// ReflectiveLearner. The AVI controller of the aerial task (toolbox/
// reflect_task.h) is one, a re-tuner whose "episodes" are NSGA-II
// generations is another.
//
//   MyLearner learner(...);                 // already in the new situation
//   learning::SelfReflectionSettings s;     // Table 2.2 defaults
//   learning::Rng rng(learning::StreamSeed(seed, case_index));
//   learning::ReflectionReport r = learning::SelfReflect(learner, s, rng);
//   if (r.status == learning::ReflectionStatus::kFinished) { /* r.tc <= TC_th */ }
//   learning::MissionCost cost = learning::CostOf(r);  // every flight: episodes, monitor, TC checks, deployed

#include <limits>
#include <string>
#include <vector>

#include "sera/learning/necessity_degree.h"
#include "sera/learning/random.h"
#include "sera/learning/termination_criterion.h"

namespace sera::learning {

// One execution of the greedy policy: what α reads and what TC evaluates.
struct TaskExecution {
  SituationReading reading;
  TaskOutcome outcome;
};

// One learning episode.
struct EpisodeResult {
  bool failed = false;  // the episode ended in a failure (Table 2.4 counts these)
  // The undiscounted sum of the episode's rewards; NaN for a learner that
  // does not report one.
  double episode_return = std::numeric_limits<double>::quiet_NaN();
};

// A learner the strategy can drive. The situation (payload, arm, ...) is set
// by whoever owns the learner before SelfReflect is called.
class ReflectiveLearner {
 public:
  virtual ~ReflectiveLearner() = default;
  // Called once before the first learning episode of a reflection (and of
  // AlwaysRelearn): clears the learner's convergence test, so that a policy
  // that had converged in the old situation does not stop learning at once.
  virtual void BeginLearning() = 0;
  // One learning episode (exploration and update) in the current situation.
  virtual EpisodeResult RunEpisode(Rng& rng) = 0;
  // One execution of the current greedy policy, without exploring or
  // learning. Must be deterministic for a given policy and situation.
  virtual TaskExecution ExecuteGreedy() = 0;
  // The learner's own stop (AVI: the value function has converged, L173).
  virtual bool Converged() const = 0;
  // Forgets the policy (re-learning from scratch).
  virtual void ResetPolicy() = 0;
  // One saved copy of the policy: the best one seen is deployed.
  virtual void SavePolicy() = 0;
  virtual void RestorePolicy() = 0;
};

// Table 2.2 and the choices the seed leaves open.
struct SelfReflectionSettings {
  NecessityDegreeParameters necessity;
  TerminationParameters termination;
  long long episode_max_init = 10000;  // episode_max^init of (2.6) (L177), >= 1
  double b = 2.0;                      // b of (2.6), >= 0
  // TC is evaluated (one greedy execution) after every this many learning
  // episodes and after the last one, >= 1 (A18).
  int tc_check_every = 1;
  // Re-learning starts from the current policy (false, "re-seek", A15) or
  // from scratch.
  bool relearn_fresh = false;
  // > 0: every new situation gets exactly this many episodes instead of
  // (2.6)'s budget (the re-tuning learner gives both of its strategies one
  // budget rule this way). 0: (2.6). >= 0.
  long long episode_max_fixed = 0;

  // False with a reason naming the field and its range.
  bool IsValid(std::string* why) const;
};

// One TC evaluation during learning.
struct TcCheck {
  long long episode = 0;  // learning episodes done when it was taken
  double tc = 0.0;
};

// What one reflection did.
struct ReflectionReport {
  double alpha = 0.0;  // (2.1) from the monitoring execution
  bool new_situation = false;
  long long episode_max = 0;  // (2.6); episode_max^init when not new (Table 2.3's column)
  long long episodes = 0;     // learning episodes spent (Table 2.4's column)
  long long failures = 0;     // failed learning episodes
  // The reported TC: 0 when the situation is not new (L187), otherwise the
  // deployed policy's.
  double tc = 0.0;
  double tc_before = 0.0;  // TC of the current policy in the situation, before any learning
  ReflectionStatus status = ReflectionStatus::kNotNew;
  bool converged = false;  // the learner's own test ended learning
  TaskExecution monitored;  // the execution α was read from
  TaskExecution deployed;   // the deployed policy's execution (the monitored one when not new)
  std::vector<TcCheck> tc_history;
  // Flights of the real vehicle besides the learning episodes (issue 23,
  // item 3): the monitoring flight α is read from and every TC check's
  // greedy flight (TC (2.7) is read from a flight of the task), and how
  // many of them failed. AlwaysRelearn flies none: it reads no α and
  // checks no TC (its monitored execution is computed for reports only).
  long long monitoring_flights = 0;
  long long monitoring_failures = 0;
};

// What one change of a mission costs on the real vehicle, in flights and
// failures (issue 23, item 3): learning episodes, monitoring flights (the
// α flight and the TC checks) and the deployed policy's flight of the task
// after the change (one per change, whichever strategy: a policy kept
// without reflection is flown too, and a crash there counts against the
// strategy). Sums over changes with +=.
//
//   learning::MissionCost total;
//   for (const learning::ReflectionReport& r : reports) total += learning::CostOf(r);
//   long long crashes = total.failures();
struct MissionCost {
  long long episodes = 0, learning_failures = 0;
  long long monitoring_flights = 0, monitoring_failures = 0;
  long long deployed_flights = 0, deployed_failures = 0;

  long long flights() const { return episodes + monitoring_flights + deployed_flights; }
  long long failures() const { return learning_failures + monitoring_failures + deployed_failures; }
  MissionCost& operator+=(const MissionCost& other);
};

// The cost of one change: the report's episodes, failures and monitoring
// flights, and one deployed flight that failed when report.deployed crashed.
MissionCost CostOf(const ReflectionReport& report);

// The strategy of Figure 2.1 on a learner already placed in the situation.
// The deployed policy is the lowest-TC one seen, the policy before learning
// included (A19); on return the learner holds it. Throws
// std::invalid_argument for invalid settings.
ReflectionReport SelfReflect(ReflectiveLearner& learner, const SelfReflectionSettings& settings,
                             Rng& rng);

// Always re-learning under the self-reflective rule: SelfReflect as if
// every situation were new (α is read and reported, the budget is (2.6) or
// episode_max_fixed, TC is checked and ends learning at TC <= TC_th, the
// lowest-TC policy seen is deployed). The re-tuning study's always-re-tune
// strategy, so that both of its strategies follow one budget rule.
ReflectionReport RelearnUntilTc(ReflectiveLearner& learner, const SelfReflectionSettings& settings, Rng& rng);

// The baseline of Table 2.4: re-learn at every change until the learner has
// converged or `episode_cap` episodes (30000 in the seed), with no monitor
// and no TC stop; the final policy is deployed. α and TC are still computed
// (for reports); status classifies the final TC. Throws
// std::invalid_argument for invalid settings or episode_cap < 1.
ReflectionReport AlwaysRelearn(ReflectiveLearner& learner, const SelfReflectionSettings& settings,
                               long long episode_cap, Rng& rng);

}  // namespace sera::learning
