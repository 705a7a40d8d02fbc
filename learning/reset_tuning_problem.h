#pragma once
// Choosing the recovery limit N and the step limit (and ε) by optimisation:
// the question the seed leaves open after Table 4.5 ("could be achieved by
// ... mathematical optimization methods"), as a solvers::Problem.

#include <cstdint>
#include <memory>
#include <string>

#include <Eigen/Core>

#include "sera/learning/reset_experiment.h"
#include "sera/models/discrete_environment.h"
#include "sera/solvers/problem.h"

namespace sera::learning {

// Bounds and fixed parts of the tuning problem.
struct ResetTuningOptions {
  ResetMethod method = ResetMethod::kSelfRecoverableReset;  // msr or srr
  ResetExperimentSettings base;  // everything not tuned (α, γ, max episodes, window, ...)
  int runs = 20;                 // seeded runs averaged per evaluation, 1..100000
  std::uint64_t seed = 1;        // run i uses StreamSeed(seed, i) at every point
  int min_recovery_limit = 1;
  int max_recovery_limit = 7;
  int min_max_steps = 100;
  int max_max_steps = 1000;
  bool tune_epsilon = true;  // false: ε stays base.learning.epsilon
  double min_epsilon = 0.01;
  double max_epsilon = 0.3;

  // False with a reason naming the field and its range.
  bool IsValid(std::string* why) const;
};

// The recovery settings of MSR/SRR as bounded decision variables and their
// seeded-average outcomes as objectives, so that any solvers::Solver (NSGA-II
// for the front) can choose them.
//
// Variables: x0 = recovery limit N, x1 = step limit per episode, and, with
// tune_epsilon, x2 = ε. Objectives (both minimised): f0 = mean resets, f1 =
// mean total steps over `runs` seeded runs until convergence. The integer
// variables are rounded inside the adapter: their bounds are widened by 0.5
// on each side ([N_lo - 0.5, N_hi + 0.5]) and x is mapped to
// clamp(floor(x + 0.5), lo, hi), so every integer owns an interval of width
// one and the solver's continuous operators (SBX, polynomial mutation) work
// unchanged. Every point is evaluated on the same seeds (common random
// numbers): the objective is a deterministic function of x and differences
// between points are not seed noise. Evaluate is const and thread-safe; the
// runs inside it use one thread, since the solver parallelises the batch.
//
//   ResetTuningOptions o;
//   o.base.max_steps = 600;
//   ResetTuningProblem problem(maze11, o);
//   solvers::Nsga2Options nsga;
//   nsga.population_size = 40;
//   solvers::Summary front = solvers::Nsga2(nsga).Solve(problem);
//   ResetExperimentSettings best = problem.Decode(front.solutions[0].x);
class ResetTuningProblem final : public solvers::Problem {
 public:
  // Copies `env`. Throws std::invalid_argument for invalid options or a
  // method other than msr/srr.
  ResetTuningProblem(const models::DiscreteEnvironment& env, const ResetTuningOptions& options);

  std::string Name() const override { return "reset-tuning"; }
  int NumObjectives() const override { return 2; }
  Eigen::VectorXd LowerBounds() const override;
  Eigen::VectorXd UpperBounds() const override;
  bool Evaluate(solvers::ConstVectorRef x, solvers::VectorRef f,
                solvers::VectorRef g) const override;

  // The settings a point stands for (integers rounded as described above).
  ResetExperimentSettings Decode(solvers::ConstVectorRef x) const;
  // The rounding of one integer variable.
  static int RoundToInteger(double x, int lo, int hi);

  const ResetTuningOptions& options() const { return options_; }

 private:
  std::unique_ptr<models::DiscreteEnvironment> env_;
  ResetTuningOptions options_;
};

}  // namespace sera::learning
