#pragma once
// The measurable claims of seed ch. 2 (shared/seed/chapter2.md §5, 1-24) and
// of the re-tuning learner (R1-R3), judged on a study's results (issue 23,
// item 5). Every claim carries the numbers it was judged on (lhs, rhs) and
// the rule that turns them into a verdict, so the verdict can be recomputed
// from what claims.csv prints:
//   holds | does not hold  the rule applied to the numbers;
//   not checked            the run does not exercise the claim (a study not
//                          run, no case of the kind the claim is about);
//   by construction        the code's own rules make it true (the stop rule,
//                          TC := 0 when not new); never reported as a finding.
//
//   const std::vector<toolbox::Claim> claims = toolbox::ReflectClaims(result, studies, &timelines);
//   toolbox::WriteClaimsCsv(claims, out);   // claims.csv

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "sera/toolbox/jobs/reflect_retune.h"
#include "sera/toolbox/jobs/reflect_study.h"

namespace sera::toolbox {

enum class ClaimVerdict { kHolds, kDoesNotHold, kNotChecked, kByConstruction };
// "holds", "does not hold", "not checked", "by construction".
std::string_view ClaimVerdictName(ClaimVerdict verdict);

// How the numbers give the verdict. rhs of size 1 applies to every lhs entry.
enum class ClaimRule {
  kIncreasing,  // lhs strictly increasing
  kDecreasing,  // lhs strictly decreasing
  kAtMost,      // lhs[i] <= rhs[i]
  kBelow,       // lhs[i] < rhs[i]
  kAbove,       // lhs[i] > rhs[i]
  kWithin,      // rhs = {lo, hi}: lo <= lhs[i] <= hi
  kSetEquals,   // {lhs} = {rhs} (entries within 1e-9)
};
// "increasing", "decreasing", "at most", "below", "above", "within", "set equals".
std::string_view ClaimRuleName(ClaimRule rule);

// The rule on the numbers: kHolds or kDoesNotHold; kNotChecked when lhs is
// empty, a size does not match, or a number is NaN.
ClaimVerdict Judge(ClaimRule rule, const std::vector<double>& lhs, const std::vector<double>& rhs);

struct Claim {
  std::string id;    // "1" .. "24", "R1" ..
  std::string text;  // the claim
  ClaimRule rule = ClaimRule::kAtMost;
  std::vector<double> lhs, rhs;
  std::string numbers;  // what lhs and rhs are
  ClaimVerdict verdict = ClaimVerdict::kNotChecked;
};

// A claim judged by its rule.
Claim Judged(std::string id, std::string text, ClaimRule rule, std::vector<double> lhs, std::vector<double> rhs,
             std::string numbers);
// A claim the code makes true; its numbers are still reported.
Claim ByConstruction(std::string id, std::string text, ClaimRule rule, std::vector<double> lhs,
                     std::vector<double> rhs, std::string numbers);
Claim NotChecked(std::string id, std::string text, std::string why);

// Every claim on `result` (the studies in `studies`) and, when `retune` is
// not null, the re-tuning claims on its three timelines.
std::vector<Claim> ReflectClaims(const ReflectStudyResult& result, const ReflectStudies& studies,
                                 const std::vector<RetuneTimeline>* retune);

// claims.csv: id, claim, verdict, rule, lhs, rhs (numbers space-separated), numbers.
void WriteClaimsCsv(const std::vector<Claim>& claims, const std::filesystem::path& out_dir);

}  // namespace sera::toolbox
