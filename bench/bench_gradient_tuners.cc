// Gradient and single-objective tuners against NSGA-II at equal simulation
// budgets on the seed's case (Table 5.1 plant, §5.5 scenario, 32 s, gains in
// [0, 50]). Prints JSON:
//  - weighted_sum: NLopt BOBYQA (derivative-free), NLopt SLSQP and Ipopt
//    (central-difference gradients, 2n = 54 simulations each) minimising
//    F = 0.5 G1/G1(set 4) + 0.5 G2/G2(set 4) from set 4 with B simulations,
//    and the best F on NSGA-II's final front after (about) B simulations;
//    simulations, wall time, final F, G1, G2 each;
//  - fronts: the ε-constraint sweeps (SLSQP, Ipopt; 2 anchors + 4 ε) with B
//    simulations, their hypervolume against simulations, and NSGA-II's
//    hypervolume per generation; reference point 10 x set 4's (G1, G2), as
//    `sera tune` reports it; and the simulations NSGA-II needed to reach each
//    sweep's final hypervolume (null when it did not within B).
// Usage: bench_gradient_tuners [B] [threads]   (defaults 1020 = 60 x 17, 2)
#include <chrono>
#include <cstdlib>
#include <iostream>
#include <string>

#include <nlohmann/json.hpp>

#include "sera/solvers/indicators.h"
#include "sera/solvers/ipopt_solver.h"
#include "sera/solvers/nlopt_solver.h"
#include "sera/solvers/nsga2.h"
#include "sera/toolbox/config/simulation_config.h"
#include "sera/tuning/epsilon_sweep.h"
#include "sera/tuning/pid_gains.h"
#include "sera/tuning/pid_tuning_problem.h"
#include "sera/tuning/scalarized_tuning_problem.h"

using namespace sera;

namespace {

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

nlohmann::json FrontJson(const Eigen::MatrixXd& front) {
  nlohmann::json points = nlohmann::json::array();
  for (Eigen::Index j = 0; j < front.cols(); ++j) points.push_back({front(0, j), front(1, j)});
  return points;
}

}  // namespace

