#include "sera/toolbox/study/study_aggregate.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>

#include "sera/solvers/indicators.h"
#include "sera/toolbox/io/csv_table.h"
#include "sera/toolbox/study/study_report.h"
#include "sera/toolbox/study/study_summary.h"
#include "sera/toolbox/study/study_statistics.h"

namespace sera::toolbox {
namespace {

namespace fs = std::filesystem;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string Cell(double v) { return std::isnan(v) ? std::string() : FormatDouble(v); }

bool IsTuning(const Study& s, const StudyCase& c) { return s.methods[c.method].kind != StudyMethodKind::kMpc; }

}  // namespace

Eigen::MatrixXd NormalizeObjectives(const Eigen::MatrixXd& points, const Eigen::VectorXd& ideal,
                                    const Eigen::VectorXd& nadir) {
  Eigen::MatrixXd n = points;
  for (int i = 0; i < points.rows(); ++i) {
    const double range = nadir[i] > ideal[i] ? nadir[i] - ideal[i] : 1.0;
    n.row(i) = (points.row(i).array() - ideal[i]) / range;
  }
  return n;
}

Eigen::MatrixXd PooledFront(const std::vector<Eigen::MatrixXd>& fronts) {
  int m = 0, total = 0;
  for (const auto& f : fronts)
    if (f.cols()) {
      m = static_cast<int>(f.rows());
      total += static_cast<int>(f.cols());
    }
  Eigen::MatrixXd all(m, total);
  int k = 0;
  for (const auto& f : fronts)
    for (int c = 0; c < f.cols(); ++c)
      if (f.col(c).allFinite()) all.col(k++) = f.col(c);
  all.conservativeResize(m, k);
  if (k == 0) return all;
  // Sorted and without duplicates, so the pooled front does not depend on
  // the order in which the cases finished.
  std::vector<int> keep = solvers::NonDominatedIndices(all);
  std::vector<std::vector<double>> pts;
  for (int i : keep) pts.emplace_back(all.col(i).data(), all.col(i).data() + m);
  std::sort(pts.begin(), pts.end());
  pts.erase(std::unique(pts.begin(), pts.end()), pts.end());
  Eigen::MatrixXd p(m, pts.size());
  for (size_t i = 0; i < pts.size(); ++i)
    for (int j = 0; j < m; ++j) p(j, i) = pts[i][j];
  return p;
}

Eigen::VectorXd StudyReference::Point() const {
  const Eigen::ArrayXd range = (nadir - ideal).array();
  return ideal.array() + 1.1 * (range > 0.0).select(range, 1.0);
}

namespace {

bool UsableTuningCase(const Study& study, const std::vector<CaseIndicators>& ind, size_t i, int g) {
  return study.cases[i].group == g && IsTuning(study, study.cases[i]) && ind[i].finished && ind[i].outcome.status == "ok";
}

// The pooled front of group g (raw objectives), and the objectives its cases tune.
Eigen::MatrixXd GroupPooledFront(const Study& study, const std::vector<CaseIndicators>& ind, int g,
                                 std::vector<std::string>* objectives = nullptr) {
  std::vector<Eigen::MatrixXd> fronts;
  for (size_t i = 0; i < study.cases.size(); ++i)
    if (UsableTuningCase(study, ind, i, g)) {
      fronts.push_back(ind[i].outcome.front);
      if (objectives) *objectives = ind[i].outcome.objective_names;
    }
  return PooledFront(fronts);
}

const StudyReference* ReferenceFor(const std::vector<StudyReference>& references, const std::vector<std::string>& names) {
  for (const auto& r : references)
    if (r.objectives == names) return &r;
  return nullptr;
}

// A finished case's hypervolume on the study's reference, IGD against its
// group's pooled front, and its knee.
void ScoreCase(CaseIndicators& x, const Eigen::MatrixXd& pooled, const StudyReference* reference) {
  const Eigen::MatrixXd& f = x.outcome.front;
  if (f.cols() == 0) {
    // Nothing usable: no volume; no distance either when the group has no front.
    x.hypervolume = 0.0;
    x.igd = pooled.cols() ? std::numeric_limits<double>::infinity() : kNaN;
    return;
  }
  x.knee = f.cols() >= 2 ? Eigen::VectorXd(f.col(solvers::KneePointIndex(f))) : Eigen::VectorXd(f.col(0));
  if (!reference) return;  // an MPC point whose objectives no tuner of the study shares
  const Eigen::MatrixXd fn = NormalizeObjectives(f, reference->ideal, reference->nadir);
  // The MPC reference point that misses a hard goal covers nothing, as a
  // tuner's point that misses one is not on its front.
  x.hypervolume = x.outcome.MissesHardGoals() ? 0.0 : solvers::Hypervolume(fn, Eigen::VectorXd::Constant(f.rows(), 1.1));
  if (pooled.cols() && pooled.rows() == f.rows())
    x.igd = solvers::InvertedGenerationalDistance(fn, NormalizeObjectives(pooled, reference->ideal, reference->nadir));
}

}  // namespace

std::vector<StudyReference> StudyReferences(const Study& study, const std::vector<CaseIndicators>& ind) {
  std::vector<StudyReference> references;
  for (int g = 0; g < static_cast<int>(study.groups.size()); ++g) {
    std::vector<std::string> names;
    const Eigen::MatrixXd pooled = GroupPooledFront(study, ind, g, &names);
    if (pooled.cols() == 0) continue;
    const Eigen::VectorXd low = pooled.rowwise().minCoeff(), high = pooled.rowwise().maxCoeff();
    auto it = std::find_if(references.begin(), references.end(), [&](const StudyReference& r) { return r.objectives == names; });
    if (it == references.end()) {
      references.push_back({names, low, high});
    } else {
      it->ideal = it->ideal.cwiseMin(low);
      it->nadir = it->nadir.cwiseMax(high);
    }
  }
  return references;
}

std::vector<CaseIndicators> ComputeIndicators(const Study& study, const fs::path& out) {
  std::vector<CaseIndicators> ind(study.cases.size());
  for (size_t i = 0; i < study.cases.size(); ++i) {
    ind[i].hypervolume = ind[i].igd = kNaN;
    if (!CaseFinished(out, study.cases[i])) continue;
    ind[i].finished = true;
    ind[i].outcome = ReadCaseOutcome(out, study.cases[i]);
  }
  const std::vector<StudyReference> references = StudyReferences(study, ind);
  for (int g = 0; g < static_cast<int>(study.groups.size()); ++g) {
    const Eigen::MatrixXd pooled = GroupPooledFront(study, ind, g);
    for (size_t i = 0; i < study.cases.size(); ++i)
      if (study.cases[i].group == g && ind[i].finished && ind[i].outcome.status == "ok")
        ScoreCase(ind[i], pooled, ReferenceFor(references, ind[i].outcome.objective_names));
  }
  return ind;
}

namespace {

// The objectives of every case, in first-seen order.
std::vector<std::string> ObjectivesOfCases(const std::vector<CaseIndicators>& ind) {
  std::vector<std::string> names;
  for (const auto& x : ind)
    for (const auto& n : x.outcome.objective_names)
      if (std::find(names.begin(), names.end(), n) == names.end()) names.push_back(n);
  return names;
}

// study.csv: one row per case; counts the cases finished, failed and missing.
CsvTable CaseTable(const Study& study, const std::vector<CaseIndicators>& ind,
                   const std::vector<std::string>& objective_names, AggregateResult& result) {
  std::vector<std::string> header{"case", "group"};
  for (const auto& k : study.varied_keys) header.push_back(k);
  for (const char* h : {"method", "seed", "status", "front_size", "hypervolume", "igd"}) header.push_back(h);
  for (const auto& n : objective_names) header.push_back("knee_" + n);
  for (const char* h : {"evaluations", "diverged", "wall_time_s", "error"}) header.push_back(h);
  CsvTable table(header);
  for (size_t i = 0; i < study.cases.size(); ++i) {
    const StudyCase& c = study.cases[i];
    const CaseIndicators& x = ind[i];
    std::vector<std::string> row{c.id, study.groups[c.group].id};
    for (const auto& s : study.groups[c.group].settings) row.push_back(s.second);
    row.push_back(study.methods[c.method].label);
    row.push_back(c.seed ? std::to_string(c.seed) : "");
    row.push_back(x.finished ? x.outcome.status : "missing");
    row.push_back(x.finished ? std::to_string(x.outcome.front.cols()) : "");
    row.push_back(Cell(x.hypervolume));
    row.push_back(Cell(x.igd));
    for (const auto& n : objective_names) {
      const auto& names = x.outcome.objective_names;
      const auto it = std::find(names.begin(), names.end(), n);
      row.push_back(x.knee.size() && it != names.end() ? FormatDouble(x.knee[it - names.begin()]) : "");
    }
    row.push_back(x.finished ? std::to_string(x.outcome.evaluations) : "");
    row.push_back(x.finished ? std::to_string(x.outcome.diverged) : "");
    row.push_back(x.finished ? FormatDouble(x.outcome.wall_time_s) : "");
    row.push_back(x.outcome.error);
    table.AddRow(row);
    if (!x.finished) ++result.missing;
    else if (x.outcome.status == "ok") ++result.finished;
    else ++result.failed;
  }
  return table;
}

}  // namespace

AggregateResult AggregateStudy(const Study& study, const fs::path& out) {
  const std::vector<CaseIndicators> ind = ComputeIndicators(study, out);
  AggregateResult result;
  const std::vector<std::string> objective_names = ObjectivesOfCases(ind);
  const CsvTable table = CaseTable(study, ind, objective_names, result);
  table.Write(out / "study.csv");
  result.files.push_back("study.csv");

  // summary.csv and tests.csv: per group and method over seeds.
  StudyTables tables = SummarizeGroups(study, ind, objective_names);
  tables.summary.Write(out / "summary.csv");
  tables.tests.Write(out / "tests.csv");
  result.files.push_back("summary.csv");
  result.files.push_back("tests.csv");

  // Median attainment fronts (two objectives only) per group and method.
  fs::create_directories(out / "attainment");
  for (const auto& [name, surface] : tables.attainment) {
    CsvTable a({"f1", "f2"});
    for (int k = 0; k < surface.cols(); ++k) a.AddRow(std::vector<double>{surface(0, k), surface(1, k)});
    a.Write(out / "attainment" / (name + ".csv"));
    result.files.push_back("attainment/" + name + ".csv");
  }
  WriteStudyPlots(study, ind, tables, out, result);
  WriteStudyReport(study, ind, tables, out, result);
  return result;
}

}  // namespace sera::toolbox
