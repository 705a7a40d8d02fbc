#pragma once
// NSGA-II (Deb, Pratap, Agarwal & Meyarivan 2002) with SBX crossover,
// polynomial mutation, constraint-domination, OpenMP-parallel evaluation,
// observers and a checkpointable state.

#include <atomic>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "sera/solvers/problem.h"
#include "sera/solvers/solver.h"

namespace sera::solvers {

struct Nsga2State;

/// What an observer wants after a generation.
enum class ObserverAction { kContinue, kStop };

/// Nsga2Observer receives the complete state after each generation that a
/// Solve() call completes (generation 0 is the evaluated initial population;
/// a resumed run starts with the first generation after its checkpoint). Use
/// it for progress display, logs and checkpoints (toolbox/ renders and writes;
/// the solver never prints). Called from the solver's thread, never
/// concurrently. Return kStop to end the run after this generation.
///
///   class Log final : public sera::solvers::Nsga2Observer {
///    public:
///     ObserverAction OnGeneration(const Nsga2State& s) override {
///       std::cerr << s.generation << " " << s.history.back().hypervolume << "\n";
///       return ObserverAction::kContinue; }
///   };
class Nsga2Observer {
 public:
  virtual ~Nsga2Observer() = default;
  virtual ObserverAction OnGeneration(const Nsga2State& state) = 0;
};

/// Options of Nsga2. Defaults are the seed's Table 5.2 (population 60, 50
/// generations, crossover probability 0.9, mutation probability 0.33) with
/// the distribution indices eta_c = eta_m = 20 of Deb's reference code
/// (values between 5 and 30 are customary; 20 keeps children near their
/// parents, which suits the smooth PID-gain landscape).
struct Nsga2Options {
  /// Individuals per generation N, in [4, 1000000]. Each generation creates
  /// N offspring, so a run costs N (generations + 1) evaluations.
  int population_size = 60;
  /// Generations after the initial population, in [0, 10000000].
  int generations = 50;
  /// Probability that a pair of parents is crossed with SBX, in [0, 1].
  double crossover_probability = 0.9;
  /// Probability that each variable of a child is mutated, in [0, 1] (Deb's
  /// convention; 1/n is the textbook choice, Table 5.2 gives 0.33).
  double mutation_probability = 0.33;
  /// SBX distribution index eta_c, in [0, 1000]; larger keeps children closer.
  double crossover_eta = 20.0;
  /// Polynomial-mutation distribution index eta_m, in [0, 1000].
  double mutation_eta = 20.0;
  /// Seed of every random choice; equal seeds give bit-identical runs.
  std::uint64_t seed = 1;
  /// OpenMP threads for the evaluation of each generation, in [0, 4096];
  /// 0 = OpenMP's default (all cores). Results do not depend on it.
  int num_threads = 1;
  /// When not empty (dim m, finite), each generation's history records the
  /// hypervolume of the feasible non-dominated points against it.
  Eigen::VectorXd hypervolume_reference;
  /// Not owned; each receives every generation in order.
  std::vector<Nsga2Observer*> observers;
  /// Not owned; when it becomes true the run stops after the current
  /// generation (observers, hence checkpoints, have seen it). For SIGINT.
  const std::atomic<bool>* stop_requested = nullptr;
  /// Not owned; when set, the run continues from this state (a checkpoint)
  /// instead of a new population. It must come from the same problem and the
  /// same population size, probabilities, indices, seed and hypervolume
  /// reference; generations may be raised. The result is bit-identical to a
  /// run that was never interrupted.
  const Nsga2State* resume_from = nullptr;
  /// Warm start: n x k (k <= population_size) individuals that replace the
  /// first k random ones of the initial population, each clipped to the
  /// bounds; the rest stay the seeded random draws. Ignored on resume.
  Eigen::MatrixXd initial_population;

