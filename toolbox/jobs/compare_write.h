#pragma once
// The writing half of `sera compare`: compare.csv, compare.json and the
// plots (links.png, trajectory.png, bars.png) of the methods' outcomes, and
// the checks of its inputs (the method list, a --front folder).

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sera/toolbox/jobs/compare_methods.h"

namespace sera::toolbox {

/// The comma-separated --methods list, each checked and listed once;
/// throws std::invalid_argument naming --methods.
std::vector<std::string> CompareMethodList(const std::string& list);

/// A front tuned for another plant or scenario says nothing about this one:
/// throws std::invalid_argument naming --front and the section that differs.
void CheckFrontMatches(const SimulationConfig& config, const std::string& dir);

/// compare.csv and compare.json (with `fronts` when not null) in `dir`.
void WriteCompareTables(const CompareContext& c, const std::vector<MethodOutcome>& outcomes,
                        const nlohmann::json* fronts, const std::filesystem::path& dir);

/// links.png, trajectory.png and bars.png; false with the reason in `why`
/// when gnuplot is missing or fails.
bool WriteComparePlots(const std::filesystem::path& dir, const std::vector<MethodOutcome>& outcomes, int links,
                       std::string* why);

}  // namespace sera::toolbox
