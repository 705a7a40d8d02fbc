// MPC per-sample cost on the seed's aerial manipulator: the exact
// linearisation (ceres::Jet), the ZOH discretisation (matrix exponential),
// the condensing and the box-QP solve, timed separately; then a closed-loop
// MPC run of the seed's 5.5 scenario with its per-sample solve time
// (median, p95, max). Prints JSON. Usage: bench_mpc [seconds of scenario]
#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <iostream>
#include <vector>

#include <nlohmann/json.hpp>

#include "toolbox/simulation_config.h"
#include "tuning/linear_mpc.h"
#include "tuning/mpc_controller.h"

using namespace sera;
using Clock = std::chrono::steady_clock;

namespace {
double Seconds(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }
double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}
}  // namespace

int main(int argc, char** argv) {
  const double duration = argc > 1 ? std::atof(argv[1]) : 32.0;
  toolbox::SimulationConfig config;
  config.scenario.duration_s = duration;
  const tuning::LinearizedModel model(config.nominal_model);
  Eigen::VectorXd x0(18);
  x0 << config.scenario.initial_q, config.scenario.initial_qd;
  const models::AerialManipulator<double> plant(config.nominal_model);
  const Eigen::VectorXd u0 = model.WrenchToInputs(plant.HoverInput(models::VectorQ<double>(config.scenario.initial_q)));
  const int repeats = 200;
  std::vector<double> linearise, discretise, solve;
  tuning::DiscreteAffineModel d;
  for (int r = 0; r < repeats; ++r) {
    auto t0 = Clock::now();
    const auto lin = model.Linearize(x0, u0);
    auto t1 = Clock::now();
    d = model.Discretise(x0, u0, 0.02);
    auto t2 = Clock::now();
    linearise.push_back(Seconds(t0, t1));
    discretise.push_back(Seconds(t1, t2) - Seconds(t0, t1));
    (void)lin;
  }
  Eigen::MatrixXd refs = Eigen::MatrixXd::Zero(10, 18);
  for (int i = 0; i < 10; ++i) refs.row(i) = x0.transpose();
  for (int r = 0; r < repeats; ++r) {
    auto t0 = Clock::now();
    tuning::SolveLinearMpc(d, x0, u0, refs, Eigen::VectorXd::Ones(18), Eigen::VectorXd::Ones(7),
                           Eigen::VectorXd::Constant(7, -1e6), Eigen::VectorXd::Constant(7, 1e6), 10, {}, {});
    solve.push_back(Seconds(t0, Clock::now()));
  }
  nlohmann::json out;
  out["median_linearise_ms"] = 1e3 * Median(linearise);
  out["median_discretise_ms_excluding_linearise"] = 1e3 * Median(discretise);
  out["median_condense_and_qp_ms"] = 1e3 * Median(solve);

  const auto simulator = config.MakeSimulator();
  tuning::MpcController mpc(config.nominal_model, config.scenario, config.plant_options.rotor_limits, {});
  const auto t0 = Clock::now();
  const auto result = simulator.Run(mpc);
  out["closed_loop"] = {{"scenario_s", duration},
                        {"status", tuning::ToString(result.status)},
                        {"diverged_at_s", result.diverged_at_s ? nlohmann::json(*result.diverged_at_s) : nlohmann::json(nullptr)},
                        {"divergence_reason", result.divergence_reason},
                        {"overshoot_deg", result.metrics.overshoot_deg},
                        {"max_position_deviation_m", result.metrics.max_position_deviation_m ? nlohmann::json(*result.metrics.max_position_deviation_m) : nlohmann::json(nullptr)},
                        {"wall_time_s", Seconds(t0, Clock::now())},
                        {"median_solve_ms", 1e3 * mpc.statistics().Median()},
                        {"p95_solve_ms", 1e3 * mpc.statistics().Percentile(0.95)},
                        {"max_solve_ms", 1e3 * mpc.statistics().Max()},
                        {"failed_samples", mpc.statistics().failed_samples},
                        {"g1", result.metrics.g1},
                        {"g2", result.metrics.g2}};
  std::cout << out.dump(2) << "\n";
}
