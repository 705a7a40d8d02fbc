#include "sera/toolbox/jobs/reflect_costs.h"

#include "sera/learning/statistics.h"
#include "sera/toolbox/io/csv_table.h"

namespace sera::toolbox {

namespace {

// One row per field, in column order: its name and how a cost holds it.
struct CostColumn {
  CostField field;
  const char* name;
  long long (*value)(const learning::MissionCost&);
};

const std::vector<CostColumn>& CostColumns() {
  using C = learning::MissionCost;
  static const std::vector<CostColumn> kColumns = {
      {CostField::kEpisodes, "episodes", [](const C& c) { return c.episodes; }},
      {CostField::kLearningFailures, "learning_failures", [](const C& c) { return c.learning_failures; }},
      {CostField::kMonitoringFlights, "monitoring_flights", [](const C& c) { return c.monitoring_flights; }},
      {CostField::kMonitoringFailures, "monitoring_failures", [](const C& c) { return c.monitoring_failures; }},
      {CostField::kDeployedFailures, "deployed_failures", [](const C& c) { return c.deployed_failures; }},
      {CostField::kFlights, "flights", [](const C& c) { return c.flights(); }},
      {CostField::kFailures, "failures", [](const C& c) { return c.failures(); }}};
  return kColumns;
}

const CostColumn& ColumnOf(CostField field) {
  for (const CostColumn& c : CostColumns())
    if (c.field == field) return c;
  return CostColumns().front();  // unreachable: every field has a row
}

}  // namespace

const std::vector<CostField>& CostFields() {
  static const std::vector<CostField> kAll = [] {
    std::vector<CostField> all;
    for (const CostColumn& c : CostColumns()) all.push_back(c.field);
    return all;
  }();
  return kAll;
}

std::string CostFieldName(CostField field) { return ColumnOf(field).name; }

double CostValue(const learning::MissionCost& c, CostField field) {
  return static_cast<double>(ColumnOf(field).value(c));
}

std::vector<double> CostPerRun(const std::vector<learning::MissionCost>& runs, CostField field) {
  std::vector<double> v;
  v.reserve(runs.size());
  for (const learning::MissionCost& c : runs) v.push_back(CostValue(c, field));
  return v;
}

void AddCosts(std::vector<learning::MissionCost>& sum, const std::vector<learning::MissionCost>& runs) {
  if (sum.empty()) sum.resize(runs.size());
  for (std::size_t i = 0; i < runs.size() && i < sum.size(); ++i) sum[i] += runs[i];
}

std::vector<std::string> CostCsvHeader(const std::string& prefix) {
  std::vector<std::string> h;
  for (CostField f : CostFields()) {
    h.push_back(prefix + "_" + CostFieldName(f) + "_mean");
    h.push_back(prefix + "_" + CostFieldName(f) + "_sd");
  }
  return h;
}

std::vector<std::string> CostCsvCells(const std::vector<learning::MissionCost>& runs) {
  std::vector<std::string> cells;
  for (CostField f : CostFields()) {
    const learning::MeanSd s = learning::Summarize(CostPerRun(runs, f));
    cells.push_back(FormatDouble(s.mean));
    cells.push_back(FormatDouble(s.sd));
  }
  return cells;
}

nlohmann::json CostJson(const std::vector<learning::MissionCost>& runs) {
  nlohmann::json j = nlohmann::json::object();
  for (CostField f : CostFields()) {
    const std::vector<double> v = CostPerRun(runs, f);
    const learning::MeanSd s = learning::Summarize(v);
    j[CostFieldName(f)] = {{"mean", s.mean}, {"sd", s.sd}, {"per_run", v}};
  }
  return j;
}

}  // namespace sera::toolbox
