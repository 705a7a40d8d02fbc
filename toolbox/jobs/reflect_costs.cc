#include "sera/toolbox/jobs/reflect_costs.h"

#include "sera/learning/statistics.h"
#include "sera/toolbox/io/csv_table.h"

namespace sera::toolbox {

const std::vector<CostField>& CostFields() {
  static const std::vector<CostField> kAll = {CostField::kEpisodes,           CostField::kLearningFailures,
                                              CostField::kMonitoringFlights,  CostField::kMonitoringFailures,
                                              CostField::kDeployedFailures,   CostField::kFlights,
                                              CostField::kFailures};
  return kAll;
}

std::string CostFieldName(CostField field) {
  switch (field) {
    case CostField::kEpisodes:
      return "episodes";
    case CostField::kLearningFailures:
      return "learning_failures";
    case CostField::kMonitoringFlights:
      return "monitoring_flights";
    case CostField::kMonitoringFailures:
      return "monitoring_failures";
    case CostField::kDeployedFailures:
      return "deployed_failures";
    case CostField::kFlights:
      return "flights";
    case CostField::kFailures:
      return "failures";
  }
  return "?";
}

double CostValue(const learning::MissionCost& c, CostField field) {
  switch (field) {
    case CostField::kEpisodes:
      return static_cast<double>(c.episodes);
    case CostField::kLearningFailures:
      return static_cast<double>(c.learning_failures);
    case CostField::kMonitoringFlights:
      return static_cast<double>(c.monitoring_flights);
    case CostField::kMonitoringFailures:
      return static_cast<double>(c.monitoring_failures);
    case CostField::kDeployedFailures:
      return static_cast<double>(c.deployed_failures);
    case CostField::kFlights:
      return static_cast<double>(c.flights());
    case CostField::kFailures:
      return static_cast<double>(c.failures());
  }
  return 0.0;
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
