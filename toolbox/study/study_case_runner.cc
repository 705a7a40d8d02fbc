#include "sera/toolbox/study/study_case_runner.h"

#include "sera/toolbox/io/simulation_report.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include "sera/solvers/indicators.h"
#include "sera/solvers/random_stream.h"
#include "sera/toolbox/jobs/compare_methods.h"
#include "sera/toolbox/io/solver_json.h"
#include "sera/toolbox/jobs/tune_case.h"
#include "sera/tuning/epsilon_sweep.h"
#include "sera/tuning/pid_gains.h"
#include "sera/tuning/pid_tuning_problem.h"
#include "sera/tuning/scalarized_tuning_problem.h"

namespace sera::toolbox {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

// The objectives' names (the soft goals), as pareto.csv and study.csv name them.
std::vector<std::string> ObjectiveNames(const tuning::PidTuningProblem& p) {
  std::vector<std::string> names;
  for (int i : p.objective_goals()) names.push_back(p.goals()[i].Name());
  return names;
}

// Vectors (each dim n: gains or objectives) as the columns of an n x K matrix.
Eigen::MatrixXd Columns(const std::vector<Eigen::VectorXd>& vectors, int n) {
  Eigen::MatrixXd m(n, vectors.size());
  for (size_t k = 0; k < vectors.size(); ++k) m.col(k) = vectors[k];
  return m;
}

CaseOutcome RunSweep(const StudyMethod& m, const StudyCase& c, int threads) {
  const auto start = Clock::now();
  const tuning::PidTuningProblem problem = MakeTuningProblem(c.config);
  const tuning::ReferenceScales reference = ScalarisationScales(problem, c.config);  // <= one simulation per candidate
  const tuning::ObjectiveScales& scales = reference.scales;
  const std::int64_t budget = c.spec["simulation_budget"].get<std::int64_t>();
  const Eigen::VectorXd x0 =
      SweepStart(c.config.plant.num_links(), m.start_spread, c.seed, problem.LowerBounds(), problem.UpperBounds());
  tuning::EpsilonSweepOptions sweep;
  sweep.num_epsilons = m.epsilons;
  sweep.simulation_budget = budget - 1;  // the scales took one
  sweep.scales = scales;
  sweep.initial_point = x0;
  tuning::ScalarSolverFactory factory;
  nlohmann::json settings;
  if (m.kind == StudyMethodKind::kNlopt) {
    solvers::NloptOptions o;
    o.algorithm = m.algorithm;
    o.initial_point = x0;
    o.max_evaluations = budget;
    o.finite_difference.num_threads = threads;
    factory = tuning::NloptSolverFactory(o);
    settings = {{"algorithm", m.algorithm}};
  } else {
    solvers::IpoptOptions o = tuning::TuningIpoptOptions();
    o.initial_point = x0;
    o.max_evaluations = budget;
    o.finite_difference.num_threads = threads;
    factory = tuning::IpoptSolverFactory(o);
    settings = {{"hessian", "limited-memory"}, {"barrier", "monotone, mu_init 1e-3"}};
  }
  const tuning::EpsilonSweepResult r = tuning::RunEpsilonSweep(problem, factory, sweep);
  // The sweep's front holds only points that fly and meet every hard goal.
  CaseOutcome o;
  o.objective_names = ObjectiveNames(problem);
  o.front = r.front;
  o.gain_names = tuning::PidGains::GainNames(c.config.plant.num_links());
  o.front_gains = Columns(r.front_gains, problem.NumVariables());
  o.evaluations = r.simulations + 1;
  o.diverged = problem.diverged_evaluations();
  o.wall_time_s = std::chrono::duration<double>(Clock::now() - start).count();
  o.details = {{"settings", settings},
               {"start_gains", VectorJson(x0)},
               {"note", r.note},
               {"solves", r.points.size()},
               {"scales", {{"source", reference.source}, {"note", reference.note}}},
               {"points_missing_hard_goals",
                std::count_if(r.points.begin(), r.points.end(),
                              [](const tuning::EpsilonSweepPoint& p) { return p.flew && !p.meets_hard_goals; })}};
  for (const auto& p : r.points)
    o.details["points"].push_back({{"role", p.role}, {"epsilon_g2", p.epsilon_g2}, {"g1", p.g1}, {"g2", p.g2},
                                   {"flew", p.flew}, {"meets_hard_goals", p.meets_hard_goals}, {"termination", solvers::TerminationTypeName(p.summary.termination)},
                                   {"simulations_after", p.simulations_after}});
  return o;
}

CaseOutcome RunMpcCase(const StudyCase& c, int threads) {
  const auto start = Clock::now();
  CompareContext context{c.config, "", 1, threads, false, std::nullopt};
  const MethodOutcome mpc = RunMethod("mpc", context);
  const tuning::PidTuningProblem problem = MakeTuningProblem(c.config);
  CaseOutcome o;
  o.objective_names = ObjectiveNames(problem);
  o.evaluations = 1;
  const bool flew = mpc.result.status == tuning::SimulationStatus::kCompleted;
  o.diverged = flew ? 0 : 1;
  // Its flight of plant 0 (the reference row flies the nominal plant),
  // scored once: objectives f and hard goals g.
  Eigen::VectorXd f(problem.NumObjectives()), g(problem.NumInequalityConstraints());
  problem.Score(problem.Combine({mpc.result}), f, g);
  o.front = Eigen::MatrixXd(o.objective_names.size(), flew ? 1 : 0);
  if (flew) o.front.col(0) = f;
  o.wall_time_s = std::chrono::duration<double>(Clock::now() - start).count();
  o.details = mpc.details;
  o.details["status"] = tuning::ToString(mpc.result.status);
  // g[0] is divergence, the rest the hard goals (normalised value - 1).
  o.details["hard_goal_violation"] = g.size() > 1 ? g.tail(g.size() - 1).cwiseMax(0.0).sum() : 0.0;
  o.details["feasibility"] = FeasibilityJson(mpc.result.metrics);
  return o;
}

// The front's points that fly and meet every hard goal, with their gains.
void KeepUsableFront(const TuneCaseResult& r, int num_links, CaseOutcome& o) {
  std::vector<Eigen::VectorXd> kept, gains;
  for (const auto& s : r.front)
    if (s.flies() && s.meets_hard_goals() && s.objectives.allFinite()) {
      kept.push_back(s.objectives);
      gains.push_back(s.gains);
    }
  o.front = Columns(kept, static_cast<int>(r.objective_names.size()));
  o.gain_names = tuning::PidGains::GainNames(num_links);
  o.front_gains = Columns(gains, r.problem->NumVariables());
}

// NSGA-II through TuneCase, the function under `sera tune`: its run folder
// is <case>/tune, its checkpoint <case>/nsga2.ckpt, resumed when present.
CaseOutcome RunNsga2Case(const StudyCase& c, const fs::path& folder, int threads, const std::atomic<bool>* stop) {
  TuneCaseSettings settings;
  settings.threads = threads;
  settings.checkpoint = (folder / "nsga2.ckpt").string();
  settings.resume = fs::exists(settings.checkpoint);
  settings.stop_requested = stop;
  const TuneCaseResult r = TuneCase(c.config, settings, folder / "tune");
  CaseOutcome o;
  if (r.summary.termination == solvers::TerminationType::kUserRequested) {
    o.status = "interrupted";
    return o;
  }
  o.objective_names = r.objective_names;
  KeepUsableFront(r, c.config.plant.num_links(), o);
  // Counts and time over every session of the run (the history travels in
  // the checkpoint), so a resumed case reports what an uninterrupted one would.
  const auto& h = r.summary.history;
  o.evaluations = h.empty() ? r.summary.evaluations : h.back().evaluations;
  o.diverged = r.diverged_evaluations;
  o.wall_time_s = h.empty() ? r.summary.wall_time_s : h.back().wall_time_s;
  o.resumed = settings.resume;
  o.details = {{"termination", solvers::TerminationTypeName(r.summary.termination)},
               {"generations", r.summary.iterations},
               {"front_rows", r.front.size()},
               {"tune_folder", "tune"}};
  int within = 0;
  for (const auto& s : r.front) {
    const auto w = WorstMetrics(s.evaluation.runs).within_rotor_limits;
    within += s.flies() && w && *w ? 1 : 0;
  }
  o.details["front_rows_within_rotor_limits"] = within;
  if (r.knee >= 0)
    o.details["knee"] = {{"row", r.knee},
                         {"hard_goals_missed", r.front_misses[r.knee]},
                         {"feasibility", FeasibilityJson(WorstMetrics(r.front[r.knee].evaluation.runs))}};
  return o;
}

}  // namespace

Eigen::VectorXd SweepStart(int num_links, double spread, std::uint64_t seed, const Eigen::VectorXd& lower,
                           const Eigen::VectorXd& upper) {
  return GradientTunerStart(num_links, spread, seed, lower, upper);  // the starts of sera compare's seeded tuners
}

CaseOutcome TuningCaseRunner::Run(const Study& study, const StudyCase& c, const fs::path& folder, int threads,
                                  const std::atomic<bool>* stop) {
  const StudyMethod& m = study.methods.at(c.method);
  switch (m.kind) {
    case StudyMethodKind::kNsga2: return RunNsga2Case(c, folder, threads, stop);
    case StudyMethodKind::kNlopt:
    case StudyMethodKind::kIpopt: return RunSweep(m, c, threads);
    case StudyMethodKind::kMpc: return RunMpcCase(c, threads);
  }
  throw std::logic_error("unknown method kind");
}

}  // namespace sera::toolbox
