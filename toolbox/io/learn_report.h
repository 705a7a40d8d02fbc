#pragma once
// Tables, JSON and CSV of the ch. 4 recovery experiments (`sera learn reset`,
// `reset-sweep`, the reset-tables example).

#include <filesystem>
#include <ostream>
#include <span>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sera/learning/reset_experiment.h"
#include "sera/toolbox/io/gnuplot.h"

namespace sera::toolbox {

// The results of one method: its runs and their summary.
struct MethodResult {
  learning::ResetMethod method;
  std::vector<learning::RunCounts> runs;
  learning::ResetMethodSummary summary;
};

// The settings as JSON (learning parameters, N, limits, convergence window,
// q_min, runs, seed).
nlohmann::json SettingsJson(const learning::ResetExperimentSettings& settings, int runs,
                            std::uint64_t seed);

// mean, sd, min, max, n.
nlohmann::json MeanSdJson(const learning::MeanSd& s);

// One method's statistics, greedy_path_length, shortest_path_length and
// settings, the layout of results.json's "methods" entries.
nlohmann::json MethodJson(const MethodResult& result,
                          const learning::ResetExperimentSettings& settings, int runs,
                          std::uint64_t seed);

// `value` in fixed notation with `digits` decimals ("0.250").
std::string FormatFixed(double value, int digits);

// `text` followed by spaces up to `width` columns (UTF-8 aware), at least one.
std::string PadRight(const std::string& text, int width);

// A fixed-width table: method, resets, failures, episodes, total steps (each
// mean ± sd), greedy path / shortest, converged runs.
void PrintSummaryTable(std::span<const MethodResult> results, std::ostream& out);

// runs.csv: one row per run and method.
void WriteRunsCsv(std::span<const MethodResult> results, std::uint64_t seed,
                  const std::filesystem::path& path);

}  // namespace sera::toolbox