int main(int argc, char** argv) {
  const std::int64_t budget = argc > 1 ? std::max(120L, std::atol(argv[1])) : 1020;
  const int threads = argc > 2 ? std::max(1, std::atoi(argv[2])) : 2;
  toolbox::SimulationConfig config;
  const tuning::PidTuningProblem tuning(config.MakeSimulator(), config.nominal_model,
                                        config.controller_options, {});
  const int num_links = tuning.simulator().plant().num_links();
  const Eigen::VectorXd set4 = tuning::PidGains::Named("set4", num_links).ToVector();
  const tuning::ObjectiveScales scales = tuning::ObjectiveScales::FromManualSet4(tuning);
  tuning::WeightedSumTuningOptions ws_options;
  ws_options.scales = scales;
  const tuning::WeightedSumTuningProblem weighted(tuning, ws_options);
  auto weighted_value = [&](double g1, double g2) { return 0.5 * g1 / scales.g1 + 0.5 * g2 / scales.g2; };
  const Eigen::Vector2d reference(10.0 * scales.g1, 10.0 * scales.g2);

  nlohmann::json out;
  out["case"] = "seed default: Table 5.1 plant, 5.5 scenario (32 s), gains in [0, 50], start and scales: set 4";
  out["simulation_budget"] = budget;
  out["threads"] = threads;
  out["set4"] = {{"g1", scales.g1}, {"g2", scales.g2}};
  out["weighted_sum_definition"] = "F = 0.5 G1/G1(set4) + 0.5 G2/G2(set4); diverged: 10 (1 + fraction not completed)";
  out["gradients"] = "central differences, relative step 6.06e-6, 54 extra simulations per gradient";
  out["ipopt_options"] = "tuning::TuningIpoptOptions(): mu_strategy monotone, mu_init 1e-3, nlp_scaling_method none";
  out["hypervolume_reference"] = {reference[0], reference[1]};

  // --- weighted sum, single-objective tuners
  solvers::FiniteDifferenceOptions fd;
  fd.num_threads = threads;
  auto record = [&](const std::string& name, const solvers::Summary& s, double wall) {
    nlohmann::json row = {{"method", name},
                          {"termination", solvers::TerminationTypeName(s.termination)},
                          {"message", s.message},
                          {"simulations", s.evaluations},
                          {"iterations", s.iterations},
                          {"wall_time_s", wall}};
    if (!s.solutions.empty()) {
      const tuning::SimulationResult r = tuning.Simulate(s.solutions[0].x);
      row["final_f"] = s.solutions[0].f[0];
      row["g1"] = r.metrics.g1;
      row["g2"] = r.metrics.g2;
      row["flies"] = r.status == tuning::SimulationStatus::kCompleted;
    }
    out["weighted_sum"].push_back(row);
    std::cerr << name << ": " << s.BriefReport() << "\n";
  };
  {
    solvers::NloptOptions o;
    o.algorithm = "BOBYQA";
    o.initial_point = set4;
    o.max_evaluations = budget;
    const auto t0 = std::chrono::steady_clock::now();
    const solvers::Summary s = solvers::NloptSolver(o).Solve(weighted);
    record("nlopt_bobyqa", s, Seconds(t0));
  }
  {
    solvers::NloptOptions o;
    o.algorithm = "SLSQP";
    o.initial_point = set4;
    o.max_evaluations = budget;
    o.finite_difference = fd;
    const auto t0 = std::chrono::steady_clock::now();
    const solvers::Summary s = solvers::NloptSolver(o).Solve(weighted);
    record("nlopt_slsqp", s, Seconds(t0));
  }
  {
    solvers::IpoptOptions o = tuning::TuningIpoptOptions();
    o.initial_point = set4;
    o.max_evaluations = budget;
    o.finite_difference = fd;
    const auto t0 = std::chrono::steady_clock::now();
    const solvers::Summary s = solvers::IpoptSolver(o).Solve(weighted);
    record("ipopt", s, Seconds(t0));
  }

  // --- NSGA-II with the same budget (Table 5.2 population, whole generations)
  solvers::Nsga2Options nsga2;
  nsga2.population_size = 60;
  nsga2.generations = static_cast<int>(budget / 60) - 1;
  nsga2.num_threads = threads;
  nsga2.hypervolume_reference = reference;
  const auto t_nsga = std::chrono::steady_clock::now();
  const solvers::Summary ns = solvers::Nsga2(nsga2).Solve(tuning);
  const double nsga_wall = Seconds(t_nsga);
  std::cerr << "nsga2: " << ns.BriefReport() << "\n";
  Eigen::MatrixXd nsga_front(2, static_cast<Eigen::Index>(ns.solutions.size()));
  double best_f = std::numeric_limits<double>::infinity();
  nlohmann::json best_point;
  for (std::size_t k = 0; k < ns.solutions.size(); ++k) {
    nsga_front.col(static_cast<Eigen::Index>(k)) = ns.solutions[k].f;
    if (!ns.solutions[k].feasible()) continue;
    const double f = weighted_value(ns.solutions[k].f[0], ns.solutions[k].f[1]);
    if (f < best_f) {
      best_f = f;
      best_point = {{"g1", ns.solutions[k].f[0]}, {"g2", ns.solutions[k].f[1]}};
    }
  }
  out["weighted_sum"].push_back({{"method", "nsga2 (best F on its final front)"},
                                 {"simulations", ns.evaluations},
                                 {"generations", ns.iterations},
                                 {"wall_time_s", nsga_wall},
                                 {"final_f", best_f},
                                 {"g1", best_point.value("g1", 0.0)},
                                 {"g2", best_point.value("g2", 0.0)}});
  nlohmann::json nsga_curve = nlohmann::json::array();
  for (const auto& h : ns.history) nsga_curve.push_back({{"simulations", h.evaluations}, {"hypervolume", h.hypervolume}});
  out["fronts"]["nsga2"] = {{"simulations", ns.evaluations},
                            {"wall_time_s", nsga_wall},
                            {"hypervolume", solvers::Hypervolume(nsga_front, reference)},
                            {"front_size", ns.solutions.size()},
                            {"hypervolume_by_simulations", nsga_curve}};

  // --- ε sweeps with the same budget
  tuning::EpsilonSweepOptions sweep;
  sweep.scales = scales;
  sweep.num_epsilons = 4;
  sweep.simulation_budget = budget;
  sweep.initial_point = set4;
  solvers::NloptOptions slsqp;
  slsqp.algorithm = "SLSQP";
  slsqp.finite_difference = fd;
  solvers::IpoptOptions ipopt = tuning::TuningIpoptOptions();
  ipopt.finite_difference = fd;
  const std::pair<std::string, tuning::ScalarSolverFactory> sweeps[] = {
      {"nlopt_slsqp", tuning::NloptSolverFactory(slsqp)}, {"ipopt", tuning::IpoptSolverFactory(ipopt)}};
  for (const auto& [name, factory] : sweeps) {
    const tuning::EpsilonSweepResult r = tuning::RunEpsilonSweep(tuning, factory, sweep);
    const double hv = solvers::Hypervolume(r.front, reference);
    nlohmann::json curve = nlohmann::json::array();
    nlohmann::json solves = nlohmann::json::array();
    for (std::size_t k = 1; k <= r.points.size(); ++k) {
      const auto& p = r.points[k - 1];
      curve.push_back({{"simulations", p.simulations_after},
                       {"hypervolume", solvers::Hypervolume(r.FrontAfter(k), reference)}});
      solves.push_back({{"role", p.role},
                        {"epsilon_g2", p.epsilon_g2},
                        {"g1", p.g1},
                        {"g2", p.g2},
                        {"flies", p.flew},
                        {"termination", solvers::TerminationTypeName(p.summary.termination)},
                        {"simulations", p.summary.evaluations}});
    }
    // NSGA-II's simulations to the sweep's hypervolume (its history is per generation).
    nlohmann::json nsga_to_match = nullptr;
    for (const auto& h : ns.history) {
      if (h.hypervolume >= hv) {
        nsga_to_match = h.evaluations;
        break;
      }
    }
    out["fronts"]["epsilon_sweep_" + name] = {{"simulations", r.simulations},
                                              {"wall_time_s", r.wall_time_s},
                                              {"hypervolume", hv},
                                              {"front", FrontJson(r.front)},
                                              {"note", r.note},
                                              {"solves", solves},
                                              {"hypervolume_by_simulations", curve},
                                              {"nsga2_simulations_to_this_hypervolume", nsga_to_match}};
    std::cerr << "sweep " << name << ": " << r.simulations << " simulations, hv " << hv << ", "
              << r.wall_time_s << " s\n";
  }
  out["fronts"]["nsga2"]["front"] = FrontJson(nsga_front);
  std::cout << out.dump(2) << "\n";
}
