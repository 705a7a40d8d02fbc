// `sera optimize`: NSGA-II on a standard benchmark problem with a known
// front, so the optimiser can be checked against other MOEAs.

#include <cstdio>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "sera/solvers/benchmark_problems.h"
#include "sera/solvers/indicators.h"
#include "sera/solvers/nsga2.h"
#include "sera/toolbox/cli/cli_checks.h"
#include "sera/toolbox/io/checkpoint.h"
#include "sera/toolbox/cli/commands.h"
#include "sera/toolbox/io/run_folder.h"
#include "sera/toolbox/io/csv_table.h"
#include "sera/toolbox/io/interrupt.h"
#include "sera/toolbox/io/progress.h"
#include "sera/toolbox/io/solver_json.h"

namespace sera::toolbox {
namespace {

struct OptimizeArgs {
  std::string problem;
  int population = 100;
  int generations = 250;
  std::uint64_t seed = 1;
  int threads = 1;  // benchmark evaluations take microseconds: one thread is fastest
  std::string checkpoint;
  bool resume = false;
  bool overwrite = false;
  std::string out;
};

constexpr int kTrueFrontSamples = 1000;

void CheckRange(const char* option, long long value, long long low, long long high) {
  if (value < low || value > high) {
    throw std::invalid_argument(std::string(option) + ": expected an integer in [" +
                                std::to_string(low) + ", " + std::to_string(high) + "], got " +
                                std::to_string(value));
  }
}

Eigen::MatrixXd Objectives(const std::vector<solvers::Solution>& solutions, int m) {
  Eigen::MatrixXd f(m, static_cast<Eigen::Index>(solutions.size()));
  for (std::size_t k = 0; k < solutions.size(); ++k) f.col(k) = solutions[k].f;
  return f;
}

void RunOptimize(const OptimizeArgs& args) {
  std::unique_ptr<solvers::BenchmarkProblem> problem;
  try {
    problem = solvers::MakeBenchmarkProblem(args.problem);
  } catch (const std::invalid_argument&) {
    std::string allowed;
    for (const std::string& name : solvers::BenchmarkProblemNames()) {
      allowed += (allowed.empty() ? "" : "|") + name;
    }
    throw std::invalid_argument("--problem: expected one of " + allowed + ", got '" +
                                args.problem + "'");
  }
  CheckRange("--population", args.population, 4, 1000000);
  CheckRange("--generations", args.generations, 0, 10000000);
  CheckRange("--threads", args.threads, 0, 4096);

  // Deb et al. 2002's settings for these problems: crossover 0.9, mutation
  // 1/n per variable, eta_c = eta_m = 20.
  solvers::Nsga2Options options;
  options.population_size = args.population;
  options.generations = args.generations;
  options.crossover_probability = 0.9;
  options.mutation_probability = 1.0 / problem->NumVariables();
  options.crossover_eta = 20.0;
  options.mutation_eta = 20.0;
  options.seed = args.seed;
  options.num_threads = args.threads;
  options.hypervolume_reference = problem->ReferencePoint();

  // Every output path is claimed before the run: a result is never lost to
  // a folder found unwritable afterwards, or to another run.
  const CheckpointGuard checkpoint(args.checkpoint, args.resume, args.overwrite,
                                   {{"command", "optimize"},
                                    {"problem", problem->Name()},
                                    {"variables", problem->NumVariables()},
                                    {"nsga2", Nsga2FingerprintJson(options)}});
  options.resume_from = checkpoint.resume_state();
  if (checkpoint.writer() != nullptr) options.observers.push_back(checkpoint.writer());
  const RunFolder folder = ClaimRunFolder(args.out, "optimize-" + args.problem, "--out",
                                          ExistingOutputFor(args.overwrite, args.resume));
  const std::filesystem::path& out_dir = folder.path();
  std::unique_ptr<Nsga2ProgressObserver> progress;
  if (StderrIsTerminal()) {
    progress = std::make_unique<Nsga2ProgressObserver>(std::cerr, args.generations);
    options.observers.push_back(progress.get());
  }

  InterruptFlag interrupt;
  options.stop_requested = interrupt.flag();
  solvers::Nsga2 solver(options);
  const solvers::Summary summary = solver.Solve(*problem);
  if (progress) progress->Finish();
  if (summary.termination == solvers::TerminationType::kInvalidInput) {
    throw std::invalid_argument(summary.message +
                                (args.resume ? " (resume with the options of the interrupted run)" : ""));
  }
  if (!summary.IsSolutionUsable()) throw std::runtime_error(summary.BriefReport());

  const int m = problem->NumObjectives();
  ObjectivesTable(summary.solutions).Write(out_dir / "front.csv");

  const Eigen::MatrixXd front = Objectives(summary.solutions, m);
  const Eigen::VectorXd reference = problem->ReferencePoint();
  const Eigen::MatrixXd truth = problem->SampleTrueFront(kTrueFrontSamples);
  const double hypervolume = solvers::Hypervolume(front, reference);
  const double true_hypervolume = problem->TrueFrontHypervolume(reference);
  const double igd = solvers::InvertedGenerationalDistance(front, truth);
  const int knee = solvers::KneePointIndex(front);

  nlohmann::json json;
  json["command"] = "optimize";
  json["problem"] = {{"name", problem->Name()},
                     {"variables", problem->NumVariables()},
                     {"objectives", m},
                     {"constraints", problem->NumInequalityConstraints()}};
  json["settings"] = Nsga2OptionsJson(options);
  json["seed"] = args.seed;
  json["resumed_from_generation"] =
      args.resume ? nlohmann::json(checkpoint.resume_state()->generation) : nlohmann::json(nullptr);
  json["checkpoint"] = args.checkpoint.empty() ? nlohmann::json(nullptr) : nlohmann::json(args.checkpoint);
  json["termination"] = solvers::TerminationTypeName(summary.termination);
  json["message"] = summary.message;
  json["generations_completed"] = summary.iterations;
  json["evaluations"] = summary.evaluations;
  json["failed_evaluations"] = summary.failed_evaluations;
  json["wall_time_s"] = summary.wall_time_s;
  json["total_wall_time_s"] = summary.history.empty() ? 0.0 : summary.history.back().wall_time_s;
  json["front_size"] = summary.solutions.size();
  json["hypervolume"] = {{"value", hypervolume},
                         {"reference_point", VectorJson(reference)},
                         {"true_front", true_hypervolume},
                         {"ratio", hypervolume / true_hypervolume}};
  json["igd"] = {{"value", igd}, {"true_front_points", truth.cols()}};
  json["spread"] = front.cols() >= 2 ? nlohmann::json(solvers::Spread(front, truth)) : nlohmann::json(nullptr);
  json["knee"] = {{"method", "largest normalised distance to the hyperplane through the extreme points (Das 1999)"},
                  {"index", knee},
                  {"solution", SolutionJson(summary.solutions[knee])}};
  json["history"] = HistoryJson(summary.history);
  WriteJsonFile(out_dir / "summary.json", json);

  std::printf("%s: %zu points on the front after %d generations (%lld evaluations, %.2f s)\n",
              problem->Name().c_str(), summary.solutions.size(), summary.iterations,
              static_cast<long long>(summary.evaluations), summary.wall_time_s);
  std::printf("hypervolume %.6f against (%s), %.2f%% of the true front's %.6f; IGD %.3g\n",
              hypervolume, [&] {
                std::string r;
                for (Eigen::Index i = 0; i < reference.size(); ++i) {
                  r += (i ? ", " : "") + FormatDouble(reference[i]);
                }
                return r;
              }().c_str(), 100.0 * hypervolume / true_hypervolume, true_hypervolume, igd);
  if (interrupt.requested()) {
    std::printf("interrupted after generation %d of %d%s\n", summary.iterations, args.generations,
                args.checkpoint.empty() ? "" : "; continue with the same options and --resume");
  }
  std::printf("wrote %s and %s\n", (out_dir / "front.csv").c_str(), (out_dir / "summary.json").c_str());
  std::fflush(stdout);
  checkpoint.ThrowIfWriteFailed(out_dir);
}

}  // namespace

void AddOptimizeCommand(CLI::App& app) {
  auto args = std::make_shared<OptimizeArgs>();
  CLI::App* command = app.add_subcommand(
      "optimize",
      "Run NSGA-II on a benchmark problem with a known front (zdt1..zdt6, dtlz1, dtlz2) and "
      "report hypervolume and IGD; crossover 0.9, mutation 1/n, eta_c = eta_m = 20");
  command->add_option("--problem", args->problem, "zdt1|zdt2|zdt3|zdt4|zdt6|dtlz1|dtlz2")->required();
  command->add_option("--population", args->population, "individuals per generation, 4..1000000")
      ->capture_default_str();
  command->add_option("--generations", args->generations, "generations after the initial one")
      ->capture_default_str();
  command->add_option("--seed", args->seed, "seed of every random choice")->capture_default_str()->check(SeedValue());
  command->add_option("--threads", args->threads,
                      "OpenMP threads for evaluation, 0 = all cores (results do not depend on it)")
      ->capture_default_str();
  command->add_option("--checkpoint", args->checkpoint,
                      "write the full solver state to FILE after every generation (atomically)");
  command->add_flag("--resume", args->resume, "continue from --checkpoint FILE (same problem and settings)");
  command->add_flag("--overwrite", args->overwrite, "replace an existing --checkpoint FILE and write into a non-empty --out");
  command->add_option("--out", args->out, "output folder (default: a new runs/optimize-<problem>-<time>)")
      ->check(NonEmpty());
  command->callback([args] { RunOptimize(*args); });
}

}  // namespace sera::toolbox
