#include "sera/toolbox/study/study_report.h"

#include <algorithm>
#include <array>
#include <cstdlib>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>
#include <stdexcept>

#include "sera/toolbox/io/atomic_file.h"
#include "sera/toolbox/io/csv_table.h"
#include "sera/toolbox/io/gnuplot.h"
#include "sera/toolbox/study/study_file.h"
#include "sera/toolbox/study/study_pick.h"

namespace sera::toolbox {
namespace {

namespace fs = std::filesystem;

std::string Num(double v, int digits = 4) {
  if (std::isnan(v)) return "-";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

// The objectives' names as the cases report them (first finished case), two
// placeholders when none has finished.
std::vector<std::string> ObjectiveNamesOf(const std::vector<CaseIndicators>& ind) {
  for (const auto& x : ind)
    if (x.finished && x.outcome.objective_names.size() >= 2) return x.outcome.objective_names;
  return {"objective 1", "objective 2"};
}

// Finished, ok cases of (group, method) whose front kept no point.
int EmptyFronts(const Study& study, const std::vector<CaseIndicators>& ind, size_t g, size_t m) {
  int n = 0;
  for (size_t i = 0; i < study.cases.size(); ++i) {
    const StudyCase& c = study.cases[i];
    if (c.group == static_cast<int>(g) && c.method == static_cast<int>(m) && ind[i].finished &&
        ind[i].outcome.status == "ok" && ind[i].outcome.front.cols() == 0)
      ++n;
  }
  return n;
}

const MethodStats* FindStats(const StudyTables& t, int g, int m, const std::string& indicator) {
  for (const auto& s : t.stats)
    if (s.group == g && s.method == m && s.indicator == indicator && s.summary.n > 0) return &s;
  return nullptr;
}

// The first varied key whose every value is a number (link length, payload).
int NumericKey(const Study& study) {
  for (size_t k = 0; k < study.varied_keys.size(); ++k) {
    bool numeric = true;
    for (const auto& g : study.groups) {
      const std::string& v = g.settings[k].second;
      char* end = nullptr;
      std::strtod(v.c_str(), &end);
      if (v.empty() || *end != '\0') numeric = false;
    }
    if (numeric && study.groups.size() > 1) return static_cast<int>(k);
  }
  return -1;
}

bool Plot(const std::string& script, const fs::path& png, AggregateResult& result) {
  std::string why;
  if (RunGnuplot(script, png, &why)) {
    result.files.push_back(png.filename().string());
    return true;
  }
  result.notes.push_back(png.filename().string() + " skipped: " + why);
  return false;
}

std::string Header(const fs::path& png, int width, int height) {
  return "set terminal pngcairo size " + std::to_string(width) + "," + std::to_string(height) +
         " noenhanced\nset output " + GnuplotPath(png) + "\nset grid\n";
}

void HypervolumeBoxes(const Study& study, const StudyTables& t, const fs::path& out, AggregateResult& result) {
  const int nm = static_cast<int>(study.methods.size());
  std::ostringstream data, script;
  std::vector<std::pair<int, int>> blocks;  // method, block index
  int block = 0;
  for (int m = 0; m < nm; ++m) {
    bool any = false;
    for (int g = 0; g < static_cast<int>(study.groups.size()); ++g) {
      const MethodStats* s = FindStats(t, g, m, "hypervolume");
      if (!s) continue;
      const double x = g + 1 + 0.8 * ((m + 0.5) / nm - 0.5);
      const SampleSummary& q = s->summary;
      data << FormatDouble(x) << " " << FormatDouble(q.q1) << " " << FormatDouble(q.min) << " " << FormatDouble(q.max)
           << " " << FormatDouble(q.q3) << " " << FormatDouble(q.median) << "\n";
      any = true;
    }
    if (!any) continue;
    data << "\n\n";
    blocks.push_back({m, block++});
  }
  if (blocks.empty()) return;
  const fs::path dat = out / "hypervolume_boxes.dat";
  ReplaceFileAtomically(dat, data.str());
  const fs::path png = out / "hypervolume.png";
  script << Header(png, 1000, 600) << "set title "
         << GnuplotString("hypervolume per group, every group on the study's one reference (point 1.1 in normalised objectives)\n"
                          "boxes: quartiles, whiskers: min-max, bar: median")
         << "\nset ylabel 'hypervolume'\nset boxwidth "
         << FormatDouble(0.7 / nm) << "\nset xrange [0.4:" << study.groups.size() + 0.6 << "]\nset xtics rotate by -20 (";
  for (size_t g = 0; g < study.groups.size(); ++g)
    script << (g ? ", " : "") << GnuplotString(study.groups[g].id) << " " << g + 1;
  script << ")\nset key outside bottom\nplot ";
  for (size_t b = 0; b < blocks.size(); ++b)
    script << (b ? ", " : "") << GnuplotPath(dat) << " index " << blocks[b].second
           << " using 1:2:3:4:5 with candlesticks whiskerbars lw 2 lc " << b + 1 << " title "
           << GnuplotString(study.methods[blocks[b].first].label) << ", " << GnuplotPath(dat) << " index "
           << blocks[b].second << " using 1:6:6:6:6 with candlesticks lw 3 lc " << b + 1 << " notitle";
  script << "\n";
  Plot(script.str(), png, result);
}

void Fronts(const Study& study, const std::vector<CaseIndicators>& ind, const StudyTables& t, const fs::path& out,
            AggregateResult& result) {
  std::ostringstream data, script;
  int block = 0;
  struct Series {
    int block;
    std::string title, style;
  };
  std::vector<std::vector<Series>> panels(study.groups.size());
  // A block of points, drawn with style (and again with marks, untitled).
  auto add_block = [&](int g, const Eigen::MatrixXd& f, const std::string& title, const std::string& style,
                       const std::string& marks = "") {
    if (f.cols() == 0 || f.rows() != 2) return;
    for (int k = 0; k < f.cols(); ++k) data << FormatDouble(f(0, k)) << " " << FormatDouble(f(1, k)) << "\n";
    data << "\n\n";
    panels[g].push_back({block, title, style});
    if (!marks.empty()) panels[g].push_back({block, "", marks});
    ++block;
  };
  for (size_t g = 0; g < study.groups.size(); ++g) {
    add_block(static_cast<int>(g), t.pooled[g], "pooled front", "points pt 6 ps 1.2 lc rgb 'gray50'");
    for (size_t a = 0; a < t.attainment.size(); ++a)
      if (t.attainment_group[a] == static_cast<int>(g))
        add_block(static_cast<int>(g), t.attainment[a].second,
                  study.methods[t.attainment_method[a]].label + " median attainment",
                  "steps lw 2 lc " + std::to_string(t.attainment_method[a] + 1),
                  "points pt 7 lc " + std::to_string(t.attainment_method[a] + 1));
    for (size_t i = 0; i < study.cases.size(); ++i) {
      const StudyCase& c = study.cases[i];
      if (c.group == static_cast<int>(g) && study.methods[c.method].kind == StudyMethodKind::kMpc && ind[i].finished &&
          ind[i].outcome.status == "ok") {
        // Filled when the MPC meets every hard goal, hollow when it misses one.
        const bool misses = ind[i].outcome.MissesHardGoals();
        add_block(static_cast<int>(g), ind[i].outcome.front,
                  study.methods[c.method].label + (misses ? " (misses hard goals)" : ""),
                  misses ? "points pt 8 ps 2 lc rgb 'black'" : "points pt 9 ps 2 lc rgb 'black'");
      }
    }
  }
  if (block == 0) return;
  const fs::path dat = out / "fronts.dat";
  ReplaceFileAtomically(dat, data.str());
  const int n = static_cast<int>(study.groups.size());
  const int cols = std::min(n, 3), rows = (n + cols - 1) / cols;
  const fs::path png = out / "fronts.png";
  const std::vector<std::string> names = ObjectiveNamesOf(ind);
  script << Header(png, 480 * cols, 400 * rows) << "set logscale xy\nset xlabel " << GnuplotString(names[0])
         << "\nset ylabel " << GnuplotString(names[1]) << "\nset key top right font ',8'\n"
         << "set multiplot layout " << rows << "," << cols << "\n";
  for (int g = 0; g < n; ++g) {
    script << "set title " << GnuplotString(study.groups[g].id) << "\n";
    if (panels[g].empty()) {
      script << "set label 1 'no front' at graph 0.4, 0.5\nplot [1:10] [1:10] NaN notitle\nunset label 1\n";
      continue;
    }
    script << "plot ";
    for (size_t s = 0; s < panels[g].size(); ++s)
      script << (s ? ", " : "") << GnuplotPath(dat) << " index " << panels[g][s].block << " using 1:2 with "
             << panels[g][s].style
             << (panels[g][s].title.empty() ? std::string(" notitle") : " title " + GnuplotString(panels[g][s].title));
    script << "\n";
  }
  script << "unset multiplot\n";
  Plot(script.str(), png, result);
}

void IndicatorAgainstKey(const Study& study, const std::vector<CaseIndicators>& ind, const StudyTables& t,
                         const fs::path& out, AggregateResult& result) {
  const int key = NumericKey(study);
  if (key < 0) return;
  if (StudyReferences(study, ind).size() > 1) {  // hypervolumes on different references: no trend to read
    result.notes.push_back("hypervolume_vs_" + IdSafe(study.varied_keys[key]) +
                           ".png skipped: the groups tune different objectives, so their hypervolumes share no reference");
    return;
  }
  // One series per method and setting of the other varied keys.
  std::map<std::pair<int, std::string>, std::vector<std::array<double, 4>>> series;
  for (size_t g = 0; g < study.groups.size(); ++g) {
    std::string others;
    for (size_t k = 0; k < study.varied_keys.size(); ++k)
      if (static_cast<int>(k) != key)
        others += (others.empty() ? "" : " ") + study.varied_keys[k] + "=" + study.groups[g].settings[k].second;
    const double x = std::strtod(study.groups[g].settings[key].second.c_str(), nullptr);
    for (size_t m = 0; m < study.methods.size(); ++m)
      if (const MethodStats* s = FindStats(t, static_cast<int>(g), static_cast<int>(m), "hypervolume"))
        series[{static_cast<int>(m), others}].push_back({x, s->summary.median, s->summary.q1, s->summary.q3});
  }
  if (series.empty()) return;
  std::ostringstream data, script;
  const std::string name = "hypervolume_vs_" + IdSafe(study.varied_keys[key]);
  const fs::path dat = out / (name + ".dat");
  const fs::path png = out / (name + ".png");
  script << Header(png, 900, 600) << "set title " << GnuplotString("median hypervolume (bars: quartiles) against " + study.varied_keys[key] +
                                                        "\nevery group on the study's one reference")
         << "\nset xlabel " << GnuplotString(study.varied_keys[key]) << "\nset ylabel 'hypervolume'\nset key outside bottom\nplot ";
  int b = 0;
  for (auto& [k, pts] : series) {
    std::sort(pts.begin(), pts.end());
    for (const auto& p : pts) data << FormatDouble(p[0]) << " " << FormatDouble(p[1]) << " " << FormatDouble(p[2]) << " " << FormatDouble(p[3]) << "\n";
    data << "\n\n";
    script << (b ? ", " : "") << GnuplotPath(dat) << " index " << b << " using 1:2:3:4 with yerrorlines lw 2 pt 7 title "
           << GnuplotString(study.methods[k.first].label + (k.second.empty() ? "" : ", " + k.second));
    ++b;
  }
  script << "\n";
  ReplaceFileAtomically(dat, data.str());
  Plot(script.str(), png, result);
}

}  // namespace

void WriteStudyPlots(const Study& study, const std::vector<CaseIndicators>& ind, const StudyTables& t, const fs::path& out,
                     AggregateResult& result) {
  HypervolumeBoxes(study, t, out, result);
  Fronts(study, ind, t, out, result);
  IndicatorAgainstKey(study, ind, t, out, result);
}

namespace {

void OverviewSection(const Study& study, const AggregateResult& result, std::ostringstream& r) {
  r << "# Study `" << study.name << "`\n\n"
    << "Generated by `sera study " << study.source << "` from the case folders under `cases/`. "
    << study.groups.size() << " group(s) x " << study.methods.size() << " method(s), seeds";
  for (auto s : study.seeds) r << " " << s;
  r << ": " << study.cases.size() << " cases, " << result.finished << " finished, " << result.failed << " failed, "
    << result.missing << " not run yet.\n\n";
  if (!study.varied_keys.empty()) {
    r << "Varied settings:";
    for (const auto& k : study.varied_keys) r << " `" << k << "`";
    r << ".\n\n";
  }
  r << "## Methods\n\n| method | kind | settings | budget per case (simulations) |\n|---|---|---|---|\n";
  for (size_t m = 0; m < study.methods.size(); ++m) {
    nlohmann::json j = study.methods[m].Json();
    j.erase("label");
    j.erase("kind");
    r << "| " << study.methods[m].label << " | " << ToString(study.methods[m].kind) << " | `" << j.dump() << "` | "
      << (m < study.method_budgets.size() ? std::to_string(study.method_budgets[m]) : "") << " |\n";
  }
  r << "\nThe ε-sweeps (NLopt, Ipopt) get the NSGA-II method's simulations unless a budget is given. A sweep may "
       "spend less: it stops where its two anchors leave no range of ε to sweep (the case's result.json says so), "
       "and the tables below give what each case spent. A seeded sweep "
       "starts from manual set 4 with every gain scaled by exp(start_spread u), u uniform in [-1, 1). MPC is a "
       "reference row: one controller, not a front, so it is neither pooled nor tested. Every case's `front.csv` "
       "holds each front point's gains (named as in `pareto.csv`) beside its objectives: `sera simulate --run "
       "cases/<id> --row K` (or `--row knee`) flies one.\n\n";
}

void PickSection(const Study& study, const std::vector<GroupPick>& picks, std::ostringstream& r) {
  r << "## Which method to pick\n\nThe rule, per group: (1) a tuner that meets every hard goal in most of its runs "
       "(its front kept a point); (2) among those, the highest median hypervolume; (3) a lead significant at 0.05 by "
       "the Holm-corrected Wilcoxon rank-sum test below, against every other tuner that passes (1). Where (1) leaves "
       "one tuner it is the pick; where (3) fails, the study cannot tell at this number of seeds. The MPC is a "
       "reference row, not picked.\n\n| group | pick | why |\n|---|---|---|\n";
  for (const GroupPick& p : picks) {
    std::string pick = "none";
    if (p.verdict == PickVerdict::kPick) pick = "**" + study.methods[p.method].label + "**";
    if (p.verdict == PickVerdict::kCannotTell) pick = "cannot tell";
    r << "| " << study.groups[p.group].id << " | " << pick << " | " << p.reason << " |\n";
  }
  r << "\n";
}

void ReferenceText(const std::vector<StudyReference>& references, std::ostringstream& r) {
  r << "## Indicators\n\nObjectives are normalised on one reference for the whole study: the ideal and nadir points "
       "over every group's pooled front (a group's pooled front is the non-dominated union of its tuning cases' "
       "fronts), so hypervolumes compare across groups as well as within one";
  if (references.size() > 1) r << " (the groups tune different objectives: one reference per set of objectives, and "
                                  "hypervolumes compare only between groups of one set)";
  r << ". Hypervolume is measured against the reference point 1.1 in every normalised objective (larger is better; "
       "at most 1.21 for two objectives, reached only by a front holding the study's ideal point), IGD against the "
       "case's own group's pooled front in the same normalised units (smaller is better). The knee is the front point "
       "farthest from the line through its extremes (Das 1999). A front keeps only the points that fly and meet every "
       "hard goal; a case left with none (`empty`) scores hypervolume 0 and IGD inf, so a median of inf means most of "
       "its seeds found no usable gains.\n\n";
  if (references.empty()) {
    r << "No tuning case kept a point: there is no reference, and every tuning case scores hypervolume 0.\n\n";
    return;
  }
  r << "| objective | ideal | nadir | reference point |\n|---|---|---|---|\n";
  for (const auto& ref : references) {
    const Eigen::VectorXd point = ref.Point();
    for (size_t i = 0; i < ref.objectives.size(); ++i)
      r << "| " << ref.objectives[i] << " | " << Num(ref.ideal[i]) << " | " << Num(ref.nadir[i]) << " | "
        << Num(point[i]) << " |\n";
  }
  r << "\n";
}

void IndicatorTable(const Study& study, const std::vector<CaseIndicators>& ind, const StudyTables& t,
                    std::ostringstream& r) {
  const std::vector<std::string> names = ObjectiveNamesOf(ind);
  r << "| group | method | n | empty | hypervolume median [IQR] | mean ± sd | IGD median [IQR] | knee " << names[0]
    << " (median) | knee " << names[1] << " (median) | simulations |\n"
    << "|---|---|---|---|---|---|---|---|---|---|\n";
  for (size_t g = 0; g < study.groups.size(); ++g)
    for (size_t m = 0; m < study.methods.size(); ++m) {
      const MethodStats* hv = FindStats(t, g, m, "hypervolume");
      if (!hv) continue;
      const MethodStats* igd = FindStats(t, g, m, "igd");
      const MethodStats* k1 = FindStats(t, g, m, "knee_" + names[0]);
      const MethodStats* k2 = FindStats(t, g, m, "knee_" + names[1]);
      const MethodStats* ev = FindStats(t, g, m, "evaluations");
      r << "| " << study.groups[g].id << " | " << study.methods[m].label << " | " << hv->summary.n << " | "
        << EmptyFronts(study, ind, g, m) << " | " << Num(hv->summary.median) << " [" << Num(hv->summary.iqr()) << "] | "
        << Num(hv->summary.mean) << " ± " << Num(hv->summary.sd) << " | "
        << (igd ? Num(igd->summary.median) + " [" + Num(igd->summary.iqr()) + "]" : "-") << " | "
        << (k1 ? Num(k1->summary.median) : "-") << " | " << (k2 ? Num(k2->summary.median) : "-") << " | "
        << (ev ? Num(ev->summary.median, 8) : "-") << " |\n";
    }
}

// The smallest two-sided p an exact test of the study's sample sizes can
// give: 2 / C(n_a + n_b, n_a), over its pairs.
double SmallestExactP(const StudyTables& t) {
  double smallest_p = 1.0;
  for (const auto& p : t.pairs) {
    const MethodStats* a = FindStats(t, p.group, p.method_a, p.indicator);
    const MethodStats* b = FindStats(t, p.group, p.method_b, p.indicator);
    if (!a || !b) continue;
    double c = 1.0;
    for (int k = 1; k <= a->summary.n; ++k) c = c * (b->summary.n + k) / k;
    smallest_p = std::min(smallest_p, 2.0 / c);
  }
  return smallest_p;
}

void TestsSection(const Study& study, const StudyTables& t, std::ostringstream& r) {
  r << "\n## Wilcoxon rank-sum tests with Holm's correction\n\n";
  if (t.pairs.empty()) {
    r << "No pair of seeded methods with at least two finished runs each in a group: nothing to test.\n";
    return;
  }
  const double smallest_p = SmallestExactP(t);
  r << "Two-sided, between the seeded methods of each group; Holm's step-down correction over the pairs of a group "
       "and indicator. With these numbers of runs the smallest p an exact test can give is "
    << Num(smallest_p)
    << (smallest_p > 0.05 ? ", so no difference can be significant at 0.05: more seeds are needed for a verdict" : "")
    << ".\n\n"
    << "| group | indicator | A | B | U | p | p (Holm) | better at 0.05 |\n|---|---|---|---|---|---|---|---|\n";
  for (const auto& p : t.pairs)
    r << "| " << study.groups[p.group].id << " | " << p.indicator << " | " << study.methods[p.method_a].label << " | "
      << study.methods[p.method_b].label << " | " << Num(p.test.u) << " | " << Num(p.test.p_value)
      << (p.test.exact ? "" : " (normal)") << " | " << Num(p.p_holm) << " | " << p.verdict << " |\n";
}

void MpcSection(const Study& study, const std::vector<CaseIndicators>& ind, std::ostringstream& r) {
  const std::vector<std::string> names = ObjectiveNamesOf(ind);
  bool header = false;
  for (size_t i = 0; i < study.cases.size(); ++i) {
    const StudyCase& c = study.cases[i];
    if (study.methods[c.method].kind != StudyMethodKind::kMpc || !ind[i].finished) continue;
    if (!header) {
      r << "\n## MPC reference\n\nThe MPC's one point is scored on the study's reference: a hypervolume above 1.21 is "
           "possible only where it beats the study's ideal point (the best tuned value over every group) in at least one "
           "objective, 0 means it lies outside the reference box or misses a hard goal (summed violation > 0), as a "
           "tuner's point that misses one is not on its front.\n\n| group | "
        << names[0] << " | " << names[1]
        << " | hypervolume of its point | hard-goal violation | status |\n|---|---|---|---|---|---|\n";
      header = true;
    }
    const auto& f = ind[i].outcome.front;
    r << "| " << study.groups[c.group].id << " | " << (f.cols() ? Num(f(0, 0)) : "-") << " | "
      << (f.cols() && f.rows() > 1 ? Num(f(1, 0)) : "-") << " | " << Num(ind[i].hypervolume) << " | "
      << (ind[i].outcome.HardGoalViolation() ? Num(*ind[i].outcome.HardGoalViolation()) : "-") << " | "
      << ind[i].outcome.status << " |\n";
  }
}

void PlotsAndCases(const Study& study, const std::vector<CaseIndicators>& ind, const AggregateResult& result,
                   std::ostringstream& r) {
  r << "\n## Plots\n\n";
  for (const auto& f : result.files)
    if (f.size() > 4 && f.substr(f.size() - 4) == ".png") r << "![" << f << "](" << f << ")\n\n";
  for (const auto& n : result.notes) r << "- " << n << "\n";
  double total_wall = 0;
  std::string failed;
  for (size_t i = 0; i < study.cases.size(); ++i) {
    if (!ind[i].finished) continue;
    total_wall += ind[i].outcome.wall_time_s;
    if (ind[i].outcome.status != "ok") failed += "- `" + study.cases[i].id + "`: " + ind[i].outcome.error + "\n";
  }
  r << "\n## Cases\n\nEvery case's row is in `study.csv`; `summary.csv` holds mean, sd, median, quartiles and IQR of "
       "each indicator; `tests.csv` the tests; `attainment/` the median attainment fronts. Sum of the cases' wall times: "
    << Num(total_wall, 4) << " s.\n";
  if (!failed.empty()) r << "\nFailed cases:\n\n" << failed;
}

}  // namespace

void WriteStudyReport(const Study& study, const std::vector<CaseIndicators>& ind, const StudyTables& t, const fs::path& out,
                      AggregateResult& result) {
  std::ostringstream r;
  OverviewSection(study, result, r);
  PickSection(study, PickMethods(study, ind, t), r);
  ReferenceText(StudyReferences(study, ind), r);
  IndicatorTable(study, ind, t, r);
  TestsSection(study, t, r);
  MpcSection(study, ind, r);
  PlotsAndCases(study, ind, result, r);
  ReplaceFileAtomically(out / "report.md", r.str());
  result.files.push_back("report.md");
}

}  // namespace sera::toolbox
