#include "sera/toolbox/study/compare_verdict.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "sera/solvers/indicators.h"
#include "sera/toolbox/io/csv_table.h"
#include "sera/toolbox/io/solver_json.h"
#include "sera/toolbox/study/study_aggregate.h"
#include "sera/toolbox/study/study_statistics.h"

namespace sera::toolbox {
namespace {

constexpr double kVerdictInfinity = std::numeric_limits<double>::infinity();
constexpr const char* kHardGoalsMet = "hard_goals_met";

// A number for the report: "missed" for a soft goal of a run that misses a
// hard goal (+inf in the sample), never a dash.
std::string VerdictNumber(double v) {
  if (std::isinf(v)) return "missed";
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", v);
  return b;
}

// The smallest two-sided p the exact rank-sum test can give two samples of
// sizes n and m (no ties): 2 / C(n + m, n), at most 1.
double SmallestExactP(int n, int m) {
  double c = 1.0;
  for (int k = 1; k <= n; ++k) c = c * (m + k) / k;
  return std::min(1.0, 2.0 / c);
}

// One seeded method's values on a criterion, in seed order.
std::vector<double> CriterionValues(const std::vector<const CompareRun*>& runs, const std::string& criterion, int soft) {
  std::vector<double> v;
  for (const CompareRun* r : runs) {
    if (criterion == kHardGoalsMet) v.push_back(r->meets_hard_goals ? 1.0 : 0.0);
    else if (criterion == "hypervolume") v.push_back(r->hypervolume);
    else v.push_back(r->meets_hard_goals ? r->soft[static_cast<std::size_t>(soft)] : kVerdictInfinity);
  }
  return v;
}

// The leader: the unique best median, else empty.
std::string VerdictLeader(const std::vector<VerdictSample>& samples, bool larger_is_better) {
  if (samples.empty()) return "";
  auto better = [&](double a, double b) { return larger_is_better ? a > b : a < b; };
  const VerdictSample* best = &samples.front();
  bool tie = false;
  for (size_t k = 1; k < samples.size(); ++k) {
    if (better(samples[k].median, best->median)) {
      best = &samples[k];
      tie = false;
    } else if (samples[k].median == best->median) {
      tie = true;
    }
  }
  return tie ? "" : best->method;
}

// Every pair of seeded methods tested, Holm-corrected as one family.
std::vector<VerdictPair> VerdictPairs(const std::vector<VerdictSample>& samples, bool larger_is_better) {
  std::vector<VerdictPair> pairs;
  std::vector<double> p;
  for (size_t a = 0; a < samples.size(); ++a)
    for (size_t b = a + 1; b < samples.size(); ++b) {
      const RankSumTest t = WilcoxonRankSum(samples[a].values, samples[b].values);
      const double pairs_ab = static_cast<double>(samples[a].values.size() * samples[b].values.size());
      // u counts the pairs where a's value is the larger (ties half).
      const double larger = t.u / pairs_ab;
      pairs.push_back({samples[a].method, samples[b].method, t.u, t.p_value, 1.0,
                       larger_is_better ? larger : 1.0 - larger});
      p.push_back(t.p_value);
    }
  const std::vector<double> adjusted = HolmAdjust(p);
  for (size_t k = 0; k < pairs.size(); ++k) pairs[k].p_holm = adjusted[k];
  return pairs;
}

// The leader's tests against every other method: its p_holm and its A.
struct LeaderTest {
  std::string rival;
  double p_holm = 1.0, effect = 0.5;
};
std::vector<LeaderTest> LeaderTests(const CriterionVerdict& v) {
  std::vector<LeaderTest> tests;
  for (const VerdictPair& p : v.pairs) {
    if (p.a == v.leader) tests.push_back({p.b, p.p_holm, p.effect_a});
    if (p.b == v.leader) tests.push_back({p.a, p.p_holm, 1.0 - p.effect_a});
  }
  return tests;
}

// The medians; for hard goals met, how many runs met them (the median of
// 0s and 1s hides 2 of 3 against 3 of 3).
std::string MediansText(const CriterionVerdict& v) {
  std::string text;
  const bool counts = v.criterion == kHardGoalsMet;
  for (const VerdictSample& s : v.samples) {
    int met = 0;
    for (double x : s.values) met += x > 0.5 ? 1 : 0;
    text += (text.empty() ? "" : ", ") + s.method + " " +
            (counts ? std::to_string(met) + " of " + std::to_string(s.values.size()) : VerdictNumber(s.median));
  }
  return (counts ? "met in " : "median ") + text;
}

// The verdict in words: who wins and by how much, or why no one does.
void WriteVerdictText(CriterionVerdict& v, double alpha) {
  std::ostringstream out;
  out << v.criterion << ": ";
  if (v.samples.empty()) {
    v.text = out.str() + "no seeded method ran (nsga2, nlopt or ipopt): nothing to rank";
    return;
  }
  if (v.samples.size() < 2) {
    out << v.samples[0].method << " is the only seeded method: nothing to compare (" << MediansText(v) << ")";
    v.text = out.str();
    return;
  }
  if (v.leader.empty()) {
    out << "no leader (a tie on the best median; " << MediansText(v) << ")";
    v.text = out.str();
    return;
  }
  const std::vector<LeaderTest> tests = LeaderTests(v);
  double worst_p = 0.0;
  for (const LeaderTest& t : tests) worst_p = std::max(worst_p, t.p_holm);
  const bool significant = worst_p <= alpha;
  if (significant) v.winner = v.leader;
  out << (significant ? v.leader + " wins" : "no difference is significant at this number of seeds; " + v.leader + " leads")
      << " (" << MediansText(v) << "; against";
  for (size_t k = 0; k < tests.size(); ++k)
    out << (k ? "," : "") << " " << tests[k].rival << " Holm p = " << VerdictNumber(tests[k].p_holm)
        << ", A = " << VerdictNumber(tests[k].effect);
  out << ")";
  if (!significant) {
    int n = std::numeric_limits<int>::max();
    for (const VerdictSample& s : v.samples) n = std::min(n, static_cast<int>(s.values.size()));
    const double floor = SmallestExactP(n, n);
    if (floor * static_cast<double>(v.pairs.size()) > alpha)
      out << "; with " << n << " seed" << (n == 1 ? "" : "s") << " per method no two-sided p can fall below "
          << VerdictNumber(floor) << ", too few for " << v.pairs.size() << " Holm-corrected pair"
          << (v.pairs.size() == 1 ? "" : "s") << " at " << VerdictNumber(alpha) << ": run more seeds";
  }
  v.text = out.str();
}

CriterionVerdict DecideCriterion(const std::string& criterion, int soft, bool larger_is_better,
                                 const std::vector<std::pair<std::string, std::vector<const CompareRun*>>>& methods,
                                 double alpha) {
  CriterionVerdict v;
  v.criterion = criterion;
  v.larger_is_better = larger_is_better;
  for (const auto& [method, runs] : methods) {
    VerdictSample s{method, CriterionValues(runs, criterion, soft), 0.0};
    s.median = SummarizeSample(s.values).median;
    v.samples.push_back(std::move(s));
  }
  if (v.samples.size() >= 2) {
    v.pairs = VerdictPairs(v.samples, larger_is_better);
    v.leader = VerdictLeader(v.samples, larger_is_better);
  } else if (!v.samples.empty()) {
    v.leader = v.samples[0].method;
  }
  WriteVerdictText(v, alpha);
  return v;
}

}  // namespace

std::vector<std::string> SoftGoalNames(const tuning::PidTuningProblem& problem) {
  std::vector<std::string> names;
  for (int i : problem.objective_goals()) names.push_back(problem.goals()[i].Name());
  return names;
}

CompareRun CompareRunOf(const MethodOutcome& o, const tuning::PidTuningProblem& problem) {
  if (!o.scored) throw std::logic_error("CompareRunOf: " + o.name + " was not scored");
  const ScoredGains& s = *o.scored;
  CompareRun r;
  r.method = o.name;
  r.seeded = o.seeded;
  r.seed = o.seed;
  r.flies = s.flies();
  r.meets_hard_goals = s.flies() && s.meets_hard_goals();
  r.front = o.front;
  r.simulations_spent = o.simulations_spent;
  for (int k = 0; k < s.objectives.size(); ++k)
    r.soft.push_back(s.flies() ? s.objectives[k] : std::numeric_limits<double>::quiet_NaN());
  if (!s.flies()) {
    const std::vector<std::string> how = HardGoalMisses(problem, s);
    r.missed.push_back({"diverged", kVerdictInfinity, how.empty() ? "diverged" : how.front()});
    return r;
  }
  for (int goal : problem.constraint_goals()) {
    if (o.loop_goals_unscored && tuning::IsLoopGoal(problem.goals()[goal].type)) {
      r.unscored.push_back(problem.goals()[goal].Name());
      continue;
    }
    const double v = s.evaluation.goal_values[goal];
    if (!(v > 1.0)) continue;
    const std::string text = HardGoalMiss(problem, s, goal);
    r.missed.push_back({problem.goals()[goal].Name(), v, text.empty() ? problem.goals()[goal].Name() : text});
  }
  return r;
}

Eigen::VectorXd CommonReference::Point() const { return ideal + 1.1 * (nadir - ideal); }

CommonReference MeasureHypervolumes(std::vector<CompareRun>& runs) {
  std::vector<Eigen::MatrixXd> fronts;
  for (const CompareRun& r : runs) fronts.push_back(r.front);
  const Eigen::MatrixXd pooled = PooledFront(fronts);
  CommonReference ref;
  for (CompareRun& r : runs) r.hypervolume = 0.0;
  if (pooled.cols() == 0) return ref;
  ref.ideal = pooled.rowwise().minCoeff();
  ref.nadir = pooled.rowwise().maxCoeff();
  const Eigen::VectorXd point = Eigen::VectorXd::Constant(pooled.rows(), 1.1);
  for (CompareRun& r : runs)
    if (r.front.cols() > 0) r.hypervolume = solvers::Hypervolume(NormalizeObjectives(r.front, ref.ideal, ref.nadir), point);
  return ref;
}

CompareVerdict DecideCompareVerdict(const std::vector<CompareRun>& runs, const std::vector<std::string>& soft_goal_names) {
  CompareVerdict verdict;
  std::vector<std::pair<std::string, std::vector<const CompareRun*>>> seeded;
  for (const CompareRun& r : runs) {
    if (r.soft.size() != soft_goal_names.size())
      throw std::invalid_argument("compare verdict: " + r.method + " has " + std::to_string(r.soft.size()) +
                                  " soft-goal values, expected " + std::to_string(soft_goal_names.size()));
    if (!r.seeded) {
      verdict.reference_rows.push_back(r.method);
      continue;
    }
    auto it = std::find_if(seeded.begin(), seeded.end(), [&](const auto& m) { return m.first == r.method; });
    if (it == seeded.end()) {
      seeded.push_back({r.method, {}});
      verdict.seeded.push_back(r.method);
      it = seeded.end() - 1;
    }
    it->second.push_back(&r);
    verdict.seeds = std::max(verdict.seeds, static_cast<int>(it->second.size()));
  }
  verdict.criteria.push_back(DecideCriterion(kHardGoalsMet, -1, true, seeded, verdict.alpha));
  for (size_t k = 0; k < soft_goal_names.size(); ++k)
    verdict.criteria.push_back(DecideCriterion(soft_goal_names[k], static_cast<int>(k), false, seeded, verdict.alpha));
  verdict.criteria.push_back(DecideCriterion("hypervolume", -1, true, seeded, verdict.alpha));
  return verdict;
}

nlohmann::json CompareRunJson(const CompareRun& r, const std::vector<std::string>& names) {
  nlohmann::json j = {{"method", r.method}, {"seed", r.seeded ? nlohmann::json(r.seed) : nlohmann::json(nullptr)},
                      {"flies", r.flies}, {"meets_hard_goals", r.meets_hard_goals},
                      {"hypervolume", r.hypervolume}, {"front_points", r.front.cols()},
                      {"simulations_spent", r.simulations_spent}};
  j["missed"] = nlohmann::json::array();
  for (const GoalMiss& m : r.missed)
    j["missed"].push_back({{"goal", m.goal},
                           {"normalised", std::isinf(m.normalised) ? nlohmann::json(nullptr) : nlohmann::json(m.normalised)},
                           {"text", m.text}});
  j["unscored_goals"] = r.unscored;
  for (size_t k = 0; k < names.size(); ++k)
    j["soft_goals"][names[k]] = std::isnan(r.soft[k]) ? nlohmann::json(nullptr) : nlohmann::json(r.soft[k]);
  return j;
}

nlohmann::json CompareVerdictJson(const CompareVerdict& v) {
  nlohmann::json j = {{"alpha", v.alpha}, {"seeds", v.seeds}, {"seeded_methods", v.seeded},
                      {"reference_rows", v.reference_rows},
                      {"rule", "per criterion, the seeded method with the best median wins when the Holm-corrected "
                               "two-sided Wilcoxon rank-sum test (every pair of seeded methods, one family) gives "
                               "p <= alpha against every other; a soft goal of a run missing a hard goal counts as "
                               "worse than any run meeting them all; effect size: Vargha-Delaney A"}};
  j["criteria"] = nlohmann::json::array();
  for (const CriterionVerdict& c : v.criteria) {
    nlohmann::json cj = {{"criterion", c.criterion}, {"larger_is_better", c.larger_is_better},
                         {"leader", c.leader.empty() ? nlohmann::json(nullptr) : nlohmann::json(c.leader)},
                         {"winner", c.winner.empty() ? nlohmann::json(nullptr) : nlohmann::json(c.winner)},
                         {"text", c.text}};
    for (const VerdictSample& s : c.samples) {
      nlohmann::json values = nlohmann::json::array();
      for (double x : s.values) values.push_back(std::isinf(x) ? nlohmann::json("missed") : nlohmann::json(x));
      cj["samples"][s.method] = {{"values", values},
                                 {"median", std::isinf(s.median) ? nlohmann::json("missed") : nlohmann::json(s.median)}};
    }
    cj["tests"] = nlohmann::json::array();
    for (const VerdictPair& p : c.pairs)
      cj["tests"].push_back({{"a", p.a}, {"b", p.b}, {"u", p.u}, {"p", p.p}, {"p_holm", p.p_holm}, {"effect_a", p.effect_a}});
    j["criteria"].push_back(cj);
  }
  return j;
}

CompareJudgement JudgeCompareRuns(const std::vector<MethodOutcome>& outcomes, const tuning::PidTuningProblem& problem) {
  CompareJudgement j;
  for (const MethodOutcome& o : outcomes) j.runs.push_back(CompareRunOf(o, problem));
  j.reference = MeasureHypervolumes(j.runs);
  const std::vector<std::string> names = SoftGoalNames(problem);
  j.verdict = DecideCompareVerdict(j.runs, names);
  j.json["runs"] = nlohmann::json::array();
  for (const CompareRun& r : j.runs) j.json["runs"].push_back(CompareRunJson(r, names));
  j.json["hypervolume_reference"] = {
      {"rule", "the ideal and nadir points over the pooled non-dominated points of every run that meet every hard "
               "goal; each run's front normalised by them, against 1.1 in every objective"},
      {"objectives", names},
      {"ideal", j.reference.ideal.size() ? VectorJson(j.reference.ideal) : nlohmann::json(nullptr)},
      {"nadir", j.reference.nadir.size() ? VectorJson(j.reference.nadir) : nlohmann::json(nullptr)}};
  j.json["verdict"] = CompareVerdictJson(j.verdict);
  return j;
}

void PrintCompareRuns(const std::vector<CompareRun>& runs, const std::vector<std::string>& names, std::ostream& out) {
  char line[256];
  std::snprintf(line, sizeof line, "%-8s %-6s %-11s", "method", "seed", "hard_goals");
  out << "per method and seed, on sera tune's goals:\n" << line;
  for (const std::string& n : names) {
    std::snprintf(line, sizeof line, " %-11s", n.c_str());
    out << line;
  }
  out << " hypervolume sims_spent missed (value / limit)\n";
  for (const CompareRun& r : runs) {
    std::snprintf(line, sizeof line, "%-8s %-6s %-11s", r.method.c_str(), r.seeded ? std::to_string(r.seed).c_str() : "-",
                  !r.flies ? "diverged" : r.meets_hard_goals ? "met" : "missed");
    out << line;
    for (double v : r.soft) {
      std::snprintf(line, sizeof line, " %-11s", std::isnan(v) ? "diverged" : VerdictNumber(v).c_str());
      out << line;
    }
    std::snprintf(line, sizeof line, " %-11.4g %-10lld", r.hypervolume, static_cast<long long>(r.simulations_spent));
    out << line;
    for (size_t k = 0; k < r.missed.size(); ++k) {
      out << (k ? "; " : " ") << r.missed[k].text;
      if (!std::isinf(r.missed[k].normalised)) out << " (x" << VerdictNumber(r.missed[k].normalised) << ")";
    }
    for (size_t k = 0; k < r.unscored.size(); ++k)
      out << (k || !r.missed.empty() ? "; " : " ") << r.unscored[k] << " not scored (a goal on a PID's linearised loop)";
    out << "\n";
  }
}

void PrintCompareVerdict(const CompareVerdict& v, std::ostream& out) {
  out << "verdict (" << v.seeds << " seed" << (v.seeds == 1 ? "" : "s") << " per seeded method; Holm-corrected two-sided "
      << "Wilcoxon rank-sum at " << VerdictNumber(v.alpha) << "; A = P(the first better)";
  if (!v.reference_rows.empty()) {
    out << "; reference rows, not ranked:";
    for (const std::string& m : v.reference_rows) out << " " << m;
  }
  out << "):\n";
  for (const CriterionVerdict& c : v.criteria) out << "  " << c.text << "\n";
}

}  // namespace sera::toolbox
