#include "sera/toolbox/io/solver_json.h"

#include <cmath>

#include "sera/toolbox/io/atomic_file.h"

namespace sera::toolbox {
namespace {

nlohmann::json Number(double value) {
  return std::isfinite(value) ? nlohmann::json(value) : nlohmann::json(nullptr);
}

}  // namespace

nlohmann::json VectorJson(const Eigen::VectorXd& values) {
  nlohmann::json array = nlohmann::json::array();
  for (Eigen::Index i = 0; i < values.size(); ++i) array.push_back(Number(values[i]));
  return array;
}

nlohmann::json Nsga2OptionsJson(const solvers::Nsga2Options& options) {
  return {
      {"population_size", options.population_size},
      {"generations", options.generations},
      {"crossover_probability", options.crossover_probability},
      {"mutation_probability", options.mutation_probability},
      {"crossover_eta", options.crossover_eta},
      {"mutation_eta", options.mutation_eta},
      {"seed", options.seed},
      {"num_threads", options.num_threads},
      {"hypervolume_reference", VectorJson(options.hypervolume_reference)},
  };
}

nlohmann::json Nsga2FingerprintJson(const solvers::Nsga2Options& options) {
  nlohmann::json json = Nsga2OptionsJson(options);
  // A resumed run may go on for more generations, on any number of threads.
  json.erase("generations");
  json.erase("num_threads");
  return json;
}

nlohmann::json HistoryJson(const std::vector<solvers::IterationSummary>& history) {
  nlohmann::json array = nlohmann::json::array();
  for (const solvers::IterationSummary& h : history) {
    array.push_back({
        {"generation", h.iteration},
        {"evaluations", h.evaluations},
        {"failed_evaluations", h.failed_evaluations},
        {"wall_time_s", h.wall_time_s},
        {"feasible", h.feasible_count},
        {"front_size", h.front_size},
        {"hypervolume", Number(h.hypervolume)},
        {"best_objective", Number(h.best_objective)},
        {"min_constraint_violation", Number(h.min_constraint_violation)},
    });
  }
  return array;
}

nlohmann::json SummaryJson(const solvers::Summary& summary, bool with_history) {
  nlohmann::json json = {
      {"solver", summary.solver_name},
      {"problem", summary.problem_name},
      {"termination", solvers::TerminationTypeName(summary.termination)},
      {"message", summary.message},
      {"iterations", summary.iterations},
      {"evaluations", summary.evaluations},
      {"failed_evaluations", summary.failed_evaluations},
      {"wall_time_s", summary.wall_time_s},
      {"num_solutions", summary.solutions.size()},
  };
  if (with_history) json["history"] = HistoryJson(summary.history);
  return json;
}

nlohmann::json SolutionJson(const solvers::Solution& solution) {
  return {
      {"x", VectorJson(solution.x)},
      {"f", VectorJson(solution.f)},
      {"g", VectorJson(solution.g)},
      {"constraint_violation", Number(solution.constraint_violation)},
      {"feasible", solution.feasible()},
  };
}

void WriteJsonFile(const std::filesystem::path& path, const nlohmann::json& json) {
  ReplaceFileAtomically(path, json.dump(2) + "\n");
}

}  // namespace sera::toolbox
