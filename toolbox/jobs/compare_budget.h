#pragma once
// What `sera compare --budget N` means (defined in compare_methods.cc): at
// most N closed-loop simulations for every method, counted the same way for
// all of them: the flights of tuning.reference_gains that set a tuner's
// scales, every evaluation its solver asks for (finite-difference stencils included), and the flight of
// its result shown in the table. A manual set or the MPC spends one (its
// flight). NSGA-II's population x generations is chosen to fit the budget
// (FitNsga2ToBudget); a budget below a method's minimum is refused before
// any work (CheckCompareBudget).
//
//   const Nsga2BudgetFit fit = FitNsga2ToBudget(600, config.tuning.nsga2);  // 54 x 10
//   CountedProblem counted(problem, problem.num_plants());
//   solvers::Nsga2(options).Solve(counted);
//   std::int64_t spent = counted.simulations() + 1;                         // + the knee's flight

#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sera/solvers/nsga2.h"
#include "sera/solvers/problem.h"
#include "sera/solvers/wrapped_problem.h"
#include "sera/toolbox/config/simulation_config.h"
#include "sera/tuning/scalarized_tuning_problem.h"

namespace sera::toolbox {

/// A problem that counts the simulations a solver asks of another: every
/// Evaluate and every column of EvaluateBatch, times the simulations one
/// evaluation flies (one per plant case). The count is taken at the problem,
/// not from the solver's own report. A stop request is checked before each
/// batch, not inside it (the inner problem polls no flag of its own).
class CountedProblem final : public solvers::WrappedProblem {
 public:
  /// `inner` is not owned and must outlive this; simulations_per_evaluation >= 1.
  CountedProblem(const solvers::Problem& inner, int simulations_per_evaluation);

  bool Evaluate(solvers::ConstVectorRef x, solvers::VectorRef f, solvers::VectorRef g) const override;
  void EvaluateBatch(const Eigen::MatrixXd& x, int num_threads, Eigen::MatrixXd* f, Eigen::MatrixXd* g,
                     std::vector<std::uint8_t>* ok) const override;

  /// Simulations asked for so far.
  std::int64_t simulations() const { return simulations_.load(); }

 private:
  int simulations_per_evaluation_;
  mutable std::atomic<std::int64_t> simulations_{0};
};

/// Below this many generations NSGA-II's population shrinks to fit the
/// budget: a population that is only drawn and sorted once or twice is a
/// random search, not an evolution.
inline constexpr int kMinFittedGenerations = 10;
/// NSGA-II's smallest population (solvers::Nsga2Options::IsValid).
inline constexpr int kMinNsga2Population = 4;

/// NSGA-II's size within a budget. It spends population x (generations + 1)
/// evaluations and one flight of its knee, each on every plant case.
struct Nsga2BudgetFit {
  int population = 0;
  int generations = 0;
  int configured_population = 0;   ///< tuning.population
  int configured_generations = 0;  ///< tuning.generations
  std::int64_t budget = 0;         ///< --budget, simulations
  int plants = 1;                  ///< plant cases one evaluation flies (tuning.plants, scenarios)

  std::int64_t evaluations() const { return static_cast<std::int64_t>(population) * (generations + 1); }
  std::int64_t simulations() const { return (evaluations() + 1) * plants; }
};

/// The configured population (never more) with as many generations as the
/// budget less the knee's flight allows; when that leaves fewer than
/// kMinFittedGenerations, the largest population that gets them (at least
/// kMinNsga2Population, and at least the warm start's individuals), with the
/// generations the rest allows; with several plant cases, of the budget's
/// budget / plants evaluations. Throws std::invalid_argument naming --budget,
/// nsga2 and its minimum when even that population's one generation does not fit.
Nsga2BudgetFit FitNsga2ToBudget(std::int64_t budget, const solvers::Nsga2Options& configured, int plants = 1);
/// "nsga2: population 54 x 10 generations = 594 evaluations + 1 flight of the knee = 595 of --budget 600 ...".
std::string DescribeNsga2Fit(const Nsga2BudgetFit& fit);
/// compare.json's methods.nsga2.budget_fit.
nlohmann::json Nsga2FitJson(const Nsga2BudgetFit& fit);

/// The least budget a method needs, and what it pays for.
struct MethodMinimum {
  std::int64_t simulations = 0;
  std::string what;
};
/// For set1..set6, mpc, nsga2 (a fresh run, or a --front folder's knee),
/// nlopt, ipopt and `--fronts` ("fronts"). A tuner's scales may take every
/// flight of tuning.reference_gains, so its minimum counts them all.
MethodMinimum MinimumBudget(const std::string& method, const SimulationConfig& config, bool knee_from_folder);
/// Throws std::invalid_argument naming --budget, the first method (or
/// --fronts) whose minimum is above `budget`, and that minimum.
void CheckCompareBudget(const std::vector<std::string>& methods, std::int64_t budget, const SimulationConfig& config,
                        bool fronts, bool knee_from_folder);

/// Flights FromReferences made for `references`: those of
/// tuning.reference_gains up to and including the one that flew (all of
/// them on the unit-scale fallback), each on every plant case.
std::int64_t ReferenceFlights(const tuning::ReferenceScales& references, const SimulationConfig& config, int plants);

/// compare.json's "simulations" of one method: what its simulations_spent is made of.
nlohmann::json SpendJson(std::int64_t reference_flights, std::int64_t tuner_simulations, std::int64_t result_flights);

}  // namespace sera::toolbox
