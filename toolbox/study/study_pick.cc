#include "sera/toolbox/study/study_pick.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "sera/toolbox/study/study_file.h"

namespace sera::toolbox {
namespace {

std::string Rounded(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

std::vector<HardGoalRecord> HardGoalRecords(const Study& study, const std::vector<CaseIndicators>& ind, int g) {
  std::vector<HardGoalRecord> records;
  for (int m = 0; m < static_cast<int>(study.methods.size()); ++m) {
    if (study.methods[m].kind == StudyMethodKind::kMpc) continue;
    HardGoalRecord r{m};
    for (size_t i = 0; i < study.cases.size(); ++i) {
      const StudyCase& c = study.cases[i];
      if (c.group != g || c.method != m || !ind[i].finished) continue;
      ++r.runs;
      const CaseOutcome& o = ind[i].outcome;
      if (o.status == "ok" && o.front.cols() > 0 && !o.MissesHardGoals()) ++r.met;
    }
    records.push_back(r);
  }
  return records;
}

const SampleSummary* HypervolumeSummary(const StudyTables& t, int g, int m) {
  for (const auto& s : t.stats)
    if (s.group == g && s.method == m && s.indicator == "hypervolume" && s.summary.n > 0) return &s.summary;
  return nullptr;
}

double MedianHypervolume(const StudyTables& t, int g, int m) {
  const SampleSummary* s = HypervolumeSummary(t, g, m);
  return s ? s->median : NAN;
}

const PairTest* HypervolumeTest(const StudyTables& t, int g, int a, int b) {
  for (const auto& p : t.pairs)
    if (p.group == g && p.indicator == "hypervolume" &&
        ((p.method_a == a && p.method_b == b) || (p.method_a == b && p.method_b == a)))
      return &p;
  return nullptr;
}

// 2 / C(n_a + n_b, n_a): the smallest two-sided p an exact test of these sizes gives.
double ExactPFloor(int n_a, int n_b) {
  double c = 1.0;
  for (int k = 1; k <= n_a; ++k) c = c * (n_b + k) / k;
  return 2.0 / c;
}

// Why the leader's lead over rival is not established; empty when the
// Holm-corrected test says the leader is better at 0.05.
std::string Doubt(const Study& study, const StudyTables& t, int g, int leader, int rival) {
  const std::string& a = study.methods[leader].label;
  const std::string& b = study.methods[rival].label;
  const PairTest* p = HypervolumeTest(t, g, leader, rival);
  if (!p) return "no test compares " + a + " with " + b + " (each needs two or more seeded runs)";
  if (p->p_holm <= 0.05 && p->verdict == a) return "";
  std::string d = "its lead over " + b + " is not significant (Holm-corrected Wilcoxon p = " + Rounded(p->p_holm) + ")";
  const int n_a = HypervolumeSummary(t, g, leader)->n, n_b = HypervolumeSummary(t, g, rival)->n;
  if (p->test.exact && ExactPFloor(n_a, n_b) > 0.05)
    d += "; with " + std::to_string(n_a) + " and " + std::to_string(n_b) + " runs no p can fall below " +
         Rounded(ExactPFloor(n_a, n_b)) + ", so more seeds are needed";
  return d;
}

std::string RecordsText(const Study& study, const std::vector<HardGoalRecord>& records) {
  std::string text;
  for (const auto& r : records)
    text += (text.empty() ? "" : ", ") + study.methods[r.method].label + " " + std::to_string(r.met) + " of " +
            std::to_string(r.runs);
  return text;
}

// Rules 2 and 3 among the tuners that pass rule 1 (two or more); records:
// how often each met the hard goals, in words.
void PickAmong(const Study& study, const StudyTables& t, std::vector<int> candidates, const std::string& records,
               GroupPick& pick) {
  const int g = pick.group;
  std::stable_sort(candidates.begin(), candidates.end(),
                   [&](int a, int b) { return MedianHypervolume(t, g, a) > MedianHypervolume(t, g, b); });
  const int leader = candidates[0];
  const double lead = MedianHypervolume(t, g, leader);
  const std::string& name = study.methods[leader].label;
  pick.verdict = PickVerdict::kCannotTell;
  if (MedianHypervolume(t, g, candidates[1]) == lead) {
    pick.reason = "runs meeting every hard goal: " + records + "; " + name + " and " + study.methods[candidates[1]].label +
                  " tie on median hypervolume (" + Rounded(lead) + ")";
    return;
  }
  pick.method = leader;
  std::string rivals, above, doubt;
  for (size_t k = 1; k < candidates.size() && doubt.empty(); ++k) {
    const std::string rival = study.methods[candidates[k]].label + "'s " + Rounded(MedianHypervolume(t, g, candidates[k]));
    rivals += (k > 1 ? ", " : "") + rival;
    doubt = Doubt(study, t, g, leader, candidates[k]);
    if (doubt.empty())
      above += (k > 1 ? ", " : "") + rival + " (Holm-corrected Wilcoxon p = " +
               Rounded(HypervolumeTest(t, g, leader, candidates[k])->p_holm) + ")";
  }
  if (!doubt.empty()) {
    pick.reason = "runs meeting every hard goal: " + records + "; " + name + " leads on median hypervolume (" +
                  Rounded(lead) + " against " + rivals + "), but " + doubt;
    return;
  }
  pick.verdict = PickVerdict::kPick;
  pick.reason = "meets every hard goal in most runs (" + records + ") and has the highest median hypervolume, " +
                Rounded(lead) + ", significantly above " + above;
}

GroupPick PickInGroup(const Study& study, const std::vector<CaseIndicators>& ind, const StudyTables& t, int g) {
  GroupPick pick;
  pick.group = g;
  pick.hard_goals = HardGoalRecords(study, ind, g);
  const std::string records = RecordsText(study, pick.hard_goals);
  std::vector<int> candidates;
  for (const auto& r : pick.hard_goals)
    if (r.Mostly()) candidates.push_back(r.method);
  if (candidates.empty()) {
    pick.reason = "no tuner meets every hard goal in most of its runs (runs meeting them: " + records + ")";
  } else if (candidates.size() == 1) {
    pick.verdict = PickVerdict::kPick;
    pick.method = candidates[0];
    pick.reason = "the only tuner that meets every hard goal in most of its runs (runs meeting them: " + records + ")";
  } else {
    PickAmong(study, t, candidates, records, pick);
  }
  return pick;
}

}  // namespace

std::vector<GroupPick> PickMethods(const Study& study, const std::vector<CaseIndicators>& ind, const StudyTables& t) {
  std::vector<GroupPick> picks;
  for (int g = 0; g < static_cast<int>(study.groups.size()); ++g) picks.push_back(PickInGroup(study, ind, t, g));
  return picks;
}

}  // namespace sera::toolbox
