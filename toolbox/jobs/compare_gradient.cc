// The gradient-tuner methods of `sera compare` and its `--fronts` study.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <sstream>
#include <stdexcept>

#include "sera/solvers/indicators.h"
#include "sera/solvers/ipopt_solver.h"
#include "sera/solvers/nlopt_solver.h"
#include "sera/solvers/nsga2.h"
#include "sera/solvers/random_stream.h"
#include "sera/toolbox/io/atomic_file.h"
#include "sera/toolbox/io/csv_table.h"
#include "sera/toolbox/jobs/compare_budget.h"
#include "sera/toolbox/jobs/compare_methods.h"
#include "sera/toolbox/io/gnuplot.h"
#include "sera/toolbox/io/solver_json.h"
#include "sera/toolbox/jobs/tune_case.h"
#include "sera/tuning/epsilon_sweep.h"
#include "sera/tuning/scalarized_tuning_problem.h"

namespace sera::toolbox {
namespace {

using Clock = std::chrono::steady_clock;

// tuning.reference_gains (the config's gains, set 4, ...); unit scales when none flies.
tuning::ReferenceScales References(const tuning::PidTuningProblem& problem, const SimulationConfig& c) {
  return ScalarisationScales(problem, c);
}

// Hypervolume of a front (0 when it is empty).
double FrontHypervolume(const Eigen::MatrixXd& f, const Eigen::Vector2d& reference) {
  return f.cols() ? solvers::Hypervolume(f, reference) : 0.0;
}

solvers::NloptOptions NloptTuner(const CompareContext& c, const Eigen::VectorXd& start, std::int64_t budget) {
  solvers::NloptOptions o;
  o.algorithm = "LN_BOBYQA";  // derivative-free local: no gradient stencils to pay for
  o.initial_point = start;
  o.max_evaluations = budget;
  o.finite_difference.num_threads = c.threads;
  return o;
}

// The epsilon-constraint solves need a constraint-capable algorithm:
// BOBYQA refuses the constraint G2 <= epsilon and spends nothing; COBYLA is
// NLopt's derivative-free local method with inequality constraints.
solvers::NloptOptions NloptConstrainedTuner(const CompareContext& c, const Eigen::VectorXd& start,
                                            std::int64_t budget) {
  solvers::NloptOptions o = NloptTuner(c, start, budget);
  o.algorithm = "LN_COBYLA";
  return o;
}

solvers::IpoptOptions IpoptTuner(const CompareContext& c, const Eigen::VectorXd& start, std::int64_t budget) {
  // Ipopt's defaults but a monotone barrier and no gradient scaling (see
  // tuning::TuningIpoptOptions for why).
  solvers::IpoptOptions o = tuning::TuningIpoptOptions();
  o.initial_point = start;
  o.max_evaluations = budget;  // central differences: 2n + 1 simulations per gradient
  o.finite_difference.num_threads = c.threads;
  return o;
}

// Where a seeded run's tuners start: set 4 spread by the run's seed.
Eigen::VectorXd SeededStart(const CompareContext& c, const solvers::Problem& problem) {
  return GradientTunerStart(c.config.plant.num_links(), kGradientStartSpread, c.RunSeed(), problem.LowerBounds(),
                            problem.UpperBounds());
}

// The tuner's solve of the weighted-sum problem from `start` within
// max_evaluations; its settings go to `settings`.
solvers::Summary SolveWeightedSum(const std::string& name, const CompareContext& c, const solvers::Problem& problem,
                                  const Eigen::VectorXd& start, std::int64_t max_evaluations, nlohmann::json* settings) {
  if (name == "nlopt") {
    const auto o = NloptTuner(c, start, max_evaluations);
    *settings = {{"algorithm", o.algorithm}, {"max_evaluations", o.max_evaluations}};
    return solvers::NloptSolver(o).Solve(problem);
  }
  if (name == "ipopt") {
    const auto o = IpoptTuner(c, start, max_evaluations);
    *settings = {{"hessian", "limited-memory"}, {"gradient", "central differences"},
                 {"barrier", "monotone, mu_init 1e-3"}, {"max_evaluations", o.max_evaluations}};
    return solvers::IpoptSolver(o).Solve(problem);
  }
  throw std::invalid_argument("--methods: unknown gradient tuner '" + name + "'");
}

}  // namespace

Eigen::VectorXd GradientTunerStart(int num_links, double spread, std::uint64_t seed, const Eigen::VectorXd& lower,
                                   const Eigen::VectorXd& upper) {
  Eigen::VectorXd x = tuning::PidGains::Named("set4", num_links).ToVector();
  if (spread <= 0.0 || seed == 0) return x;
  solvers::RandomStream rng(seed, 0, 0);
  for (int i = 0; i < x.size(); ++i) {
    const double u = 2.0 * rng.Uniform01() - 1.0;
    x[i] = std::clamp(x[i] * std::exp(spread * u), lower[i], upper[i]);
  }
  return x;
}

MethodOutcome RunGradientTuner(const std::string& name, const CompareContext& c) {
  CheckCompareBudget({name}, c.budget, c.config, false, false);  // for callers other than the command, too
  const auto start = Clock::now();
  const auto tuning_problem = CompareProblem(c.config);  // sera tune's goals
  const int plants = tuning_problem->num_plants();
  const tuning::ReferenceScales references = References(*tuning_problem, c.config);
  const std::int64_t reference_flights = ReferenceFlights(references, c.config, plants);
  tuning::WeightedSumTuningOptions ws;  // the hard goals as an exact L1 penalty
  ws.scales = references.scales;
  const tuning::WeightedSumTuningProblem problem(*tuning_problem, ws);
  const CountedProblem counted(problem, plants);
  // What is left once the scales are set and the result's flights are kept
  // aside (CheckCompareBudget made sure it is at least the tuner's minimum).
  const std::int64_t max_evaluations = (c.budget - reference_flights - plants) / plants;
  const Eigen::VectorXd x0 = SeededStart(c, problem);
  nlohmann::json settings;
  const solvers::Summary summary = SolveWeightedSum(name, c, counted, x0, max_evaluations, &settings);
  // With no point within the budget the method flies its starting point and says so.
  const bool no_point = summary.solutions.empty();
  const Eigen::VectorXd gains = no_point ? x0 : summary.solutions[0].x;
  MethodOutcome o = FlyScoredGains(name, gains, c, *tuning_problem);
  const std::int64_t flights = o.simulations_spent;
  o.simulations_spent = reference_flights + counted.simulations() + flights;
  o.seconds_spent = std::chrono::duration<double>(Clock::now() - start).count();
  if (no_point)
    o.details["note"] = "no point within the budget (" + summary.message + "); flew its starting point";
  const auto [i1, i2] = tuning::ScalarisedObjectives(*tuning_problem);
  const auto& goals = tuning_problem->goals();
  const auto& soft = tuning_problem->objective_goals();
  o.details["problem"] = "weighted sum 0.5 " + goals[soft[i1]].Name() + "/ref + 0.5 " + goals[soft[i2]].Name() +
                         "/ref + " + FormatDouble(ws.hard_goal_penalty) +
                         " x the hard goals' violations (L1 penalty), from set 4 spread by the seed";
  o.details["start_gains"] = VectorJson(x0);
  o.details["scales"] = {{"g1", ws.scales.g1}, {"g2", ws.scales.g2}, {"source", references.source},
                         {"objectives", {goals[soft[i1]].Name(), goals[soft[i2]].Name()}}};
  o.details["weighted_sum"] = summary.solutions.empty() ? nlohmann::json(nullptr) : nlohmann::json(summary.solutions[0].f[0]);
  o.details["settings"] = settings;
  o.details["solver"] = SummaryJson(summary, false);
  o.details["simulations"] = SpendJson(reference_flights, counted.simulations(), flights);
  return o;
}

namespace {

using LabelledFronts = std::vector<std::pair<std::string, Eigen::MatrixXd>>;
// One sweep, and the evaluations its solvers asked for, counted at the problem.
struct SweepRun {
  std::string tuner;
  tuning::EpsilonSweepResult result;
  std::int64_t counted = 0;
};
using Sweeps = std::vector<SweepRun>;

// A solver whose evaluations are counted at the problem: the sweep's own
// tally adds up its solvers' reports, and this is the count to check it by.
class CountedSolver final : public solvers::Solver {
 public:
  CountedSolver(std::unique_ptr<solvers::Solver> inner, int plants, std::int64_t* simulations)
      : inner_(std::move(inner)), plants_(plants), simulations_(simulations) {}
  std::string Name() const override { return inner_->Name(); }

