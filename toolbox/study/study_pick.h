#pragma once
// Which tuner to pick in each group of a study, by one stated rule:
//  1. it meets every hard goal in most of its runs (more than half of the
//     cases run: a tuner's run meets them when its front kept a point);
//  2. among those, the highest median hypervolume (on the study's one
//     reference), and
//  3. that lead is significant: the Holm-corrected two-sided Wilcoxon
//     rank-sum test of StudyTables says it is better than every other tuner
//     passing 1 at 0.05.
// Where 1 leaves one tuner, it is the pick; where 3 fails (or a rival ran
// once, so no test exists), the study cannot tell at this number of seeds.
// The MPC is a reference row (one controller, not tuned), never picked.
//
//   const std::vector<GroupPick> picks = PickMethods(study, indicators, tables);
//   if (picks[0].verdict == PickVerdict::kPick) std::cout << study.methods[picks[0].method].label;

#include <string>
#include <vector>

#include "sera/toolbox/study/study_aggregate.h"
#include "sera/toolbox/study/study_summary.h"

namespace sera::toolbox {

enum class PickVerdict {
  kPick,        ///< `method` is the pick
  kCannotTell,  ///< tuners pass rule 1, but no lead is significant
  kNone,        ///< no tuner meets every hard goal in most of its runs
};

/// How often a method's runs in a group met every hard goal.
struct HardGoalRecord {
  int method = 0;
  int met = 0, runs = 0;  ///< runs: the cases run (failed ones included)
  bool Mostly() const { return 2 * met > runs; }
};

struct GroupPick {
  int group = 0;
  PickVerdict verdict = PickVerdict::kNone;
  int method = -1;     ///< the pick (kPick), the leader on median hypervolume (kCannotTell), else -1
  std::string reason;  ///< why, in words, with the numbers
  std::vector<HardGoalRecord> hard_goals;  ///< every tuner of the study
};

/// The pick of every group, in group order.
std::vector<GroupPick> PickMethods(const Study& study, const std::vector<CaseIndicators>& indicators,
                                   const StudyTables& tables);

}  // namespace sera::toolbox
