#include "sera/toolbox/jobs/optimize_benchmark.h"

#include <stdexcept>

#include <nlohmann/json.hpp>

#include "sera/solvers/indicators.h"
#include "sera/toolbox/io/csv_table.h"
#include "sera/toolbox/io/solver_json.h"
#include "sera/solvers/thread_count.h"

namespace sera::toolbox {
namespace {

constexpr int kTrueFrontSamples = 1000;

void CheckRange(const char* option, long long value, long long low, long long high) {
  if (value < low || value > high)
    throw std::invalid_argument(std::string(option) + ": expected an integer in [" + std::to_string(low) + ", " +
                                std::to_string(high) + "], got " + std::to_string(value));
}

std::unique_ptr<solvers::BenchmarkProblem> MakeProblem(const std::string& name) {
  try {
    return solvers::MakeBenchmarkProblem(name);
  } catch (const std::invalid_argument&) {
    std::string allowed;
    for (const std::string& known : solvers::BenchmarkProblemNames()) allowed += (allowed.empty() ? "" : "|") + known;
    throw std::invalid_argument("--problem: expected one of " + allowed + ", got '" + name + "'");
  }
}

// Deb et al. 2002's settings for these problems: crossover 0.9, mutation
// 1/n per variable, eta_c = eta_m = 20.
solvers::Nsga2Options DebOptions(const OptimizeSettings& s, const solvers::BenchmarkProblem& problem) {
  solvers::Nsga2Options options;
  options.population_size = s.population;
  options.generations = s.generations;
  options.crossover_probability = 0.9;
  options.mutation_probability = 1.0 / problem.NumVariables();
  options.crossover_eta = 20.0;
  options.mutation_eta = 20.0;
  options.seed = s.seed;
  options.num_threads = s.threads;
  options.hypervolume_reference = problem.ReferencePoint();
  options.stop_requested = s.stop_requested;
  return options;
}

Eigen::MatrixXd Objectives(const std::vector<solvers::Solution>& solutions, int m) {
  Eigen::MatrixXd f(m, static_cast<Eigen::Index>(solutions.size()));
  for (std::size_t k = 0; k < solutions.size(); ++k) f.col(k) = solutions[k].f;
  return f;
}

}  // namespace

OptimizeJob::OptimizeJob(const OptimizeSettings& settings) : settings_(settings), problem_(MakeProblem(settings.problem)) {
  CheckRange("--population", settings.population, 4, 1000000);
  CheckRange("--generations", settings.generations, 0, 10000000);
  CheckRange("--threads", settings.threads, 0, solvers::kMaxThreads);
  Nsga2RunSpec spec;
  spec.options = DebOptions(settings, *problem_);
  spec.fingerprint = {{"command", "optimize"},
                      {"problem", problem_->Name()},
                      {"variables", problem_->NumVariables()},
                      {"nsga2", Nsga2FingerprintJson(spec.options)}};
  spec.checkpoint = settings.checkpoint;
  spec.resume = settings.resume;
  spec.overwrite = settings.overwrite;
  spec.out = settings.out;
  spec.out_prefix = "optimize-" + settings.problem;
  run_ = std::make_unique<Nsga2Run>(std::move(spec));
}

OptimizeResult OptimizeJob::Compute(const std::vector<solvers::Nsga2Observer*>& observers) {
  OptimizeResult r;
  r.summary = run_->Solve(*problem_, observers);
  r.problem_name = problem_->Name();
  r.variables = problem_->NumVariables();
  r.objectives = problem_->NumObjectives();
  r.constraints = problem_->NumInequalityConstraints();
  r.options = run_->options();
  r.resumed_from_generation = run_->resumed_from_generation();
  r.checkpoint = settings_.checkpoint;
  const Eigen::MatrixXd front = Objectives(r.summary.solutions, r.objectives);
  const Eigen::MatrixXd truth = problem_->SampleTrueFront(kTrueFrontSamples);
  r.reference = problem_->ReferencePoint();
  r.hypervolume = solvers::Hypervolume(front, r.reference);
  r.true_hypervolume = problem_->TrueFrontHypervolume(r.reference);
  r.igd = solvers::InvertedGenerationalDistance(front, truth);
  r.true_front_points = static_cast<int>(truth.cols());
  if (front.cols() >= 2) r.spread = solvers::Spread(front, truth);
  r.knee = solvers::KneePointIndex(front);
  return r;
}

void WriteOptimize(const OptimizeResult& r, const std::filesystem::path& out_dir) {
  ObjectivesTable(r.summary.solutions).Write(out_dir / "front.csv");
  const solvers::Summary& summary = r.summary;
  nlohmann::json json;
  json["command"] = "optimize";
  json["problem"] = {{"name", r.problem_name}, {"variables", r.variables}, {"objectives", r.objectives},
                     {"constraints", r.constraints}};
  json["settings"] = Nsga2OptionsJson(r.options);
  json["seed"] = r.options.seed;
  json["resumed_from_generation"] =
      r.resumed_from_generation ? nlohmann::json(*r.resumed_from_generation) : nlohmann::json(nullptr);
  json["checkpoint"] = r.checkpoint.empty() ? nlohmann::json(nullptr) : nlohmann::json(r.checkpoint);
  json["termination"] = solvers::TerminationTypeName(summary.termination);
  json["message"] = summary.message;
  json["generations_completed"] = summary.iterations;
  json["evaluations"] = summary.evaluations;
  json["failed_evaluations"] = summary.failed_evaluations;
  json["wall_time_s"] = summary.wall_time_s;
  json["total_wall_time_s"] = summary.history.empty() ? 0.0 : summary.history.back().wall_time_s;
  json["front_size"] = summary.solutions.size();
  json["hypervolume"] = {{"value", r.hypervolume}, {"reference_point", VectorJson(r.reference)},
                         {"true_front", r.true_hypervolume}, {"ratio", r.hypervolume / r.true_hypervolume}};
  json["igd"] = {{"value", r.igd}, {"true_front_points", r.true_front_points}};
  json["spread"] = r.spread ? nlohmann::json(*r.spread) : nlohmann::json(nullptr);
  json["knee"] = {{"method", "largest normalised distance to the hyperplane through the extreme points (Das 1999)"},
                  {"index", r.knee},
                  {"solution", SolutionJson(summary.solutions[r.knee])}};
  json["history"] = HistoryJson(summary.history);
  WriteJsonFile(out_dir / "summary.json", json);
}

}  // namespace sera::toolbox