 private:
  bool ValidateOptions(const solvers::Problem&, std::string*) const override { return true; }  // inner_ checks its own
  void DoSolve(const solvers::Problem& problem, solvers::Summary* summary) override {
    const CountedProblem counted(problem, plants_);
    *summary = inner_->Solve(counted);
    *simulations_ += counted.simulations();
  }

  std::unique_ptr<solvers::Solver> inner_;
  int plants_;
  std::int64_t* simulations_;
};

tuning::ScalarSolverFactory Counted(tuning::ScalarSolverFactory factory, int plants, std::int64_t* simulations) {
  return [factory = std::move(factory), plants, simulations](const Eigen::VectorXd& from, std::int64_t share) {
    return std::unique_ptr<solvers::Solver>(std::make_unique<CountedSolver>(factory(from, share), plants, simulations));
  };
}

// The evaluations that score each solve's result: one per solve that gave
// a point (each flies every plant case).
std::int64_t ScoringFlights(const tuning::EpsilonSweepResult& r) {
  std::int64_t flights = 0;
  for (const auto& point : r.points) flights += point.summary.solutions.empty() ? 0 : 1;
  return flights;
}

// NLopt's and Ipopt's epsilon-constraint sweeps within the budget; Ipopt is
// skipped (and says why) when one solve's share is below a gradient stencil.
// Each sweep spends the budget less the flights that set the scales.
Sweeps SweepFronts(const CompareContext& c, const tuning::PidTuningProblem& problem, const tuning::ObjectiveScales& scales,
                   std::int64_t reference_flights, nlohmann::json& out, LabelledFronts& fronts) {
  const int n = static_cast<int>(problem.NumVariables());
  tuning::EpsilonSweepOptions defaults;
  const int plants = problem.num_plants();
  // The sweep counts evaluations; each flies every plant case.
  const std::int64_t sweep_budget = (c.budget - reference_flights) / plants;
  const std::int64_t share = sweep_budget / (defaults.num_epsilons + 2) - 1;  // as RunEpsilonSweep splits it
  const std::int64_t stencil = 2 * n + 1;
  Sweeps sweeps;
  for (const std::string tuner : {"nlopt", "ipopt"}) {
    if (tuner == "ipopt" && share < stencil) {
      const std::int64_t needed = (stencil + 1) * (defaults.num_epsilons + 2) + reference_flights;
      out["ipopt_epsilon_sweep"] = {
          {"skipped", "one solve's share of the budget, " + std::to_string(share) +
                          " simulations, is below one central-difference gradient stencil (2n + 1 = " +
                          std::to_string(stencil) + "); --budget " + std::to_string(needed) + " or more runs it"},
          {"simulations", 0}};
      fronts.push_back({"ipopt eps-sweep (skipped)", Eigen::MatrixXd(2, 0)});
      continue;
    }
    tuning::EpsilonSweepOptions sweep;
    sweep.simulation_budget = sweep_budget;
    sweep.scales = scales;
    sweep.initial_point = SeededStart(c, problem);  // each seed an independent restart
    const tuning::ScalarSolverFactory factory =
        tuner == "nlopt" ? tuning::NloptSolverFactory(NloptConstrainedTuner(c, sweep.initial_point, c.budget))
                         : tuning::IpoptSolverFactory(IpoptTuner(c, sweep.initial_point, c.budget));
    SweepRun run{tuner, {}, 0};
    run.result = tuning::RunEpsilonSweep(problem, Counted(factory, problem.num_plants(), &run.counted), sweep);
    sweeps.push_back(std::move(run));
    const tuning::EpsilonSweepResult& r = sweeps.back().result;
    fronts.push_back({tuner + " eps-sweep (" + std::to_string(r.simulations * plants + reference_flights) + " simulations)",
                      r.front});
  }
  return sweeps;
}

// One reference point for every method: 10 x the reference set's
// objectives; when none flies (unit scales), the documented fallback:
// 10 x the component-wise largest objectives over every front compared.
Eigen::Vector2d FrontsReference(const tuning::ReferenceScales& references, const LabelledFronts& fronts,
                                std::string* rule) {
  const tuning::ObjectiveScales& scales = references.scales;
  *rule = "10 x the objectives of " + references.source;
  if (references.note.empty()) return {10.0 * scales.g1, 10.0 * scales.g2};
  Eigen::Vector2d worst = Eigen::Vector2d::Zero();
  for (const auto& [label, f] : fronts)
    for (int k = 0; k < f.cols(); ++k) worst = worst.cwiseMax(f.col(k).head<2>());
  *rule = "fallback: " + references.note + "; 10 x the component-wise largest objectives over every front compared";
  return (10.0 * worst).cwiseMax(1e-6);
}

// Simulations counted as every method counts them: the scales' flights first.
void MeasureSweeps(const Sweeps& sweeps, const Eigen::Vector2d& reference, std::int64_t reference_flights, int plants,
                   nlohmann::json& out) {
  for (const auto& [tuner, r, counted] : sweeps) {
    nlohmann::json tuner_curve = nlohmann::json::array();
    for (size_t k = 1; k <= r.points.size(); ++k)
      tuner_curve.push_back({reference_flights + plants * r.points[k - 1].simulations_after,
                             FrontHypervolume(r.FrontAfter(k), reference)});
    out[tuner + "_epsilon_sweep"] = {{"simulations", reference_flights + plants * r.simulations},
                                     {"reference_flights", reference_flights},
                                     {"counted", SpendJson(reference_flights, counted, plants * ScoringFlights(r))},
                                     {"algorithm", tuner == "nlopt" ? "LN_COBYLA" : "Ipopt, central differences"},
                                     {"points", r.front.cols()},
                                     {"solves", r.points.size()},
                                     {"hypervolume", FrontHypervolume(r.front, reference)},
                                     {"hypervolume_against_simulations", tuner_curve},
                                     {"note", r.note}};
  }
}

}  // namespace

ComparedFronts CompareFronts(const CompareContext& c, const MethodOutcome* nsga2) {
  const auto shared = CompareProblem(c.config);  // sera tune's goals: its hard goals are the sweeps' constraints
  const tuning::PidTuningProblem& problem = *shared;
  if (problem.NumObjectives() != 2)
    throw std::invalid_argument("--fronts: the epsilon-constraint fronts need two objectives (soft goals), the config "
                                "tunes " + std::to_string(problem.NumObjectives()) + "; drop --fronts or tune two");
  const tuning::ReferenceScales references = References(problem, c.config);
  const std::int64_t reference_flights = ReferenceFlights(references, c.config, problem.num_plants());
  ComparedFronts result;
  nlohmann::json& out = result.json;
  out["budget_simulations"] = c.budget;
  for (int i : problem.objective_goals()) out["objectives"].push_back(problem.goals()[i].Name());
  // NSGA-II: the table's run itself (same settings, same front), or one
  // with exactly its settings when the table has no nsga2 row.
  const MethodOutcome own = nsga2 != nullptr ? MethodOutcome{} : RunMethod("nsga2", c);
  const MethodOutcome& table_nsga2 = nsga2 != nullptr ? *nsga2 : own;
  const Eigen::MatrixXd& nf = table_nsga2.front;
  out["nsga2"] = {{"simulations", table_nsga2.simulations_spent},
                  {"points", nf.cols()},
                  {"source", nsga2 != nullptr ? "the nsga2 row of the table" : "a run with the table's nsga2 settings"},
                  {"settings", table_nsga2.details.value("settings", nlohmann::json(nullptr))}};
  result.fronts.push_back({"nsga2 (" + std::to_string(table_nsga2.simulations_spent) + " simulations)", nf});
  const Sweeps sweeps = SweepFronts(c, problem, references.scales, reference_flights, out, result.fronts);
  std::string rule;
  const Eigen::Vector2d reference = FrontsReference(references, result.fronts, &rule);
  out["hypervolume_reference_point"] = {reference[0], reference[1]};
  out["hypervolume_reference_rule"] = rule;
  out["nsga2"]["hypervolume"] = FrontHypervolume(nf, reference);
  MeasureSweeps(sweeps, reference, reference_flights, problem.num_plants(), out);
  result.plot_title = "fronts, budget " + std::to_string(c.budget) + " simulations per method (hypervolume against " +
                      (references.note.empty() ? "10 x " + references.source : std::string("the fallback reference")) + ")";
  return result;
}

void WriteFrontsPlot(ComparedFronts& fronts, const std::filesystem::path& dir) {
  nlohmann::json& out = fronts.json;
  std::ostringstream data, script;
  for (const auto& [label, f] : fronts.fronts) {
    data << "# " << label << "\n";
    for (int k = 0; k < f.cols(); ++k) data << f(0, k) << " " << f(1, k) << "\n";
    if (f.cols() == 0) data << "nan nan\n";
    data << "\n\n";
  }
  ReplaceFileAtomically(dir / "fronts_plot.dat", data.str());
  script << "set terminal pngcairo size 900,650\nset output " << GnuplotPath(dir / "fronts.png")
         << "\nset logscale xy\nset grid\nset xlabel " << GnuplotString(out["objectives"][0].get<std::string>())
         << "\nset ylabel " << GnuplotString(out["objectives"][1].get<std::string>()) << "\nset title " << GnuplotString(fronts.plot_title) << "\nplot ";
  const char* keys[] = {"nsga2", "nlopt_epsilon_sweep", "ipopt_epsilon_sweep"};
  for (size_t b = 0; b < fronts.fronts.size(); ++b) {
    char hv[64] = "n/a";  // a skipped sweep has no front, so no hypervolume (not 0)
    if (out[keys[b]].contains("hypervolume") && out[keys[b]]["hypervolume"].is_number())
      std::snprintf(hv, sizeof hv, "%.4g", out[keys[b]]["hypervolume"].get<double>());
    script << (b ? ", " : "") << GnuplotPath(dir / "fronts_plot.dat") << " index " << b
           << " using 1:2 with linespoints pt 7 lw 2 title " << GnuplotString(fronts.fronts[b].first + " (HV " + hv + ")");
  }
  script << "\n";
  std::string why;
  out["plot"] = RunGnuplot(script.str(), dir / "fronts.png", &why) ? "fronts.png" : "skipped: " + why;
}

void PrintFrontsSummary(const nlohmann::json& fronts, std::ostream& out) {
  for (const char* key : {"nsga2", "nlopt_epsilon_sweep", "ipopt_epsilon_sweep"}) {
    if (!fronts.contains(key)) continue;
    const nlohmann::json& f = fronts[key];
    char line[200];
    if (f.contains("skipped")) {
      out << "  " << key << ": skipped: " << f["skipped"].get<std::string>() << "\n";
      continue;
    }
    std::snprintf(line, sizeof line, "  %-20s hypervolume %-12.6g %3d points, %lld simulations\n", key,
                  f.value("hypervolume", 0.0), f.value("points", 0), f.value("simulations", 0LL));
    out << line;
  }
}

}  // namespace sera::toolbox
