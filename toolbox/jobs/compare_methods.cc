#include "sera/toolbox/jobs/compare_methods.h"

#include <algorithm>
#include <chrono>
#include <stdexcept>

#include "sera/solvers/indicators.h"
#include "sera/solvers/nsga2.h"
#include "sera/toolbox/jobs/compare_budget.h"
#include "sera/toolbox/jobs/compare_mpc.h"
#include "sera/toolbox/jobs/nsga2_run.h"
#include "sera/toolbox/io/atomic_file.h"
#include "sera/toolbox/io/csv_table.h"
#include "sera/toolbox/io/solver_json.h"
#include "sera/tuning/epsilon_sweep.h"
#include "sera/tuning/pid_gains.h"
#include "sera/tuning/pid_tuning_problem.h"

namespace sera::toolbox {
namespace {

using Clock = std::chrono::steady_clock;

double Since(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

nlohmann::json GainsJson(const Eigen::VectorXd& gains, int num_links) {
  nlohmann::json j;
  const auto names = tuning::PidGains::GainNames(num_links);
  for (size_t i = 0; i < names.size(); ++i) j[names[i]] = gains[i];
  return j;
}

// The result's objectives as its front: one point when it flies and meets
// every hard goal, none otherwise (as a study keeps a front).
Eigen::MatrixXd OwnPoint(const ScoredGains& s) {
  Eigen::MatrixXd f(s.objectives.size(), s.flies() && s.meets_hard_goals() ? 1 : 0);
  if (f.cols()) f.col(0) = s.objectives;
  return f;
}

// The knee of a `sera tune` folder's summary.json.
Eigen::VectorXd KneeFromFolder(const std::string& dir, int num_links, nlohmann::json* summary) {
  const std::filesystem::path path = std::filesystem::path(dir) / "summary.json";
  if (!std::filesystem::exists(path))
    throw std::invalid_argument("--front: '" + path.string() + "' does not exist (expected a sera tune output folder)");
  *summary = nlohmann::json::parse(ReadWholeFile(path), nullptr, false);
  if (summary->is_discarded() || !summary->is_object())
    throw std::invalid_argument("--front: '" + path.string() + "' is not a JSON object (damaged?)");
  const nlohmann::json& knee = summary->contains("knee") ? (*summary)["knee"] : nlohmann::json();
  if (knee.is_null())
    throw std::invalid_argument("--front: " + path.string() +
                                " has no knee (its \"knee\" is null or missing: no row of that run's front flies), so "
                                "there is nothing to compare; tune again (more generations, a warm start) or drop --front");
  if (!knee.is_object() || !knee.contains("gains") || !knee["gains"].is_object())
    throw std::invalid_argument("--front: " + path.string() + ": \"knee\" has no \"gains\" object (damaged?)");
  const auto names = tuning::PidGains::GainNames(num_links);
  Eigen::VectorXd gains(names.size());
  for (size_t i = 0; i < names.size(); ++i) {
    if (!knee["gains"].contains(names[i]))
      throw std::invalid_argument("--front: " + path.string() + " has no knee gain '" + names[i] +
                                  "' (was it tuned for another arm?)");
    if (!knee["gains"][names[i]].is_number())
      throw std::invalid_argument("--front: " + path.string() + ": knee gain '" + names[i] + "' is not a number");
    gains[i] = knee["gains"][names[i]].get<double>();
  }
  return gains;
}

// The objectives of the rows of a `sera tune` folder's pareto.csv that fly
// and meet every hard goal (constraint_violation 0).
Eigen::MatrixXd FrontFromFolder(const std::string& dir, const tuning::PidTuningProblem& problem) {
  const std::filesystem::path path = std::filesystem::path(dir) / "pareto.csv";
  if (!std::filesystem::exists(path)) return Eigen::MatrixXd(problem.NumObjectives(), 0);
  const CsvData csv = ParseCsv(ReadWholeFile(path), path.string());
  std::vector<std::string> wanted;
  for (int i : problem.objective_goals()) wanted.push_back(problem.goals()[i].Name());
  wanted.push_back("constraint_violation");
  std::vector<std::size_t> column;
  for (const std::string& name : wanted) {
    const auto at = std::find(csv.header.begin(), csv.header.end(), name);
    if (at == csv.header.end())
      throw std::invalid_argument("--front: " + path.string() + " has no column '" + name + "' (tuned for other goals?)");
    column.push_back(static_cast<std::size_t>(at - csv.header.begin()));
  }
  std::vector<Eigen::VectorXd> kept;
  for (std::size_t r = 0; r < csv.rows.size(); ++r) {
    Eigen::VectorXd v(static_cast<Eigen::Index>(wanted.size()));
    bool numbers = true;
    for (std::size_t k = 0; k < wanted.size(); ++k) {
      const auto cell = ParseCsvNumber(csv.rows[r][column[k]]);
      numbers = numbers && cell.has_value();
      if (cell) v[static_cast<Eigen::Index>(k)] = *cell;
    }
    if (numbers && v[v.size() - 1] == 0.0) kept.push_back(v.head(v.size() - 1));  // a diverged row has no goal values
  }
  Eigen::MatrixXd f(problem.NumObjectives(), static_cast<Eigen::Index>(kept.size()));
  for (std::size_t k = 0; k < kept.size(); ++k) f.col(static_cast<Eigen::Index>(k)) = kept[k];
  return f;
}

// The knee of a final front by sera tune's rule: among the rows that meet
// every hard goal, else among those that fly (constraint 0 is divergence),
// the knee of their objectives; row 0 when none flies.
int KneeRow(const std::vector<solvers::Solution>& rows) {
  std::vector<int> candidates;
  for (size_t k = 0; k < rows.size(); ++k)
    if (rows[k].feasible()) candidates.push_back(static_cast<int>(k));
  if (candidates.empty())
    for (size_t k = 0; k < rows.size(); ++k)
      if (rows[k].evaluated_ok && rows[k].g[0] <= 0.0) candidates.push_back(static_cast<int>(k));
  if (candidates.empty()) return 0;
  Eigen::MatrixXd f(rows[candidates[0]].f.size(), static_cast<Eigen::Index>(candidates.size()));
  for (size_t k = 0; k < candidates.size(); ++k) f.col(static_cast<Eigen::Index>(k)) = rows[candidates[k]].f;
  return candidates[f.cols() >= 2 ? solvers::KneePointIndex(f) : 0];
}

// The objectives of the rows that fly and meet every hard goal.
Eigen::MatrixXd FeasibleObjectives(const std::vector<solvers::Solution>& rows, int objectives) {
  std::vector<int> kept;
  for (size_t k = 0; k < rows.size(); ++k)
    if (rows[k].feasible() && rows[k].f.allFinite()) kept.push_back(static_cast<int>(k));
  Eigen::MatrixXd f(objectives, static_cast<Eigen::Index>(kept.size()));
  for (size_t k = 0; k < kept.size(); ++k) f.col(static_cast<Eigen::Index>(k)) = rows[kept[k]].f;
  return f;
}

// The run's summary; its errors name the method.
solvers::Summary SolveOrSay(const std::string& method, Nsga2Run& run, const solvers::Problem& problem) {
  try {
    return run.Solve(problem);
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(method + ": " + e.what());
  }
}

// The knee of a `sera tune` folder: its simulations were spent by that run
// (its own budget), and the knee's flight here.
MethodOutcome KneeOfFolder(const CompareContext& c) {
  nlohmann::json summary;
  const auto problem = CompareProblem(c.config);
  MethodOutcome o =
      FlyScoredGains("nsga2", KneeFromFolder(c.front_dir, c.config.plant.num_links(), &summary), c, *problem);
  const std::int64_t tune_evaluations = summary.value("evaluations", 0);
  const std::int64_t flights = o.simulations_spent;
  o.simulations_spent += tune_evaluations;
  o.seconds_spent = summary.value("total_wall_time_s", 0.0);
  o.details["source"] = c.front_dir;
  o.details["simulations"] = SpendJson(0, tune_evaluations, flights);
  o.details["simulations"]["note"] = "the tuner's simulations were spent by the sera tune run in --front, not within --budget";
  o.front = FrontFromFolder(c.front_dir, *problem);
  return o;
}

// A fresh run: `sera tune`'s problem and NSGA-II options (its warm start
// included, no hand copy to lose a field), sized to the budget, with the
// run's seed, through the one runner; so for the same settings its final
// front is `sera tune`'s.
MethodOutcome RunNsga2(const CompareContext& c) {
  if (!c.front_dir.empty()) return KneeOfFolder(c);
  const auto start = Clock::now();
  const auto problem = CompareProblem(c.config);
  Nsga2RunSpec spec;  // no checkpoint, no folder of its own: compare writes the outcome
  spec.options = TuneNsga2Options(c.config, c.threads);
  const Nsga2BudgetFit fit = FitNsga2ToBudget(c.budget, spec.options, problem->num_plants());
  spec.options.population_size = fit.population;
  spec.options.generations = fit.generations;
  spec.options.seed = c.RunSeed();
  Nsga2Run run(std::move(spec));
  const CountedProblem counted(*problem, problem->num_plants());
  const solvers::Summary summary = SolveOrSay("nsga2", run, counted);
  const int knee = KneeRow(summary.solutions);
  MethodOutcome o = FlyScoredGains("nsga2", summary.solutions[knee].x, c, *problem);
  const std::int64_t flights = o.simulations_spent;
  o.simulations_spent += counted.simulations();
  o.seconds_spent = Since(start);
  o.details["source"] = "fresh run";
  o.details["knee_row"] = knee;
  o.details["warm_start"] = c.config.tuning.initial_population;
  o.front = FeasibleObjectives(summary.solutions, problem->NumObjectives());
  o.final_front = summary.solutions;
  o.details["settings"] = Nsga2OptionsJson(run.options());
  o.details["budget_fit"] = Nsga2FitJson(fit);
  o.details["simulations"] = SpendJson(0, counted.simulations(), flights);
  o.details["solver_evaluations"] = summary.evaluations;  // its own report, beside the count
  return o;
}

}  // namespace

bool IsSeededMethod(const std::string& name, const SimulationConfig& config) {
  return name == "nsga2" || name == "nlopt" || name == "ipopt" || (name == "mpc" && config.mpc.tune);
}

bool RunsPerSeed(const std::string& name, const CompareContext& c) {
  // A --front folder's knee was tuned once, elsewhere: no seed of its own.
  return IsSeededMethod(name, c.config) && !(name == "nsga2" && !c.front_dir.empty());
}

std::shared_ptr<const tuning::PidTuningProblem> CompareProblem(const SimulationConfig& config) {
  return SharedTuningProblem(config);
}

MethodOutcome FlyScoredGains(const std::string& name, const Eigen::VectorXd& gains, const CompareContext& c,
                             const tuning::PidTuningProblem& problem) {
  MethodOutcome o;
  o.name = name;
  o.scored = ScoreGains(problem, name, gains);  // every plant case, trajectories kept
  o.result = o.scored->evaluation.runs.front();
  o.simulations_spent = problem.num_plants();  // the flight in the table; a tuner adds what found the gains
  o.details["gains"] = GainsJson(gains, c.config.plant.num_links());
  o.front = OwnPoint(*o.scored);
  return o;
}

void ValidateMethodName(const std::string& name) {
  for (const auto& set : tuning::PidGains::BuiltInNames())
    if (name == set) return;
  if (name == "nsga2" || name == "mpc" || name == "nlopt" || name == "ipopt") return;
  throw std::invalid_argument("--methods: unknown method '" + name + "', expected set1..set6, nsga2, nlopt, ipopt or mpc");
}

namespace {

// The MPC's one flight scored on sera tune's goals (its loop goals, margins
// and poles of a PID, stay unscored: 0).
void ScoreMpc(const SimulationConfig& config, MethodOutcome& o) {
  const auto problem = CompareProblem(config);
  ScoredGains s = Scored(*problem, o.name, Eigen::VectorXd(), problem->Combine({o.result}));
  o.front = OwnPoint(s);
  o.scored = std::move(s);
  o.loop_goals_unscored = true;
}

}  // namespace

MethodOutcome RunMethod(const std::string& name, const CompareContext& c) {
  MethodOutcome o;
  bool known = false;
  for (const auto& set : tuning::PidGains::BuiltInNames()) {
    if (name != set) continue;
    const auto problem = CompareProblem(c.config);
    o = FlyScoredGains(name, tuning::PidGains::Named(set, c.config.plant.num_links()).ToVector(), c, *problem);
    known = true;
  }
  if (!known && name == "nsga2") o = RunNsga2(c);
  else if (!known && name == "mpc") {
    o = RunMpcMethod(c);  // compare_mpc.cc
    ScoreMpc(c.config, o);
  } else if (!known) {
    o = RunGradientTuner(name, c);
  }
  if (RunsPerSeed(name, c)) {
    o.seeded = true;
    o.seed = c.RunSeed();
  }
  return o;
}

// --- The budget (compare_budget.h). Defined here rather than in a file of
// its own: one more file in toolbox/jobs/ regroups the unity build and puts
// reflect_retune.cc and reflect_task.cc (each with its own kLinks) in one unit.

CountedProblem::CountedProblem(const solvers::Problem& inner, int simulations_per_evaluation)
    : WrappedProblem(inner), simulations_per_evaluation_(simulations_per_evaluation) {
  if (simulations_per_evaluation < 1)
    throw std::invalid_argument("CountedProblem: expected simulations_per_evaluation >= 1, got " +
                                std::to_string(simulations_per_evaluation));
}

bool CountedProblem::Evaluate(solvers::ConstVectorRef x, solvers::VectorRef f, solvers::VectorRef g) const {
  simulations_ += simulations_per_evaluation_;
  return inner().Evaluate(x, f, g);
}

void CountedProblem::EvaluateBatch(const Eigen::MatrixXd& x, int num_threads, Eigen::MatrixXd* f, Eigen::MatrixXd* g,
                                   std::vector<std::uint8_t>* ok) const {
  if (StopRequested()) throw solvers::EvaluationStopped();
  simulations_ += static_cast<std::int64_t>(x.cols()) * simulations_per_evaluation_;
  inner().EvaluateBatch(x, num_threads, f, g, ok);
}

namespace {

// The fewest individuals NSGA-II may start with: its minimum, or the warm start's size.
int SmallestPopulation(const solvers::Nsga2Options& configured) {
  return std::max<int>(kMinNsga2Population, static_cast<int>(configured.initial_population.cols()));
}

std::string Nsga2MinimumText(int population, int plants) {
  return "a population of " + std::to_string(population) + " x 0 generations (" + std::to_string(population) +
         " evaluations) and the flight of its knee" +
         (plants > 1 ? ", each on " + std::to_string(plants) + " plant cases" : std::string());
}

// The plant cases one evaluation flies.
int PlantCases(const SimulationConfig& config) { return static_cast<int>(MakePlantCases(config).size()); }

}  // namespace

Nsga2BudgetFit FitNsga2ToBudget(std::int64_t budget, const solvers::Nsga2Options& configured, int plants) {
  const int smallest = SmallestPopulation(configured);
  const std::int64_t evaluations = budget / plants - 1;  // the knee's flight comes last
  if (evaluations < smallest)
    throw std::invalid_argument("--budget: nsga2 needs at least " + std::to_string((smallest + 1) * plants) +
                                " simulations (" + Nsga2MinimumText(smallest, plants) + "), got " + std::to_string(budget));
  Nsga2BudgetFit fit;
  fit.configured_population = configured.population_size;
  fit.configured_generations = configured.generations;
  fit.budget = budget;
  fit.plants = plants;
  const std::int64_t keeps_generations = evaluations / (kMinFittedGenerations + 1);
  fit.population = static_cast<int>(std::clamp<std::int64_t>(keeps_generations, smallest,
                                                             std::max(smallest, configured.population_size)));
  fit.generations = static_cast<int>(std::min<std::int64_t>(evaluations / fit.population - 1, 10000000));
  return fit;
}

std::string DescribeNsga2Fit(const Nsga2BudgetFit& fit) {
  return "nsga2: population " + std::to_string(fit.population) + " x (" + std::to_string(fit.generations) +
         " generations + the initial one) = " + std::to_string(fit.evaluations()) +
         " evaluations + 1 flight of the knee" +
         (fit.plants > 1 ? ", each on " + std::to_string(fit.plants) + " plant cases," : std::string()) + " = " +
         std::to_string(fit.simulations()) + " of --budget " + std::to_string(fit.budget) +
         " simulations (tuning: population " + std::to_string(fit.configured_population) + " x " +
         std::to_string(fit.configured_generations) + " generations)";
}

nlohmann::json Nsga2FitJson(const Nsga2BudgetFit& fit) {
  return {{"population", fit.population},
          {"generations", fit.generations},
          {"evaluations", fit.evaluations()},
          {"simulations", fit.simulations()},
          {"budget_simulations", fit.budget},
          {"plants", fit.plants},
          {"configured_population", fit.configured_population},
          {"configured_generations", fit.configured_generations},
          {"rule", "the configured population with the generations the budget less the knee's flight allows; a "
                   "smaller population (at least " + std::to_string(kMinNsga2Population) + ") when that leaves fewer than " +
                   std::to_string(kMinFittedGenerations) + " generations"}};
}

namespace {

std::int64_t WorstReferenceFlights(const SimulationConfig& config) {
  return static_cast<std::int64_t>(config.tuning.reference_gains.size()) * PlantCases(config);
}

std::string ReferenceFlightsText(const SimulationConfig& config) {
  return "up to " + std::to_string(WorstReferenceFlights(config)) + " flights of tuning.reference_gains for its scales";
}

MethodMinimum TunerMinimum(const std::string& method, const SimulationConfig& config) {
  const std::int64_t references = WorstReferenceFlights(config);
  const int plants = PlantCases(config);
  const std::string each = plants > 1 ? ", each on " + std::to_string(plants) + " plant cases" : "";
  if (method == "nlopt")
    return {references + 2 * plants,
            ReferenceFlightsText(config) + ", 1 evaluation (its start) and the flight of its result" + each};
  const std::int64_t stencil = 2 * static_cast<std::int64_t>(tuning::PidGains::GainNames(config.plant.num_links()).size()) + 1;
  return {references + (stencil + 1) * plants, ReferenceFlightsText(config) + ", one central-difference gradient at its start (2n + 1 = " +
                                                   std::to_string(stencil) + " evaluations) and the flight of its result" + each};
}

MethodMinimum FrontsMinimum(const SimulationConfig& config) {
  const std::int64_t sweep = 2 * (tuning::EpsilonSweepOptions().num_epsilons + 2);
  const int plants = PlantCases(config);
  return {WorstReferenceFlights(config) + sweep * plants,
          ReferenceFlightsText(config) + " and 2 (num_epsilons + 2) = " + std::to_string(sweep) + " for the epsilon sweep" +
              (plants > 1 ? ", each on " + std::to_string(plants) + " plant cases" : std::string())};
}

}  // namespace

MethodMinimum MinimumBudget(const std::string& method, const SimulationConfig& config, bool knee_from_folder) {
  if (method == "nsga2") {
    if (knee_from_folder) return {1, "the flight of the --front folder's knee"};
    const int smallest = SmallestPopulation(TuneNsga2Options(config, 1));  // with its warm start
    const int plants = PlantCases(config);
    return {(smallest + 1) * plants, Nsga2MinimumText(smallest, plants)};
  }
  if (method == "nlopt" || method == "ipopt") return TunerMinimum(method, config);
  if (method == "fronts") return FrontsMinimum(config);
  if (method == "mpc") return MpcMinimumBudget(config);  // compare_mpc.cc
  return {1, "its flight"};
}

void CheckCompareBudget(const std::vector<std::string>& methods, std::int64_t budget, const SimulationConfig& config,
                        bool fronts, bool knee_from_folder) {
  std::vector<std::string> checked = methods;
  if (fronts) {
    checked.push_back("fronts");
    if (std::find(methods.begin(), methods.end(), "nsga2") == methods.end()) checked.push_back("nsga2");
  }
  for (const std::string& method : checked) {
    const MethodMinimum minimum = MinimumBudget(method, config, knee_from_folder && method == "nsga2");
    if (budget >= minimum.simulations) continue;
    const std::string who = method == "fronts" ? "--fronts" : method;
    throw std::invalid_argument("--budget: " + who + " needs at least " + std::to_string(minimum.simulations) +
                                " simulations (" + minimum.what + "), got " + std::to_string(budget));
  }
}

std::int64_t ReferenceFlights(const tuning::ReferenceScales& references, const SimulationConfig& config, int plants) {
  const auto& names = config.tuning.reference_gains;
  const auto flown = std::find(names.begin(), names.end(), references.source);
  // FromReferences flies the candidates in order until one flies; on its fallback it flew them all.
  const std::int64_t candidates = references.note.empty() && flown != names.end() ? (flown - names.begin()) + 1
                                                                                  : static_cast<std::int64_t>(names.size());
  return candidates * plants;
}

nlohmann::json SpendJson(std::int64_t reference_flights, std::int64_t tuner_simulations, std::int64_t result_flights) {
  return {{"reference_flights", reference_flights},
          {"tuner", tuner_simulations},
          {"result_flight", result_flights},
          {"total", reference_flights + tuner_simulations + result_flights}};
}

}  // namespace sera::toolbox
