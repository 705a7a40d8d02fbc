#pragma once
// JSON views of solver options, summaries and histories, for the
// summary.json files of `sera optimize` and `sera tune`.

#include <filesystem>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "sera/solvers/nsga2.h"
#include "sera/solvers/solver.h"

namespace sera::toolbox {

/// [v0, v1, ...]; non-finite entries become null.
nlohmann::json VectorJson(const Eigen::VectorXd& values);

/// population_size, generations, crossover_probability, mutation_probability,
/// crossover_eta, mutation_eta, seed, num_threads, hypervolume_reference.
nlohmann::json Nsga2OptionsJson(const solvers::Nsga2Options& options);

/// The settings of an NSGA-II run that a resume must keep (all but
/// generations and threads), for a checkpoint's fingerprint.
nlohmann::json Nsga2FingerprintJson(const solvers::Nsga2Options& options);

/// One object per iteration: generation, evaluations, failed_evaluations,
/// wall_time_s, feasible, front_size, hypervolume, best_objective,
/// min_constraint_violation (NaN as null).
nlohmann::json HistoryJson(const std::vector<solvers::IterationSummary>& history);

/// solver, problem, termination, message, iterations, evaluations,
/// failed_evaluations, wall_time_s, num_solutions; with_history adds
/// "history" (HistoryJson).
nlohmann::json SummaryJson(const solvers::Summary& summary, bool with_history);

/// x, f, g, constraint_violation, feasible of one solution.
nlohmann::json SolutionJson(const solvers::Solution& solution);

/// Writes json.dump(2) plus a newline through ReplaceFileAtomically.
void WriteJsonFile(const std::filesystem::path& path, const nlohmann::json& json);

}  // namespace sera::toolbox
