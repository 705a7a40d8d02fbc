// `sera optimize`: NSGA-II on a standard benchmark problem with a known
// front, so the optimiser can be checked against other MOEAs.

#include <cstdio>
#include <iostream>
#include <memory>
#include <string>

#include <CLI/CLI.hpp>

#include "sera/toolbox/cli/cli_checks.h"
#include "sera/toolbox/cli/commands.h"
#include "sera/toolbox/io/csv_table.h"
#include "sera/toolbox/io/interrupt.h"
#include "sera/toolbox/io/progress.h"
#include "sera/toolbox/jobs/optimize_benchmark.h"

namespace sera::toolbox {
namespace {

std::string Point(const Eigen::VectorXd& v) {
  std::string r;
  for (Eigen::Index i = 0; i < v.size(); ++i) r += (i ? ", " : "") + FormatDouble(v[i]);
  return r;
}

void PrintOptimize(const OptimizeResult& r, const OptimizeSettings& s, bool interrupted,
                   const std::filesystem::path& out_dir) {
  std::printf("%s: %zu points on the front after %d generations (%lld evaluations, %.2f s)\n", r.problem_name.c_str(),
              r.summary.solutions.size(), r.summary.iterations, static_cast<long long>(r.summary.evaluations),
              r.summary.wall_time_s);
  std::printf("hypervolume %.6f against (%s), %.2f%% of the true front's %.6f; IGD %.3g\n", r.hypervolume,
              Point(r.reference).c_str(), 100.0 * r.hypervolume / r.true_hypervolume, r.true_hypervolume, r.igd);
  // The folder is named: without --out a resumed run would pick a new one.
  if (interrupted)
    std::printf("interrupted after generation %d of %d%s\n", r.summary.iterations, s.generations,
                s.checkpoint.empty() ? ""
                                     : ("; continue with the same options, --resume and --out " +
                                        ShellWord(out_dir.string()))
                                           .c_str());
  std::printf("wrote %s and %s\n", (out_dir / "front.csv").c_str(), (out_dir / "summary.json").c_str());
  std::fflush(stdout);
}

void RunOptimize(OptimizeSettings settings) {
  InterruptFlag interrupt;
  settings.stop_requested = interrupt.flag();
  OptimizeJob job(settings);  // every output path claimed before the run
  std::unique_ptr<Nsga2ProgressObserver> progress;
  std::vector<solvers::Nsga2Observer*> observers;
  if (StderrIsTerminal()) {
    progress = std::make_unique<Nsga2ProgressObserver>(std::cerr, settings.generations);
    observers.push_back(progress.get());
  }
  const OptimizeResult result = job.Compute(observers);
  if (progress) progress->Finish();
  WriteOptimize(result, job.run().out_dir());
  PrintOptimize(result, settings, interrupt.requested(), job.run().out_dir());
  job.run().ThrowIfCheckpointFailed();
}

}  // namespace

void AddOptimizeCommand(CLI::App& app) {
  auto args = std::make_shared<OptimizeSettings>();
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
      ->capture_default_str()
      ->check(ThreadCount());
  command->add_option("--checkpoint", args->checkpoint,
                      "write the full solver state to FILE after every generation (atomically)");
  command->add_flag("--resume", args->resume, "continue from --checkpoint FILE (same problem and settings)");
  command->add_flag("--overwrite", args->overwrite, "replace an existing --checkpoint FILE and write into a non-empty --out");
  command->add_option("--out", args->out, "output folder (default: a new runs/optimize-<problem>-<time>)")
      ->check(NonEmpty());
  command->callback([args] { RunOptimize(*args); });
}

}  // namespace sera::toolbox
