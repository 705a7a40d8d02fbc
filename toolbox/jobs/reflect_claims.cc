#include "sera/toolbox/jobs/reflect_claims.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "sera/learning/necessity_degree.h"
#include "sera/learning/statistics.h"
#include "sera/toolbox/io/csv_table.h"
#include "sera/toolbox/jobs/learn_reflect_write.h"

namespace sera::toolbox {
namespace {

using learning::ReflectionStatus;

double MeanOf(const std::vector<double>& v) { return learning::Summarize(v).mean; }
double SumOf(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x;
  return s;
}

bool HoldsAt(ClaimRule rule, const std::vector<double>& lhs, const std::vector<double>& rhs, std::size_t i) {
  const double r = rhs.size() == 1 ? rhs[0] : rhs[i];
  switch (rule) {
    case ClaimRule::kAtMost:
      return lhs[i] <= r;
    case ClaimRule::kBelow:
      return lhs[i] < r;
    case ClaimRule::kAbove:
      return lhs[i] > r;
    default:
      return false;
  }
}

// Weights (kg) new in more than half of the runs under (ΔC_Qe, α_th).
std::vector<double> NewWeights(const ReflectStudyResult& r, double dcq_e, double alpha_th) {
  const ReflectStudySettings& s = r.settings;
  std::vector<double> out;
  for (std::size_t w = 0; w < s.weights.size(); ++w) {
    int n = 0;
    for (int run = 0; run < s.runs; ++run) n += learning::IsNewSituation(AlphaWith(s, r.monitor[run][w].reading, dcq_e), alpha_th);
    if (2 * n > s.runs) out.push_back(s.weights[w]);
  }
  return out;
}

int WeightIndex(const ReflectStudySettings& s, double kg) {
  for (std::size_t w = 0; w < s.weights.size(); ++w) {
    if (std::abs(s.weights[w] - kg) < 1e-9) return static_cast<int>(w);
  }
  return -1;
}

// Mean over runs of a Table 2.3 case field.
template <class F>
double Table23Mean(const ReflectStudyResult& r, int v, int w, F field) {
  std::vector<double> x;
  for (int run = 0; run < r.settings.runs; ++run) x.push_back(field(r.table23[v][run][w].report));
  return MeanOf(x);
}

void AlphaClaims(const ReflectStudyResult& r, std::vector<Claim>& out) {
  const ReflectStudySettings& s = r.settings;
  const int nw = static_cast<int>(s.weights.size());
  std::vector<double> loose(nw), strict(nw);
  for (int w = 0; w < nw; ++w) {
    std::vector<double> l, t;
    for (int run = 0; run < s.runs; ++run) {
      l.push_back(AlphaWith(s, r.monitor[run][w].reading, s.figure_cog_change_e_m));
      t.push_back(AlphaWith(s, r.monitor[run][w].reading, s.strict_cog_change_e_m));
    }
    loose[w] = MeanOf(l);
    strict[w] = MeanOf(t);
  }
  out.push_back(Judged("1a", "alpha rises with payload against the designed policy (loose dCQ_e)",
                       ClaimRule::kIncreasing, loose, {}, "mean alpha per weight, dCQ_e loose"));
  out.push_back(Judged("1b", "alpha rises with payload against the designed policy (strict dCQ_e)",
                       ClaimRule::kIncreasing, strict, {}, "mean alpha per weight, dCQ_e strict"));
  out.push_back(ByConstruction("2", "a stricter dCQ_e never gives a smaller alpha", ClaimRule::kAtMost, loose, strict,
                               "mean alpha loose (lhs) and strict (rhs) per weight; (2.1) is monotone in dCQ_e"));
  std::vector<double> settled;
  for (const LearningRow& row : TabulateIndependent(r).learning) {
    settled.push_back(row.checks > 0 ? static_cast<double>(row.settled_checks) / row.checks : 0.0);
  }
  out.push_back(Judged("L1", "issue 23: the learned policy settles (TC <= TC_th) in >= 90 % of greedy checks after "
                       "learning at every weight", ClaimRule::kWithin, settled, {0.9, 1.0},
                       "per weight: settled share of the checks in the second half of each run's budget, pooled"));
  // Claims 3a-3c name the seed's thresholds: read at Figure 2.3's pair.
  const double th = s.figure_alpha_threshold, th2 = s.aggressive_alpha_threshold;
  const double dl = s.figure_cog_change_e_m, ds = s.strict_cog_change_e_m;
  out.push_back(Judged("3a", "loose dCQ_e, alpha_th 0.5: exactly {0.25, 0.3} kg are new", ClaimRule::kSetEquals,
                       NewWeights(r, dl, th), {0.25, 0.3}, "weights new in more than half of the runs"));
  out.push_back(Judged("3b", "loose dCQ_e, alpha_th 0.3: {0.2, 0.25, 0.3} kg are new", ClaimRule::kSetEquals,
                       NewWeights(r, dl, th2), {0.2, 0.25, 0.3}, "weights new in more than half of the runs"));
  out.push_back(Judged("3c", "strict dCQ_e, alpha_th 0.5: {0.2, 0.25, 0.3} kg are new", ClaimRule::kSetEquals,
                       NewWeights(r, ds, th), {0.2, 0.25, 0.3}, "weights new in more than half of the runs"));
  const int w01 = WeightIndex(s, s.designed_payload_kg), w03 = WeightIndex(s, 0.3), w025 = WeightIndex(s, 0.25);
  out.push_back(w01 < 0 ? NotChecked("4", "the designed policy in its own situation has a near-floor alpha", "designed payload not among the weights")
                        : Judged("4", "the designed policy in its own situation has a near-floor alpha (<= 0.07; seed 0.06)",
                                 ClaimRule::kAtMost, {loose[w01]}, {0.07}, "mean alpha at the designed payload"));
  out.push_back(w03 < 0 ? NotChecked("5", "0.3 kg gives alpha = 1", "0.3 kg not among the weights")
                        : Judged("5", "0.3 kg under the designed policy gives alpha = 1 (>= 0.995, A26)", ClaimRule::kWithin,
                                 {loose[w03]}, {0.995, 1.0}, "mean alpha at 0.3 kg"));
  if (w03 < 0 || w025 < 0) {
    out.push_back(NotChecked("6", "episode_max(0.3) > episode_max(0.25)", "0.25 or 0.3 kg not among the weights"));
  } else {
    std::vector<double> e3, e25;
    for (int run = 0; run < s.runs; ++run) {
      e3.push_back(static_cast<double>(r.table23[0][run][w03].report.episode_max));
      e25.push_back(static_cast<double>(r.table23[0][run][w025].report.episode_max));
    }
    out.push_back(Judged("6", "episode_max (2.6) at 0.3 kg exceeds that at 0.25 kg in every run", ClaimRule::kAbove, e3,
                         e25, "per run: episode_max at 0.3 kg (lhs), at 0.25 kg (rhs), Table 2.3's first variant"));
  }
}

void TerminationClaims(const ReflectStudyResult& r, std::vector<Claim>& out) {
  const ReflectStudySettings& s = r.settings;
  const std::vector<TerminationVariant> variants = Table23Variants();
  std::vector<double> kept_tc, finished_tc, finished_th, failed_tc;
  for (std::size_t v = 0; v < variants.size(); ++v) {
    for (int run = 0; run < s.runs; ++run) {
      for (const ReflectCase& c : r.table23[v][run]) {
        const learning::ReflectionReport& x = c.report;
        if (x.status == ReflectionStatus::kNotNew) kept_tc.push_back(x.tc_before);
        if (x.status == ReflectionStatus::kFinished) {
          finished_tc.push_back(x.tc);
          finished_th.push_back(variants[v].tc_threshold);
        }
        if (x.status == ReflectionStatus::kStable || x.status == ReflectionStatus::kUnstable) failed_tc.push_back(x.tc);
      }
    }
  }
  for (const auto& run : r.max_payload_search) {
    for (const ReflectCase& c : run) {
      if (c.report.status == ReflectionStatus::kStable || c.report.status == ReflectionStatus::kUnstable) {
        failed_tc.push_back(c.report.tc);
      }
    }
  }
  out.push_back(ByConstruction("7", "situations that are not new report TC = 0 and spend 0 episodes",
                               ClaimRule::kAtMost, kept_tc, {s.reflection.termination.tc_threshold},
                               "the kept policies' own TC in Table 2.3's not-new cases (lhs) against TC_th: "
                               "the claim is true by the rule TC := 0, these say whether the kept policy settles"));
  out.push_back(ByConstruction("8", "every finished reflection ends with TC <= TC_th", ClaimRule::kAtMost, finished_tc,
                               finished_th, "finished reflections' TC (lhs) and their TC_th (rhs): the stop rule"));
  std::vector<double> just_below;
  for (std::size_t i = 0; i < finished_tc.size(); ++i) just_below.push_back(finished_tc[i] / finished_th[i]);
  out.push_back(Judged("8b", "finished reflections end just below TC_th (TC / TC_th in [0.8, 1]; seed 0.97-0.99)",
                       ClaimRule::kWithin, just_below, {0.8, 1.0}, "TC / TC_th of every finished reflection"));
  const int w3 = WeightIndex(s, 0.3), w25 = WeightIndex(s, 0.25);
  if (w3 < 0 || w25 < 0) {
    out.push_back(NotChecked("9", "0.3 kg needs more episodes than 0.25 kg", "0.25 or 0.3 kg not among the weights"));
    out.push_back(NotChecked("10", "TC_th 0.6 needs more episodes at 0.25 kg", "0.25 or 0.3 kg not among the weights"));
    out.push_back(NotChecked("11", "c1, c2 = 20, 80 needs more episodes at 0.25 kg", "0.25 or 0.3 kg not among the weights"));
  } else {
    auto episodes = [](const learning::ReflectionReport& x) { return static_cast<double>(x.episodes); };
    auto finished = [](const learning::ReflectionReport& x) { return x.status == ReflectionStatus::kFinished ? 1.0 : 0.0; };
    out.push_back(Judged("9", "0.3 kg needs more episodes than 0.25 kg (Table 2.3, 80/20/0.7)", ClaimRule::kAbove,
                         {Table23Mean(r, 0, w3, episodes)}, {Table23Mean(r, 0, w25, episodes)},
                         "mean episodes at 0.3 kg (lhs) and 0.25 kg (rhs)"));
    out.push_back(Judged("10", "TC_th 0.6: 0.25 kg needs more episodes than at 0.7, and 0.3 kg does not finish",
                         ClaimRule::kAbove, {Table23Mean(r, 1, w25, episodes), 1.0 - Table23Mean(r, 1, w3, finished)},
                         {Table23Mean(r, 0, w25, episodes), 0.5},
                         "mean episodes at 0.25 kg, TC_th 0.6 (lhs) vs 0.7 (rhs); share of runs in which 0.3 kg "
                         "does not finish at TC_th 0.6 (lhs) vs 0.5"));
    out.push_back(Judged("11", "c1, c2 = 20, 80: 0.25 kg needs more episodes, and 0.3 kg does not finish",
                         ClaimRule::kAbove, {Table23Mean(r, 2, w25, episodes), 1.0 - Table23Mean(r, 2, w3, finished)},
                         {Table23Mean(r, 0, w25, episodes), 0.5},
                         "mean episodes at 0.25 kg, c 20/80 (lhs) vs 80/20 (rhs); share of runs in which 0.3 kg "
                         "does not finish with c 20/80 (lhs) vs 0.5"));
  }
  out.push_back(failed_tc.empty()
                    ? NotChecked("12", "a reflection that does not finish still has TC <= TC_th_max",
                                 "no reflection of Table 2.3 or the max-payload search failed to finish")
                    : Judged("12", "a reflection that does not finish still has TC <= TC_th_max (no crash)",
                             ClaimRule::kAtMost, failed_tc, {s.reflection.termination.tc_threshold_max},
                             "TC of every unfinished reflection (Table 2.3 and the max-payload search)"));
}

void PerformanceClaims(const ReflectStudyResult& r, const ReflectStudies& studies, std::vector<Claim>& out) {
  const ReflectStudySettings& s = r.settings;
  const int w1 = WeightIndex(s, 0.1), w15 = WeightIndex(s, 0.15), w2 = WeightIndex(s, 0.2);
  if (!studies.independent || w1 < 0 || w15 < 0 || w2 < 0) {
    out.push_back(NotChecked("13", "without reflection performance falls 0.1 -> 0.15 -> 0.2 kg", "independent study or weights missing"));
  } else {
    std::vector<double> p;
    for (int w : {w1, w15, w2}) {
      std::vector<double> x;
      for (int run = 0; run < s.runs; ++run) x.push_back(r.monitor[run][w].outcome.crashed ? 0.0 : r.monitor[run][w].outcome.performance);
      p.push_back(MeanOf(x));
    }
    out.push_back(Judged("13", "without reflection performance falls 0.1 -> 0.15 -> 0.2 kg", ClaimRule::kDecreasing, p,
                         {}, "mean performance (100/ITSE, a failed flight 0) of the designed policy at 0.1, 0.15, 0.2 kg"));
  }
  // 14, 15: the mission's reflection at 0.25 kg and the flight at 0.3 kg.
  std::vector<double> after25, kept3;
  if (studies.mission) {
    for (int run = 0; run < s.runs; ++run) {
      for (const ReflectCase& c : r.mission_reflective[run]) {
        const learning::ReflectionReport& x = c.report;
        if (std::abs(c.weight_kg - 0.25) < 1e-9 && x.status == ReflectionStatus::kFinished) after25.push_back(x.deployed.outcome.performance);
        if (std::abs(c.weight_kg - 0.3) < 1e-9 && std::abs(c.from_kg - 0.25) < 1e-9 && !x.new_situation) {
          kept3.push_back(x.monitored.outcome.crashed ? 0.0 : 1.0);
        }
      }
    }
  }
  out.push_back(after25.empty() ? NotChecked("14", "after reflecting at 0.25 kg performance recovers", "no mission run finished a reflection at 0.25 kg")
                                : Judged("14", "after reflecting at 0.25 kg the flight does not fail (performance recovers)",
                                         ClaimRule::kAbove, after25, {0.0}, "deployed performance after each finished 0.25 kg reflection"));
  out.push_back(kept3.empty() ? NotChecked("15", "0.3 kg on the 0.25 kg policy: not new and acceptable", "no mission run kept its 0.25 kg policy at 0.3 kg")
                              : Judged("15", "0.3 kg flown on the kept 0.25 kg policy does not fail", ClaimRule::kAbove, kept3,
                                       {0.5}, "per run that kept it: 1 if the flight did not fail"));
  if (!studies.max_payload) {
    out.push_back(NotChecked("16", "the heaviest payload handled is 0.34 kg", "max-payload study not run"));
  } else {
    out.push_back(Judged("16", "the heaviest payload handled is 0.34 kg (within 0.02 kg)", ClaimRule::kWithin,
                         r.max_payload_kg, {0.32, 0.36}, "per run: heaviest payload handled (kg; -1: none)"));
  }
}

void MissionClaims(const ReflectStudyResult& r, std::vector<Claim>& out) {
  const ReflectStudySettings& s = r.settings;
  const int changes = static_cast<int>(s.weights.size()) - 1;
  // af, ae, rf, re: mean failures and flights of every kind per change, always-RL and SR.
  std::vector<double> kept_cost, af(changes), ae(changes), rf(changes), re(changes), rate, learn_af(changes);
  std::vector<double> sr_both, ar_both, deployed_failed;
  for (int c = 0; c < changes; ++c) {
    std::vector<double> a1, a2, b1, b2, ep_always, fail_always;
    for (int run = 0; run < s.runs; ++run) {
      const learning::ReflectionReport& x = r.mission_reflective[run][c].report;
      const learning::ReflectionReport& y = r.mission_always[run][c].report;
      if (!x.new_situation) kept_cost.push_back(static_cast<double>(x.episodes + x.failures));
      // Every flight of the change is a cost (issue 23, item 3): learning
      // episodes, monitoring flights and the deployed flight, and their failures.
      const learning::MissionCost cx = learning::CostOf(x), cy = learning::CostOf(y);
      a1.push_back(static_cast<double>(cy.failures()));
      a2.push_back(static_cast<double>(cy.flights()));
      b1.push_back(static_cast<double>(cx.failures()));
      b2.push_back(static_cast<double>(cx.flights()));
      ep_always.push_back(static_cast<double>(y.episodes));
      fail_always.push_back(static_cast<double>(y.failures));
      if (x.new_situation) {
        sr_both.push_back(static_cast<double>(x.episodes));
        ar_both.push_back(static_cast<double>(y.episodes));
      }
      deployed_failed.push_back(x.deployed.outcome.crashed ? 1.0 : 0.0);
    }
    af[c] = MeanOf(a1), ae[c] = MeanOf(a2), rf[c] = MeanOf(b1), re[c] = MeanOf(b2);
    learn_af[c] = MeanOf(fail_always);
    const double episodes = MeanOf(ep_always);
    rate.push_back(episodes > 0 ? learn_af[c] / episodes : 0.0);
  }
  out.push_back(ByConstruction("17", "the self-reflective method spends 0 episodes and 0 failures where alpha <= alpha_th",
                               ClaimRule::kAtMost, kept_cost, {0.0}, "episodes + failures of every not-new change"));
  std::vector<double> lhs = rf, rhs = af;
  lhs.insert(lhs.end(), re.begin(), re.end());
  rhs.insert(rhs.end(), ae.begin(), ae.end());
  out.push_back(Judged("18", "self-reflective failures and flights <= always-RL at every change (every flight: "
                       "learning, monitoring, deployed)", ClaimRule::kAtMost, lhs, rhs,
                       "per change mean SR failures, then SR flights (lhs) against always-RL's (rhs)"));
  out.push_back(Judged("18b", "... and fewer failures and flights in total", ClaimRule::kBelow,
                       {SumOf(rf), SumOf(re)}, {SumOf(af), SumOf(ae)},
                       "total mean failures, flights (every kind): SR (lhs), always-RL (rhs)"));
  out.push_back(sr_both.empty() ? NotChecked("19", "where both re-learn the self-reflective method uses fewer episodes", "the self-reflective method never re-learned")
                                : Judged("19", "where both re-learn the self-reflective method uses fewer episodes", ClaimRule::kBelow,
                                         sr_both, ar_both, "episodes per (run, change) where SR re-learned: SR (lhs), always-RL (rhs)"));
  Claim c20 = Judged("20", "always-RL failures grow along the timeline", ClaimRule::kIncreasing, learn_af, {},
                     "mean always-RL learning failures per change");
  out.push_back(c20);
  out.push_back(Judged("21", "failures per learning episode are 16-18 % (within 14-20 %)", ClaimRule::kWithin, rate,
                       {0.14, 0.20}, "always-RL failures / episodes per change (means)"));
  out.push_back(Judged("24", "the self-reflective strategy finishes the task: no deployed policy's flight fails",
                       ClaimRule::kAtMost, deployed_failed, {0.0},
                       "per (change, run): 1 if the self-reflective deployed (or kept) policy's flight failed"));
}

void RetestClaims(const ReflectStudyResult& r, std::vector<Claim>& out) {
  const ReflectStudySettings& s = r.settings;
  std::vector<double> a2, a3, newly;
  const int w2 = WeightIndex(s, 0.2), w3 = WeightIndex(s, 0.3);
  std::vector<int> counts(s.weights.size(), 0);
  int runs = 0;
  // §2.6.6 states these at the seed's thresholds (ΔC_Qe 0.15 m, α_th 0.5):
  // the readings are the mission's, α is read at Figure 2.3's pair.
  auto alpha = [&](int run, std::size_t w) { return AlphaWith(s, r.retest[run][w].reading, s.figure_cog_change_e_m); };
  for (int run = 0; run < s.runs; ++run) {
    if (r.retest[run].size() != s.weights.size()) continue;
    ++runs;
    for (std::size_t w = 0; w < s.weights.size(); ++w) {
      counts[w] += learning::IsNewSituation(alpha(run, w), s.figure_alpha_threshold);
    }
    if (w2 >= 0 && w3 >= 0) {
      a2.push_back(alpha(run, w2));
      a3.push_back(alpha(run, w3));
    }
  }
  if (runs == 0) {
    out.push_back(NotChecked("22", "after adapting to 0.25 kg only 0.1 kg is new", "no mission run adapted at 0.25 kg"));
    out.push_back(NotChecked("23", "alpha(0.2 | 0.25 policy) > alpha(0.3 | 0.25 policy)", "no mission run adapted at 0.25 kg"));
    return;
  }
  for (std::size_t w = 0; w < s.weights.size(); ++w) {
    if (2 * counts[w] > runs) newly.push_back(s.weights[w]);
  }
  out.push_back(Judged("22", "after adapting to 0.25 kg only 0.1 kg is new", ClaimRule::kSetEquals, newly, {0.1},
                       "weights new in more than half of the re-tested runs"));
  out.push_back(Judged("23", "alpha(0.2 | 0.25 policy) > alpha(0.3 | 0.25 policy)", ClaimRule::kAbove, a2, a3,
                       "per re-tested run: alpha at 0.2 kg (lhs), at 0.3 kg (rhs)"));
}

void RetuneClaims(const std::vector<RetuneTimeline>& t, std::vector<Claim>& out) {
  const RetuneTimeline& refl = t[0];
  const RetuneTimeline& always = t[1];
  std::vector<double> kept, sr, ar;
  for (std::size_t c = 0; c < refl.changes.size(); ++c) {
    if (!refl.changes[c].report.new_situation) kept.push_back(static_cast<double>(refl.changes[c].report.episodes));
    sr.push_back(static_cast<double>(refl.changes[c].simulations));
    ar.push_back(static_cast<double>(always.changes[c].simulations));
  }
  out.push_back(ByConstruction("R1", "re-tuning: a change that is not new costs 0 tunings", ClaimRule::kAtMost, kept, {0.0},
                               "tunings of every not-new change"));
  out.push_back(Judged("R2", "self-reflective re-tuning spends fewer simulations at every change", ClaimRule::kBelow, sr, ar,
                       "simulations per change: self-reflective (lhs), always (rhs)"));
  out.push_back(Judged("R2b", "... and in total", ClaimRule::kBelow, {SumOf(sr)}, {SumOf(ar)}, "total simulations"));
  const RetuneVerdict v = JudgeRetune(t, 0.2);
  const int judged = static_cast<int>(refl.changes.size()) - v.both_failed;
  out.push_back(judged == 0 ? NotChecked("R3", "self-reflective gains fly within 80 % of always re-tuning's", "always re-tuning's gains failed at every change")
                            : Judged("R3", "after every change where always re-tuning's gains fly, the self-reflective gains fly with >= 80 % of its performance",
                                     ClaimRule::kAbove, {v.within ? 1.0 : 0.0}, {0.5},
                                     "1 if within the margin at every judged change (" + std::to_string(judged) + " judged)"));
}

}  // namespace

std::string_view ClaimVerdictName(ClaimVerdict verdict) {
  switch (verdict) {
    case ClaimVerdict::kHolds:
      return "holds";
    case ClaimVerdict::kDoesNotHold:
      return "does not hold";
    case ClaimVerdict::kNotChecked:
      return "not checked";
    case ClaimVerdict::kByConstruction:
      return "by construction";
  }
  return "?";
}

std::string_view ClaimRuleName(ClaimRule rule) {
  switch (rule) {
    case ClaimRule::kIncreasing:
      return "increasing";
    case ClaimRule::kDecreasing:
      return "decreasing";
    case ClaimRule::kAtMost:
      return "at most";
    case ClaimRule::kBelow:
      return "below";
    case ClaimRule::kAbove:
      return "above";
    case ClaimRule::kWithin:
      return "within";
    case ClaimRule::kSetEquals:
      return "set equals";
  }
  return "?";
}

ClaimVerdict Judge(ClaimRule rule, const std::vector<double>& lhs, const std::vector<double>& rhs) {
  if (lhs.empty()) return ClaimVerdict::kNotChecked;
  for (double x : lhs) {
    if (std::isnan(x)) return ClaimVerdict::kNotChecked;
  }
  for (double x : rhs) {
    if (std::isnan(x)) return ClaimVerdict::kNotChecked;
  }
  auto verdict = [](bool holds) { return holds ? ClaimVerdict::kHolds : ClaimVerdict::kDoesNotHold; };
  switch (rule) {
    case ClaimRule::kIncreasing:
    case ClaimRule::kDecreasing: {
      if (lhs.size() < 2) return ClaimVerdict::kNotChecked;
      bool holds = true;
      for (std::size_t i = 1; i < lhs.size(); ++i) {
        holds = holds && (rule == ClaimRule::kIncreasing ? lhs[i] > lhs[i - 1] : lhs[i] < lhs[i - 1]);
      }
      return verdict(holds);
    }
    case ClaimRule::kWithin: {
      if (rhs.size() != 2) return ClaimVerdict::kNotChecked;
      bool holds = true;
      for (double x : lhs) holds = holds && x >= rhs[0] && x <= rhs[1];
      return verdict(holds);
    }
    case ClaimRule::kSetEquals: {
      bool holds = lhs.size() == rhs.size();
      for (std::size_t i = 0; holds && i < lhs.size(); ++i) {
        holds = std::any_of(rhs.begin(), rhs.end(), [&](double y) { return std::abs(y - lhs[i]) < 1e-9; }) &&
                std::any_of(lhs.begin(), lhs.end(), [&](double y) { return std::abs(y - rhs[i]) < 1e-9; });
      }
      return verdict(holds);
    }
    default: {
      if (rhs.size() != 1 && rhs.size() != lhs.size()) return ClaimVerdict::kNotChecked;
      bool holds = true;
      for (std::size_t i = 0; i < lhs.size(); ++i) holds = holds && HoldsAt(rule, lhs, rhs, i);
      return verdict(holds);
    }
  }
}

Claim Judged(std::string id, std::string text, ClaimRule rule, std::vector<double> lhs, std::vector<double> rhs,
             std::string numbers) {
  Claim c{std::move(id), std::move(text), rule, std::move(lhs), std::move(rhs), std::move(numbers)};
  c.verdict = Judge(c.rule, c.lhs, c.rhs);
  return c;
}

Claim ByConstruction(std::string id, std::string text, ClaimRule rule, std::vector<double> lhs,
                     std::vector<double> rhs, std::string numbers) {
  Claim c{std::move(id), std::move(text), rule, std::move(lhs), std::move(rhs), std::move(numbers)};
  c.verdict = ClaimVerdict::kByConstruction;
  return c;
}

Claim NotChecked(std::string id, std::string text, std::string why) {
  Claim c;
  c.id = std::move(id);
  c.text = std::move(text);
  c.numbers = "not checked: " + why;
  c.verdict = ClaimVerdict::kNotChecked;
  return c;
}

std::vector<Claim> ReflectClaims(const ReflectStudyResult& r, const ReflectStudies& studies,
                                 const std::vector<RetuneTimeline>* retune) {
  std::vector<Claim> out;
  if (studies.independent) {
    AlphaClaims(r, out);
    TerminationClaims(r, out);
  } else {
    for (const char* id : {"1a", "1b", "L1", "2", "3a", "3b", "3c", "4", "5", "6", "7", "8", "8b", "9", "10", "11", "12"}) {
      out.push_back(NotChecked(id, "alpha, (2.6) and Table 2.3", "independent study not run"));
    }
  }
  PerformanceClaims(r, studies, out);
  if (studies.mission) {
    MissionClaims(r, out);
    RetestClaims(r, out);
  } else {
    for (const char* id : {"17", "18", "19", "20", "21", "24", "22", "23"}) {
      out.push_back(NotChecked(id, "the mission (Table 2.4, §2.6.6)", "mission study not run"));
    }
  }
  if (retune && retune->size() == 3) {
    RetuneClaims(*retune, out);
  } else {
    for (const char* id : {"R1", "R2", "R2b", "R3"}) out.push_back(NotChecked(id, "re-tuning as the learner", "retune study not run"));
  }
  return out;
}

void WriteClaimsCsv(const std::vector<Claim>& claims, const std::filesystem::path& out) {
  CsvTable csv({"id", "claim", "verdict", "rule", "lhs", "rhs", "numbers"});
  auto join = [](const std::vector<double>& v) {
    std::string s;
    for (double x : v) s += (s.empty() ? "" : " ") + FormatDouble(x);
    return s;
  };
  for (const Claim& c : claims) {
    csv.AddRow({c.id, c.text, std::string(ClaimVerdictName(c.verdict)), std::string(ClaimRuleName(c.rule)), join(c.lhs),
                join(c.rhs), c.numbers});
  }
  csv.Write(out / "claims.csv");
}

}  // namespace sera::toolbox
