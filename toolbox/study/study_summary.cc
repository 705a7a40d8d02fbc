#include "sera/toolbox/study/study_summary.h"

#include <cmath>

#include "sera/toolbox/study/study_aggregate.h"
#include "sera/toolbox/study/study_file.h"

namespace sera::toolbox {
namespace {

// The finished, ok values of one indicator for (group, method), case order.
std::vector<double> Values(const Study& study, const std::vector<CaseIndicators>& ind, int g, int m,
                           const std::string& indicator) {
  std::vector<double> v;
  for (size_t i = 0; i < study.cases.size(); ++i) {
    const StudyCase& c = study.cases[i];
    const CaseIndicators& x = ind[i];
    if (c.group != g || c.method != m || !x.finished || x.outcome.status != "ok") continue;
    double value = NAN;
    if (indicator == "hypervolume") value = x.hypervolume;
    else if (indicator == "igd") value = x.igd;
    else if (indicator == "evaluations") value = static_cast<double>(x.outcome.evaluations);
    else if (indicator.rfind("knee_", 0) == 0 && x.knee.size()) {
      const auto& names = x.outcome.objective_names;
      for (size_t k = 0; k < names.size(); ++k)
        if ("knee_" + names[k] == indicator) value = x.knee[k];
    }
    if (!std::isnan(value)) v.push_back(value);
  }
  return v;
}

}  // namespace

StudyTables SummarizeGroups(const Study& study, const std::vector<CaseIndicators>& ind,
                            const std::vector<std::string>& objective_names) {
  StudyTables t;
  std::vector<std::string> indicators{"hypervolume", "igd"};
  for (const auto& n : objective_names) indicators.push_back("knee_" + n);
  indicators.push_back("evaluations");
  const int num_methods = static_cast<int>(study.methods.size());
  for (int g = 0; g < static_cast<int>(study.groups.size()); ++g) {
    for (int m = 0; m < num_methods; ++m)
      for (const auto& indicator : indicators) {
        const std::vector<double> v = Values(study, ind, g, m, indicator);
        MethodStats s{g, m, indicator, {}};
        if (!v.empty()) s.summary = SummarizeSample(v);
        t.stats.push_back(s);
        if (v.empty()) continue;
        const SampleSummary& q = s.summary;
        t.summary.AddRow({study.groups[g].id, study.methods[m].label, indicator, std::to_string(q.n),
                          FormatDouble(q.mean), FormatDouble(q.sd), FormatDouble(q.median), FormatDouble(q.q1),
                          FormatDouble(q.q3), FormatDouble(q.iqr())});
      }
    // Pairwise tests between seeded methods with >= 2 runs each.
    for (const std::string indicator : {"hypervolume", "igd"}) {
      std::vector<PairTest> family;
      for (int a = 0; a < num_methods; ++a)
        for (int b = a + 1; b < num_methods; ++b) {
          if (!study.methods[a].Seeded() || !study.methods[b].Seeded()) continue;
          const auto va = Values(study, ind, g, a, indicator), vb = Values(study, ind, g, b, indicator);
          if (va.size() < 2 || vb.size() < 2) continue;
          family.push_back({g, a, b, indicator, WilcoxonRankSum(va, vb), 1.0, ""});
        }
      std::vector<double> p;
      for (const auto& f : family) p.push_back(f.test.p_value);
      const std::vector<double> adjusted = HolmAdjust(p);
      for (size_t k = 0; k < family.size(); ++k) {
        PairTest& f = family[k];
        f.p_holm = adjusted[k];
        const auto va = Values(study, ind, g, f.method_a, indicator), vb = Values(study, ind, g, f.method_b, indicator);
        const double ma = SummarizeSample(va).median, mb = SummarizeSample(vb).median;
        const bool a_better = indicator == "hypervolume" ? ma > mb : ma < mb;
        f.verdict = f.p_holm <= 0.05 ? study.methods[a_better ? f.method_a : f.method_b].label : "no difference";
        t.tests.AddRow({study.groups[g].id, indicator, study.methods[f.method_a].label, study.methods[f.method_b].label,
                        std::to_string(va.size()), std::to_string(vb.size()), FormatDouble(f.test.u),
                        FormatDouble(f.test.p_value), f.test.exact ? "exact" : "normal", FormatDouble(f.p_holm),
                        f.verdict});
        t.pairs.push_back(f);
      }
    }
    // Median attainment fronts of two-objective tuning methods; the pooled front.
    std::vector<Eigen::MatrixXd> all;
    for (int m = 0; m < num_methods; ++m) {
      if (study.methods[m].kind == StudyMethodKind::kMpc) continue;
      std::vector<Eigen::MatrixXd> fronts;
      for (size_t i = 0; i < study.cases.size(); ++i) {
        const StudyCase& c = study.cases[i];
        if (c.group != g || c.method != m || !ind[i].finished || ind[i].outcome.status != "ok") continue;
        fronts.push_back(ind[i].outcome.front);
        all.push_back(ind[i].outcome.front);
      }
      if (fronts.empty() || fronts[0].rows() != 2) continue;
      t.attainment.push_back({study.groups[g].id + "__" + study.methods[m].label,
                              AttainmentSurface(fronts, (static_cast<int>(fronts.size()) + 1) / 2)});
      t.attainment_group.push_back(g);
      t.attainment_method.push_back(m);
    }
    t.pooled.push_back(PooledFront(all));
  }
  return t;
}

}  // namespace sera::toolbox
