#pragma once
// Every flight of a mission is a cost (issue 23, item 3): the columns of
// learning::MissionCost (learning episodes and their failures, monitoring
// flights and theirs, the deployed policy's flight after the change and
// whether it failed, and the sums) as per-run numbers, mean ± sd, CSV
// cells and JSON, for Table 2.4, Table 2.3 and the max-payload search.
//
//   std::vector<learning::MissionCost> runs = ...;        // one per run
//   double crashes = learning::Summarize(CostPerRun(runs, CostField::kDeployedFailures)).mean;
//   nlohmann::json j = CostJson(runs);                     // {"episodes": {"mean", "sd", "per_run"}, ...}

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sera/learning/self_reflection.h"

namespace sera::toolbox {

enum class CostField {
  kEpisodes,            // learning episodes
  kLearningFailures,    // failed learning episodes
  kMonitoringFlights,   // the α flight and the TC checks' flights
  kMonitoringFailures,  // those that failed
  kDeployedFailures,    // the deployed (or kept) policy's flight after the change failed
  kFlights,             // every flight: episodes + monitoring + deployed
  kFailures,            // every failure: learning + monitoring + deployed
};

// Every field in column order.
const std::vector<CostField>& CostFields();
// "episodes", "learning_failures", "monitoring_flights", "monitoring_failures",
// "deployed_failures", "flights", "failures".
std::string CostFieldName(CostField field);
double CostValue(const learning::MissionCost& cost, CostField field);

// The field over runs, in run order.
std::vector<double> CostPerRun(const std::vector<learning::MissionCost>& runs, CostField field);
// Element-wise sum (per run) of several changes; an empty `sum` starts it.
void AddCosts(std::vector<learning::MissionCost>& sum, const std::vector<learning::MissionCost>& runs);

// "<prefix>_<field>_mean", "<prefix>_<field>_sd" for every field.
std::vector<std::string> CostCsvHeader(const std::string& prefix);
// The matching cells.
std::vector<std::string> CostCsvCells(const std::vector<learning::MissionCost>& runs);
// {field: {"mean", "sd", "per_run"}} for every field.
nlohmann::json CostJson(const std::vector<learning::MissionCost>& runs);

}  // namespace sera::toolbox
