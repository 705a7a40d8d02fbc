#pragma once
// The verdict of `sera compare --seeds K`: every method's run at every seed
// scored on `sera tune`'s goals (does it meet every hard goal, which does it
// miss by how much, its soft-goal values, the hypervolume of its front on
// one reference common to every run, the simulations it spent), and per
// goal the winner among the seeded methods, or that no difference is
// significant at this number of seeds. It reuses the study's statistics
// (study_statistics.h: the exact two-sided Wilcoxon rank-sum test, Holm's
// correction) and its normalisation (study_aggregate.h); it lives beside
// them because jobs/ may not call up into study/.
//
// The rule, per criterion (hard goals met, each soft goal, hypervolume):
//  1. each seeded method's sample is its runs' values: 1 or 0 for "hard
//     goals met"; a soft goal's value where the run meets every hard goal,
//     else +inf (a run that misses a hard goal is worse than any that meets
//     them all, so a missed goal can never win); the hypervolume (0 for a
//     run with no point meeting every hard goal);
//  2. the leader has the best median (largest for hard goals met and the
//     hypervolume, smallest for a soft goal); a tie on it leaves no leader;
//  3. the leader wins when the Holm-corrected p of the two-sided Wilcoxon
//     rank-sum test (one family: every pair of seeded methods, per
//     criterion) is at most 0.05 against every other seeded method.
// The effect size beside each test is Vargha and Delaney's A (2000): the
// probability that a run of the first method is better than one of the
// second, ties counting half (A = u / (n_a n_b) from the test's u, turned
// for criteria where smaller is better). Manual sets, a --front folder's
// knee and the MPC run once: they are reference rows, listed, never ranked.
//
//   std::vector<CompareRun> runs;
//   for (const MethodOutcome& o : outcomes) runs.push_back(CompareRunOf(o, problem));
//   const CommonReference ref = MeasureHypervolumes(runs);
//   const CompareVerdict verdict = DecideCompareVerdict(runs, SoftGoalNames(problem));

#include <cstdint>
#include <limits>
#include <ostream>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "sera/toolbox/jobs/compare_methods.h"
#include "sera/tuning/pid_tuning_problem.h"

namespace sera::toolbox {

/// One hard goal a run misses: its name, its normalised value (the measure
/// over its limit, > 1; tuning_goals.h) and the miss in words.
struct GoalMiss {
  std::string goal;
  double normalised = 0.0;
  std::string text;
};

/// One method's run at one seed (an unseeded method's one run).
struct CompareRun {
  std::string method;
  bool seeded = false;
  std::uint64_t seed = 0;  ///< seeded runs only
  bool flies = false;
  bool meets_hard_goals = false;
  /// The hard goals missed; a diverged run has one entry, goal "diverged".
  std::vector<GoalMiss> missed;
  /// Hard goals not scored for this method (the MPC: the loop goals of a PID).
  std::vector<std::string> unscored;
  /// Soft-goal values in objective order; NaN where the run diverged.
  std::vector<double> soft;
  /// Objectives of its points that fly and meet every hard goal (m x K).
  Eigen::MatrixXd front;
  double hypervolume = 0.0;  ///< on the common reference (MeasureHypervolumes)
  std::int64_t simulations_spent = 0;
};

/// The run of a scored outcome (MethodOutcome::scored must be set).
CompareRun CompareRunOf(const MethodOutcome& outcome, const tuning::PidTuningProblem& problem);
/// The soft goals' names, in objective order.
std::vector<std::string> SoftGoalNames(const tuning::PidTuningProblem& problem);

/// The study's rule for one reference: the ideal and nadir points over the
/// pooled non-dominated union of every run's front, and the hypervolume of
/// each run's front, normalised by them, against 1.1 in every objective
/// (at most 1.1^m).
struct CommonReference {
  Eigen::VectorXd ideal, nadir;  ///< raw objectives; empty when no run has a point
  Eigen::VectorXd Point() const;  ///< ideal + 1.1 (nadir - ideal), raw
};
/// Sets every run's hypervolume (0 for every run when none has a point).
CommonReference MeasureHypervolumes(std::vector<CompareRun>& runs);

/// One test between two seeded methods on one criterion.
struct VerdictPair {
  std::string a, b;
  double u = 0.0, p = 1.0, p_holm = 1.0;
  double effect_a = 0.5;  ///< Vargha-Delaney A: P(a's run better than b's), ties half
};

/// A method's sample on one criterion.
struct VerdictSample {
  std::string method;
  std::vector<double> values;  ///< in seed order
  double median = 0.0;
};

/// The verdict on one criterion.
struct CriterionVerdict {
  std::string criterion;  ///< "hard_goals_met", a soft goal's name, or "hypervolume"
  bool larger_is_better = false;
  std::vector<VerdictSample> samples;  ///< the seeded methods, in run order
  std::vector<VerdictPair> pairs;
  std::string leader;  ///< best median, unique; empty on a tie
  std::string winner;  ///< the leader when significant against every other; else empty
  std::string text;    ///< the verdict in words, with the numbers
};

struct CompareVerdict {
  double alpha = 0.05;
  int seeds = 0;  ///< the most runs of any seeded method
  std::vector<std::string> seeded, reference_rows;
  std::vector<CriterionVerdict> criteria;
};

/// The verdict on hard goals met, every soft goal (soft_goal_names, the
/// order of CompareRun::soft) and the hypervolume. Throws
/// std::invalid_argument when a run's soft values do not match the names.
CompareVerdict DecideCompareVerdict(const std::vector<CompareRun>& runs, const std::vector<std::string>& soft_goal_names);

/// Every outcome's run, their common reference and the verdict, and all
/// three as compare.json's "runs", "hypervolume_reference" and "verdict".
struct CompareJudgement {
  std::vector<CompareRun> runs;
  CommonReference reference;
  CompareVerdict verdict;
  nlohmann::json json;
};
CompareJudgement JudgeCompareRuns(const std::vector<MethodOutcome>& outcomes, const tuning::PidTuningProblem& problem);

/// compare.json's "runs" entry of one run and its "verdict".
nlohmann::json CompareRunJson(const CompareRun& run, const std::vector<std::string>& soft_goal_names);
nlohmann::json CompareVerdictJson(const CompareVerdict& verdict);

/// The printed report: one line per method and seed, then the verdict.
void PrintCompareRuns(const std::vector<CompareRun>& runs, const std::vector<std::string>& soft_goal_names,
                      std::ostream& out);
void PrintCompareVerdict(const CompareVerdict& verdict, std::ostream& out);

}  // namespace sera::toolbox
