#pragma once
// The experiments of seed ch. 2 on the payload task (toolbox/jobs/reflect_task.h):
//   independent  each weight against the 0.1 kg policy: α for both ΔC_Qe
//                (Figure 2.3), (2.6) for four settings (Figure 2.4), and
//                Table 2.3's reflections for (c1, c2, TC_th) = (80, 20, 0.7),
//                (80, 20, 0.6), (20, 80, 0.7);
//   mission      the payload timeline 0.1 -> ... -> 0.3 kg, self-reflective
//                against always re-learning (Table 2.4, Figures 2.5-2.6), and
//                §2.6.6's re-test of every weight after adapting to 0.25 kg;
//   max-payload  the heaviest payload a reflection from the 0.1 kg policy
//                finishes (L288, seed 0.34 kg).
// Every run pre-trains its own 0.1 kg policy from a seeded stream; cases run
// in parallel (OpenMP) and draw stream StreamSeed(seed, case id), so results
// do not depend on the thread count.
//
//   toolbox::ReflectStudySettings s;              // Table 2.2 defaults
//   s.episode_scale = 0.05;
//   toolbox::ReflectStudyResult r = toolbox::RunReflectStudy(s, {true, true, true}, nullptr);

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "sera/learning/learning_curve.h"
#include "sera/learning/self_reflection.h"
#include "sera/toolbox/jobs/reflect_task.h"

namespace sera::toolbox {

struct ReflectStudySettings {
  ReflectTaskSettings task;
  // Table 2.2; episode_max_init is the seed's 10000 before episode_scale.
  learning::SelfReflectionSettings reflection;
  double strict_cog_change_e_m = 0.05;  // the blue line of Figure 2.3 (L247)
  // The red line of Figure 2.3 and the conservative threshold of Figures
  // 2.3-2.4 (Table 2.2: 0.15 m, 0.5). Figures 2.3-2.4 and the claims that
  // name the seed's thresholds (1-6, 22, 23) are read at these, whatever
  // thresholds the strategy itself uses (reflection.necessity).
  double figure_cog_change_e_m = 0.15;
  double figure_alpha_threshold = 0.5;
  double aggressive_alpha_threshold = 0.3;  // the second threshold of Figure 2.3 (L245)
  double designed_payload_kg = 0.1;  // the MDP is designed for this payload (L195)
  std::vector<double> weights = {0.1, 0.15, 0.2, 0.25, 0.3};  // kg, strictly increasing, >= 0
  double episode_scale = 1.0;         // multiplies every episode budget, (0, 1]
  long long always_relearn_cap = 30000;  // always-RL's cap (L306) before episode_scale
  double retest_after_kg = 0.25;      // §2.6.6: re-test after the mission adapted to this weight
  double max_payload_step_kg = 0.01;  // the L288 search: upward from the heaviest weight
  double max_payload_limit_kg = 0.5;
  int runs = 1;
  std::uint64_t seed = 1;
  int threads = 0;  // 0: all cores

  // The budgets after episode_scale (each at least 1).
  long long ScaledEpisodeMaxInit() const;
  long long ScaledAlwaysRelearnCap() const;
  // Throws std::invalid_argument naming the option (--weights, --alpha-th,
  // --tc-th, ...).
  void Validate() const;
};

// One reflection (or always-RL phase) at one weight, with the task
// performance before (the incoming policy) and after (the deployed one).
struct ReflectCase {
  int run = 0;
  double weight_kg = 0.0;
  double from_kg = 0.0;  // the policy's previous situation
  learning::ReflectionReport report;
};

// Does the learner learn the task? (issue 23, item 1): from the designed
// policy, learn at one weight for its (2.6) budget with no TC stop, checking
// the greedy TC every tc_check_every episodes.
struct LearningCheck {
  int run = 0;
  double weight_kg = 0.0;
  double alpha = 0.0;       // of the designed policy at this weight (sets the budget)
  long long budget = 0;     // (2.6): episode_max_init, or more when new
  learning::LearningCurve curve;
  double settled_fraction = 0.0;  // checks in the second half of the budget with TC <= TC_th
};

// Table 2.3's parameter variants.
struct TerminationVariant {
  double c1, c2, tc_threshold;
};
std::vector<TerminationVariant> Table23Variants();

struct ReflectStudyResult {
  ReflectStudySettings settings;
  // Per run: pre-training episodes and whether AVI converged.
  std::vector<long long> pretrain_episodes;
  std::vector<bool> pretrain_converged;
  // Independent: [run][weight] monitoring readings against the 0.1 kg policy.
  std::vector<std::vector<learning::TaskExecution>> monitor;
  // Independent: [run][weight] learning checks, and the fixed feed-forward
  // baselines per weight (no learning, the same flights in every run): the
  // level at the true payload (the best fixed policy) and at the designed one.
  std::vector<std::vector<LearningCheck>> learning_checks;
  std::vector<learning::TaskExecution> fixed_true, fixed_designed;
  std::vector<double> fixed_true_tc, fixed_designed_tc;
  // Independent: [variant][run][weight] reflections from the 0.1 kg policy.
  std::vector<std::vector<std::vector<ReflectCase>>> table23;
  // Mission: [run][change] self-reflective and always-RL, change i is
  // weights[i] -> weights[i + 1].
  std::vector<std::vector<ReflectCase>> mission_reflective;
  std::vector<std::vector<ReflectCase>> mission_always;
  // Mission, run 0: the link-1 series of the policy in use at each weight
  // (after its reflection, if any), Figure 2.5.
  std::vector<FlightSeries> mission_series;
  // Mission: [run] the designed policy's execution at weights[0].
  std::vector<learning::TaskExecution> mission_start;
  // §2.6.6: [run][weight] readings of the policy adapted at retest_after_kg;
  // empty when the mission never reached that weight.
  std::vector<std::vector<learning::TaskExecution>> retest;
  // Max payload: [run] the heaviest finished payload (kg; -1 when none) and
  // the reflections of the search.
  std::vector<double> max_payload_kg;
  std::vector<std::vector<ReflectCase>> max_payload_search;
  // Greedy executions (monitors and TC checks) flown, and reused because the
  // policy chose the same levels as the last greedy flight (the same flight).
  long long greedy_flights = 0, greedy_reuses = 0;
  long long episode_reuses = 0;  // single-decision learning flights replayed
};

struct ReflectStudies {
  bool independent = false;
  bool mission = false;
  bool max_payload = false;
};

// Progress: (what, done, total).
using ReflectProgress = std::function<void(const std::string&, int, int)>;

// Runs the selected studies. Throws std::invalid_argument for invalid settings.
ReflectStudyResult RunReflectStudy(const ReflectStudySettings& settings, const ReflectStudies& studies,
                                   const ReflectProgress& progress);

// The stream id (learning::StreamSeed(seed, id)) both mission strategies of
// run `run` draw from: self-reflective and always-RL get the same one.
std::uint64_t MissionStream(int run);

// The flight of a fixed feed-forward at `level_kg` (no learning) at `payload_kg`.
learning::TaskExecution FixedLevelFlight(const ReflectTaskSettings& task, double payload_kg, double level_kg);

// α of `reading` with the study's necessity parameters but ΔC_Qe replaced.
double AlphaWith(const ReflectStudySettings& s, const learning::SituationReading& reading,
                 double cog_change_e_m);

}  // namespace sera::toolbox