  /// Checks every field alone; says which one and its allowed range.
  bool IsValid(std::string* why) const;
};

/// The complete state of an NSGA-II run after a generation: from it alone
/// the run continues exactly as if it had never stopped. The random generator
/// state is the pair (seed, generation): generation t draws every random
/// number from the streams RandomStream(seed, t, k), one per offspring pair k
/// plus one (k = 2^64 - 1) for the tournaments (generation 0: one per initial
/// individual), so no generator position needs saving and the draws do not
/// depend on thread count.
struct Nsga2State {
  // --- identity of the run, checked on resume
  std::string problem_name;
  int num_variables = 0;
  int num_objectives = 0;
  int num_constraints = 0;
  Eigen::VectorXd lower_bounds;  ///< dim n
  Eigen::VectorXd upper_bounds;  ///< dim n
  int population_size = 0;
  double crossover_probability = 0.0;
  double mutation_probability = 0.0;
  double crossover_eta = 0.0;
  double mutation_eta = 0.0;
  std::uint64_t seed = 0;
  Eigen::VectorXd hypervolume_reference;  ///< dim m or empty
  // --- progress
  int generation = 0;                   ///< Completed generations; 0 = initial population.
  int target_generations = 0;           ///< The generations option of the run that wrote it.
  std::int64_t evaluations = 0;
  std::int64_t failed_evaluations = 0;
  /// Per constraint j (dim p): evaluations so far with g_j > 0 (a failed
  /// evaluation counts for none), kept across resumes.
  std::vector<std::int64_t> violating_evaluations;
  double elapsed_wall_time_s = 0.0;     ///< Wall time of all sessions so far (s).
  // --- population, one individual per column
  Eigen::MatrixXd x;  ///< n x N decision variables
  Eigen::MatrixXd f;  ///< m x N objectives (+inf where the evaluation failed)
  Eigen::MatrixXd g;  ///< p x N constraint values
  std::vector<std::uint8_t> ok;  ///< N: 1 when the evaluation succeeded
  std::vector<IterationSummary> history;  ///< generations 0..generation
  // --- derived from the above (recomputed, not serialised)
  Eigen::VectorXd constraint_violation;  ///< N: CV, +inf where !ok
  std::vector<int> rank;                 ///< N: front under constraint-domination, 0 best
  Eigen::VectorXd crowding;              ///< N: crowding distance within its front

  /// A versioned, checksummed binary image (doubles bit-exact).
  std::string Serialize() const;
  /// Inverse of Serialize; recomputes the derived fields. Throws
  /// std::runtime_error naming what is wrong for a truncated, corrupt or
  /// foreign image.
  static Nsga2State Deserialize(std::string_view bytes);
  /// Recomputes constraint_violation, rank and crowding from f, g and ok.
  void UpdateRanking();
};

/// Nsga2 is the elitist non-dominated sorting genetic algorithm of Deb et
/// al. 2002 for problems with one or more objectives and inequality
/// constraints on a box. Per generation: binary tournaments on (rank,
/// crowding distance), the crowded-comparison operator of Sec. III-B, between
/// neighbours of two random orderings of the population (so each individual
/// competes exactly twice, as in Deb's reference code); SBX
/// crossover and polynomial mutation (solvers/variation.h); evaluation of the
/// N offspring through Problem::EvaluateBatch on num_threads OpenMP threads;
/// (mu + lambda) survival: parents and offspring are sorted together under
/// Deb's constraint-domination (solvers/dominance.h) and the best fronts fill
/// the next population, the last one by descending crowding distance
/// (Sec. III-C). A failed evaluation counts as infeasible with
/// infinite violation. Results are bit-identical for any thread count.
/// Summary::solutions holds the final first front; history one entry per
/// generation.
///
///   sera::solvers::Zdt zdt1(1);
///   sera::solvers::Nsga2Options options;
///   options.population_size = 100;
///   options.generations = 250;
///   options.hypervolume_reference = zdt1.ReferencePoint();
///   sera::solvers::Summary summary = sera::solvers::Nsga2(options).Solve(zdt1);
class Nsga2 final : public Solver {
 public:
  explicit Nsga2(Nsga2Options options) : options_(std::move(options)) {}
  std::string Name() const override { return "nsga2"; }
  const Nsga2Options& options() const { return options_; }

 private:
  bool ValidateOptions(const Problem& problem, std::string* why) const override;
  void DoSolve(const Problem& problem, Summary* summary) override;

  Nsga2Options options_;
};

}  // namespace sera::solvers
