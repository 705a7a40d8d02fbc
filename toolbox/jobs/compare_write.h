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

/// compare.csv and compare.json (with `fronts` when not null) in `dir`;
/// the keys of `more` (the runs per seed, their common reference, the
/// verdict) are added to compare.json as they are.
void WriteCompareTables(const CompareContext& c, const std::vector<MethodOutcome>& outcomes,
                        const nlohmann::json* fronts, const nlohmann::json& more, const std::filesystem::path& dir);

/// A fresh NSGA-II run's final front (MethodOutcome::final_front) as
/// `sera tune`'s pareto.csv holds it: the gains, the soft goals' values
/// (empty for a diverged row) and constraint_violation, row for row, the
/// same cells; nothing when the outcome has none.
void WriteNsga2Front(const MethodOutcome& nsga2, const tuning::PidTuningProblem& problem,
                     const std::filesystem::path& file);

/// links.png, trajectory.png and bars.png; false with the reason in `why`
/// when gnuplot is missing or fails. bars.png has a panel of each method's
/// worst hard goal (its value over its limit; above 1, labelled with the
/// goal it misses) and one per soft goal of `problem`.
bool WriteComparePlots(const std::filesystem::path& dir, const std::vector<MethodOutcome>& outcomes, int links,
                       const tuning::PidTuningProblem& problem, std::string* why);

}  // namespace sera::toolbox
