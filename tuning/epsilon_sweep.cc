#include "sera/tuning/epsilon_sweep.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <sstream>
#include <stdexcept>

#include "sera/solvers/indicators.h"
#include "sera/tuning/pid_gains.h"

namespace sera::tuning {
namespace {

// The non-dominated (G1, G2) of the flying points among the first k, sorted
// by G1, duplicates dropped; indices into points.
std::vector<std::size_t> FrontIndices(const std::vector<EpsilonSweepPoint>& points, std::size_t k) {
  std::vector<std::size_t> flying;
  for (std::size_t i = 0; i < std::min(k, points.size()); ++i) {
    if (points[i].flew && points[i].meets_hard_goals) flying.push_back(i);
  }
  Eigen::MatrixXd f(2, static_cast<Eigen::Index>(flying.size()));
  for (std::size_t j = 0; j < flying.size(); ++j) {
    f(0, static_cast<Eigen::Index>(j)) = points[flying[j]].g1;
    f(1, static_cast<Eigen::Index>(j)) = points[flying[j]].g2;
  }
  std::vector<std::size_t> front;
  for (int j : solvers::NonDominatedIndices(f)) front.push_back(flying[j]);
  std::stable_sort(front.begin(), front.end(), [&](std::size_t a, std::size_t b) {
    return points[a].g1 < points[b].g1 || (points[a].g1 == points[b].g1 && points[a].g2 < points[b].g2);
  });
  front.erase(std::unique(front.begin(), front.end(),
                          [&](std::size_t a, std::size_t b) {
                            return points[a].g1 == points[b].g1 && points[a].g2 == points[b].g2;
                          }),
              front.end());
  return front;
}

}  // namespace

ScalarSolverFactory NloptSolverFactory(solvers::NloptOptions options) {
  return [options](const Eigen::VectorXd& initial_point, std::int64_t max_evaluations) {
    solvers::NloptOptions o = options;
    o.initial_point = initial_point;
    o.max_evaluations = max_evaluations;
    return std::unique_ptr<solvers::Solver>(std::make_unique<solvers::NloptSolver>(std::move(o)));
  };
}

ScalarSolverFactory IpoptSolverFactory(solvers::IpoptOptions options) {
  return [options](const Eigen::VectorXd& initial_point, std::int64_t max_evaluations) {
    solvers::IpoptOptions o = options;
    o.initial_point = initial_point;
    o.max_evaluations = max_evaluations;
    return std::unique_ptr<solvers::Solver>(std::make_unique<solvers::IpoptSolver>(std::move(o)));
  };
}

solvers::IpoptOptions TuningIpoptOptions() {
  solvers::IpoptOptions options;
  options.ipopt_options["mu_strategy"] = "monotone";
  options.ipopt_options["mu_init"] = "1e-3";
  options.ipopt_options["nlp_scaling_method"] = "none";
  return options;
}

bool EpsilonSweepOptions::IsValid(std::string* why) const {
  std::ostringstream out;
  if (num_epsilons < 1 || num_epsilons > 1000) {
    out << "num_epsilons: expected a value in [1, 1000], got " << num_epsilons;
  } else if (simulation_budget < 2 * (static_cast<std::int64_t>(num_epsilons) + 2)) {
    out << "simulation_budget: expected at least 2 (num_epsilons + 2) = " << 2 * (num_epsilons + 2)
        << " simulations, got " << simulation_budget;
  } else if (std::string scale_why; !scales.IsValid(&scale_why)) {
    out << scale_why;
  } else if (!(divergence_penalty > 0.0 && std::isfinite(divergence_penalty))) {
    out << "divergence_penalty: expected a finite value > 0, got " << divergence_penalty;
  }
  if (out.str().empty()) return true;
  if (why != nullptr) *why = out.str();
  return false;
}

Eigen::MatrixXd EpsilonSweepResult::FrontAfter(std::size_t k) const {
  const std::vector<std::size_t> indices = FrontIndices(points, k);
  Eigen::MatrixXd f(2, static_cast<Eigen::Index>(indices.size()));
  for (std::size_t j = 0; j < indices.size(); ++j) {
    f(0, static_cast<Eigen::Index>(j)) = points[indices[j]].g1;
    f(1, static_cast<Eigen::Index>(j)) = points[indices[j]].g2;
  }
  return f;
}

EpsilonSweepResult RunEpsilonSweep(const PidTuningProblem& tuning, const ScalarSolverFactory& factory,
                                   const EpsilonSweepOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("epsilon sweep: " + why);
  if (!factory) throw std::invalid_argument("epsilon sweep: no solver factory given");
  const int n = tuning.NumVariables();
  Eigen::VectorXd start = options.initial_point;
  if (start.size() == 0) start = PidGains::Named("set4", tuning.simulator().plant().num_links()).ToVector();
  if (start.size() != n) {
    throw std::invalid_argument("epsilon sweep: initial_point: expected " + std::to_string(n) +
                                " values, got " + std::to_string(start.size()));
  }
  const Eigen::VectorXd lower = tuning.LowerBounds(), upper = tuning.UpperBounds();
  for (int i = 0; i < n; ++i) {
    if (!(start[i] >= lower[i] && start[i] <= upper[i])) {
      throw std::invalid_argument("epsilon sweep: initial_point[" + std::to_string(i) + "] = " +
                                  std::to_string(start[i]) + " is outside its bounds");
    }
  }
  const std::pair<int, int> objectives = ScalarisedObjectives(tuning);
  const auto t0 = std::chrono::steady_clock::now();
  EpsilonSweepResult result;
  const int total_solves = options.num_epsilons + 2;
  int solves_left = total_solves;

  // One solve: the solver gets an equal share of what is left, minus the one
  // simulation that scores its result.
  auto solve = [&](const solvers::Problem& problem, const Eigen::VectorXd& from, const std::string& role,
                   double epsilon) -> const EpsilonSweepPoint& {
    const std::int64_t left = options.simulation_budget - result.simulations;
    const std::int64_t share = std::max<std::int64_t>(2, left / solves_left) - 1;
    --solves_left;
    EpsilonSweepPoint point;
    point.role = role;
    point.epsilon_g2 = epsilon;
    const std::unique_ptr<solvers::Solver> solver = factory(from, share);
    point.summary = solver->Solve(problem);
    result.simulations += point.summary.evaluations;
    if (!point.summary.solutions.empty()) {
      point.gains = point.summary.solutions[0].x;
      // Scored as the tuning problem scores it (its two objectives, its hard goals).
      const GoalEvaluation flown = tuning.EvaluateGoals(point.gains);
      ++result.simulations;
      Eigen::VectorXd f(tuning.NumObjectives()), g(tuning.NumInequalityConstraints());
      tuning.Score(flown, f, g);
      point.flew = !flown.diverged;
      point.meets_hard_goals = point.flew && (g.array() <= 0.0).all();
      point.g1 = flown.goal_values[tuning.objective_goals()[objectives.first]];
      point.g2 = flown.goal_values[tuning.objective_goals()[objectives.second]];
    }
    point.simulations_after = result.simulations;
    result.points.push_back(std::move(point));
    return result.points.back();
  };

  WeightedSumTuningOptions anchor;
  anchor.scales = options.scales;
  anchor.divergence_penalty = options.divergence_penalty;
  anchor.weight_g1 = 1.0;
  anchor.weight_g2 = 0.0;
  const WeightedSumTuningProblem min_g1(tuning, anchor);
  const EpsilonSweepPoint a = solve(min_g1, start, "min_g1", 0.0);
  anchor.weight_g1 = 0.0;
  anchor.weight_g2 = 1.0;
  const WeightedSumTuningProblem min_g2(tuning, anchor);
  // From the first anchor: every solver keeps the best point it evaluated,
  // its start included, so G2_b <= G2_a and the range of ε is never inverted
  // (from set 4 a budget-starved gradient solve can end above G2_a).
  const EpsilonSweepPoint b = solve(min_g2, a.gains.size() == n ? a.gains : start, "min_g2", 0.0);

  if (!a.flew || !b.flew) {
    const EpsilonSweepPoint& failed = a.flew ? b : a;
    result.note = "the " + failed.role + " anchor " +
                  (failed.gains.size() == 0 ? std::string("returned no point") : std::string("diverges")) +
                  " (" + failed.summary.message + "); no epsilon solves";
  } else if (!(b.g2 < a.g2)) {
    std::ostringstream note;
    note << "the min_g2 anchor's G2 (" << b.g2 << ") is not below the min_g1 anchor's (" << a.g2
         << "): no range of epsilon to sweep";
    result.note = note.str();
  } else {
    Eigen::VectorXd from = a.gains;
    for (int k = options.num_epsilons; k >= 1; --k) {
      EpsilonConstraintTuningOptions ec;
      ec.scales = options.scales;
      ec.divergence_penalty = options.divergence_penalty;
      ec.epsilon_g2 = b.g2 * std::pow(a.g2 / b.g2, static_cast<double>(k) / (options.num_epsilons + 1));
      const EpsilonConstraintTuningProblem problem(tuning, ec);
      const EpsilonSweepPoint& p = solve(problem, from, "epsilon", ec.epsilon_g2);
      if (p.gains.size() == n) from = p.gains;
    }
  }

  for (std::size_t i : FrontIndices(result.points, result.points.size())) result.front_gains.push_back(result.points[i].gains);
  result.front = result.FrontAfter(result.points.size());
  result.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

}  // namespace sera::tuning
