#include "sera/toolbox/jobs/compare_mpc.h"

#include <chrono>
#include <stdexcept>
#include <vector>

#include "sera/models/angles.h"
#include "sera/solvers/indicators.h"
#include "sera/toolbox/io/solver_json.h"
#include "sera/toolbox/jobs/nsga2_run.h"
#include "sera/tuning/mpc_tuning_problem.h"

namespace sera::toolbox {
namespace {

using MpcClock = std::chrono::steady_clock;

nlohmann::json MpcWeightsJson(const tuning::MpcWeights& weights) {
  nlohmann::json j;
  const Eigen::VectorXd w = tuning::MpcWeightsVector(weights);
  for (size_t i = 0; i < tuning::MpcWeightNames().size(); ++i)
    j[tuning::MpcWeightNames()[i]] = w[static_cast<Eigen::Index>(i)];
  return j;
}

// NSGA-II's size for the MPC's weights: the budget less the table's flight,
// shared by the plant cases every evaluation flies.
Nsga2BudgetFit FitMpcTuning(const CompareContext& c, const solvers::Nsga2Options& options, int plants) {
  const std::int64_t evaluations_budget = (static_cast<std::int64_t>(c.budget) - 1) / plants + 1;
  try {
    return FitNsga2ToBudget(evaluations_budget, options);
  } catch (const std::invalid_argument&) {
    const MethodMinimum minimum = MpcMinimumBudget(c.config);
    throw std::invalid_argument("--budget: mpc (mpc.tune: true) needs at least " + std::to_string(minimum.simulations) +
                                " simulations (" + minimum.what + "), got " + std::to_string(c.budget));
  }
}

// The row to fly: the knee of the rows meeting every hard goal, else the
// least violation (the first of equals).
int ChosenRow(const solvers::Summary& summary, std::string* how) {
  std::vector<int> feasible;
  for (size_t k = 0; k < summary.solutions.size(); ++k)
    if (summary.solutions[k].feasible()) feasible.push_back(static_cast<int>(k));
  if (!feasible.empty()) {
    Eigen::MatrixXd f(summary.solutions[feasible[0]].f.size(), static_cast<Eigen::Index>(feasible.size()));
    for (size_t k = 0; k < feasible.size(); ++k) f.col(static_cast<Eigen::Index>(k)) = summary.solutions[feasible[k]].f;
    *how = "the knee of the " + std::to_string(feasible.size()) + " front points that meet every hard goal";
    return feasible[f.cols() >= 2 ? solvers::KneePointIndex(f) : 0];
  }
  int best = 0;
  for (size_t k = 1; k < summary.solutions.size(); ++k)
    if (summary.solutions[k].constraint_violation < summary.solutions[best].constraint_violation) best = static_cast<int>(k);
  *how = "no front point meets every hard goal: the least violation";
  return best;
}

struct TunedMpc {
  tuning::MpcOptions options;
  std::int64_t simulations = 0;
  nlohmann::json details;
};

TunedMpc TuneMpcWeights(const CompareContext& c, const tuning::PidTuningProblem& goals) {
  const tuning::MpcTuningProblem problem(goals, c.config.mpc.options, c.config.mpc.tune_decades);
  solvers::Nsga2Options options = c.config.tuning.nsga2;
  options.initial_population = problem.configured();  // one individual: the configured weights
  options.seed = c.RunSeed();  // a seeded method: --seeds K tunes it K times
  const Nsga2BudgetFit fit = FitMpcTuning(c, options, goals.num_plants());
  Nsga2RunSpec spec;  // no checkpoint, no folder: compare writes the outcome
  spec.options = options;
  spec.options.population_size = fit.population;
  spec.options.generations = fit.generations;
  spec.options.num_threads = c.threads;
  Nsga2Run run(std::move(spec));
  const CountedProblem counted(problem, goals.num_plants());
  solvers::Summary summary;
  try {
    summary = run.Solve(counted);
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(std::string("mpc (mpc.tune): ") + e.what());
  }
  std::string how;
  const int row = ChosenRow(summary, &how);
  TunedMpc tuned;
  tuned.options = problem.OptionsAt(summary.solutions[row].x);
  tuned.simulations = counted.simulations();
  nlohmann::json& d = tuned.details;
  d["variables"] = problem.VariableNames();
  d["variables_are"] = "log10 of each weight, within +-tune_decades of the configured one";
  d["tune_decades"] = c.config.mpc.tune_decades;
  d["configured_weights"] = MpcWeightsJson(c.config.mpc.options.weights);
  d["settings"] = Nsga2OptionsJson(run.options());
  d["budget_fit"] = Nsga2FitJson(fit);
  d["budget_fit"]["simulations_per_evaluation"] = goals.num_plants();
  d["front_points"] = summary.solutions.size();
  nlohmann::json front = nlohmann::json::array();  // every final point's objectives, for the trade-off
  for (const solvers::Solution& s : summary.solutions) front.push_back(VectorJson(s.f));
  d["front_objectives"] = front;
  d["chosen"] = how;
  d["chosen_objectives"] = VectorJson(summary.solutions[row].f);
  d["solver_evaluations"] = summary.evaluations;
  return tuned;
}

// The goals' values of the flight (sera tune's goals, normalised as there):
// objectives, constraints and the verdict.
nlohmann::json GoalsJson(const tuning::PidTuningProblem& goals, const tuning::SimulationResult& result) {
  Eigen::VectorXd f(goals.NumObjectives()), g(goals.NumInequalityConstraints());
  goals.Score(goals.Combine({result}), f, g);
  nlohmann::json objectives, constraints;
  for (int i = 0; i < f.size(); ++i)
    objectives[tuning::ToString(goals.goals()[goals.objective_goals()[i]].type)] = f[i];
  constraints["divergence"] = g[0];
  bool met = g[0] <= 0.0;
  for (int j = 1; j < g.size(); ++j) {
    const tuning::TuningGoal& goal = goals.goals()[goals.constraint_goals()[j - 1]];
    constraints[std::to_string(j) + "_" + tuning::ToString(goal.type)] = g[j];
    met = met && g[j] <= 0.0;
  }
  return {{"objectives", objectives},
          {"constraints_g", constraints},
          {"constraints_are", "g = value / limit - 1, met when <= 0 (sera tune's hard goals)"},
          {"meets_hard_goals", met}};
}

// The flown MPC's settings, actuation and real-time figures into *details.
void DescribeMpcFlight(const CompareContext& c, const tuning::MpcOptions& options, const tuning::MpcStatistics& stats,
                       nlohmann::json* details) {
  nlohmann::json& d = *details;
  const double sample_time_s = c.config.scenario.sample_time_s;
  const SolveTimes times = MpcSolveTimes(stats, sample_time_s);
  const auto& actuation = c.config.controller_options;
  d["horizons"] = {{"prediction", options.prediction_horizon}, {"control", options.control_horizon}};
  d["weights"] = MpcWeightsJson(options.weights);
  d["weights_source"] = c.config.mpc.tune ? "tuned (mpc.tune)" : "mpc.weights";
  d["terminal_cost"] = options.terminal_cost ? "discrete Riccati (LQR cost-to-go)" : "none";
  d["joint_torque_limit_nm"] = options.joint_torque_limit_nm;
  d["offset_free"] = {{"on", options.offset_free}, {"disturbance_time_constant_s", options.disturbance_time_constant_s}};
  d["relinearise_deg"] = options.relinearise_rad / models::kDeg;
  d["linearisations"] = stats.linearisations;
  d["actuation"] = {
      {"rotor_band_n", actuation.rotor_band ? nlohmann::json({actuation.rotor_band->min_n, actuation.rotor_band->max_n})
                                            : nlohmann::json(nullptr)},
      {"allocation", models::ToString(actuation.allocation)},
      {"same_as", "the PID's (controller.allocation, plant.rotor_force_limits)"}};
  d["failed_samples"] = stats.failed_samples;
  d["failure_action"] = stats.failure_action;
  d["terminal_cost_failures"] = stats.terminal_cost_failures;
  d["solve_time_ms"] = {{"median", times.median}, {"p95", times.p95}, {"max", times.max}};
  d["real_time"] = MpcRealTimeJson(stats, options, sample_time_s);
}

}  // namespace

SolveTimes MpcSolveTimes(const tuning::MpcStatistics& stats, double sample_time_s) {
  return SolveTimes{1e3 * stats.Median(), 1e3 * stats.Percentile(0.95), 1e3 * stats.Max(), 1e3 * sample_time_s,
                    static_cast<int>(stats.solve_time_s.size()), stats.SolvesOver(sample_time_s)};
}

nlohmann::json MpcRealTimeJson(const tuning::MpcStatistics& stats, const tuning::MpcOptions& options,
                               double sample_time_s) {
  const SolveTimes t = MpcSolveTimes(stats, sample_time_s);
  // Measured on this machine, under its load: a solve slower than the
  // sample time would not be done before the next sample on a vehicle.
  return {{"sample_time_ms", t.sample_time_ms},
          {"solves", t.solves},
          {"median_ms", t.median},
          {"p95_ms", t.p95},
          {"max_ms", t.max},
          {"solves_over_sample_time", t.over_sample_time},
          {"max_solve_ms", options.max_solve_s > 0.0 ? nlohmann::json(1e3 * options.max_solve_s) : nlohmann::json(nullptr)},
          {"capped_solves", stats.capped_solves},
          {"real_time", t.over_sample_time == 0}};
}

MethodMinimum MpcMinimumBudget(const SimulationConfig& config) {
  if (!config.mpc.tune) return {1, "its flight"};
  const int plants = static_cast<int>(MakePlantCases(config).size());
  const std::int64_t population = kMinNsga2Population;
  return {population * plants + 1, "mpc.tune: NSGA-II's smallest population of " + std::to_string(population) +
                                       " weight sets, each flown on " + std::to_string(plants) +
                                       " plant case(s), and the flight of the chosen weights"};
}

MethodOutcome RunMpcMethod(const CompareContext& c) {
  const auto start = MpcClock::now();
  const tuning::PidTuningProblem goals = MakeTuningProblem(c.config);
  MethodOutcome o;
  o.name = "mpc";
  tuning::MpcOptions options = c.config.mpc.options;
  std::int64_t tuner_simulations = 0;
  if (c.config.mpc.tune) {
    TunedMpc tuned = TuneMpcWeights(c, goals);
    options = tuned.options;
    tuner_simulations = tuned.simulations;
    o.details["tuning"] = std::move(tuned.details);
  }
  const auto& actuation = c.config.controller_options;
  tuning::MpcController mpc(c.config.nominal_model, c.config.scenario, actuation.rotor_band, actuation.allocation,
                            options);
  o.result = c.config.MakeSimulator().Run(mpc);
  o.simulations_spent = tuner_simulations + 1;  // the tuner's, and its flight
  o.seconds_spent = std::chrono::duration<double>(MpcClock::now() - start).count();
  o.mpc_solve_ms = MpcSolveTimes(mpc.statistics(), c.config.scenario.sample_time_s);
  DescribeMpcFlight(c, options, mpc.statistics(), &o.details);
  o.details["goals"] = GoalsJson(goals, o.result);
  o.details["simulations"] = SpendJson(0, tuner_simulations, 1);
  return o;
}

}  // namespace sera::toolbox
