// Wall time of one 32 s closed-loop simulation of the seed's case (manual set 4)
// for each integrator and setting, with derivative evaluations and the G1
// error against a 100x-finer reference; time per right-hand-side evaluation
// and per controller update. Prints JSON. Run on a quiet machine, one core.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <vector>

#include <nlohmann/json.hpp>

#include "toolbox/simulation_config.h"

using namespace sera;

namespace {

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

struct Setting {
  std::string name;
  tuning::IntegratorKind kind;
  int rk4_steps = 2;
  double rtol = 1e-8;
};

}  // namespace

int main(int argc, char** argv) {
  const int repeats = argc > 1 ? std::max(1, std::atoi(argv[1])) : 15;
  toolbox::SimulationConfig config;
  const int n = config.plant.num_links();

  const std::vector<Setting> settings = {
      {"rk4-1", tuning::IntegratorKind::kRk4, 1},   {"rk4-2", tuning::IntegratorKind::kRk4, 2},
      {"rk4-3", tuning::IntegratorKind::kRk4, 3},   {"rk4-4", tuning::IntegratorKind::kRk4, 4},
      {"rk4-8", tuning::IntegratorKind::kRk4, 8},
      {"cvode-bdf-1e-6", tuning::IntegratorKind::kCvodeBdf, 0, 1e-6},
      {"cvode-bdf-1e-8", tuning::IntegratorKind::kCvodeBdf, 0, 1e-8},
      {"cvode-adams-1e-6", tuning::IntegratorKind::kCvodeAdams, 0, 1e-6},
      {"cvode-adams-1e-8", tuning::IntegratorKind::kCvodeAdams, 0, 1e-8},
  };
  nlohmann::json out;
  out["scenario"] = "seed 5.5, Table 5.1 plant, 32 s at 0.02 s";
  out["reference"] = "rk4 with 400 steps per sample (100x finer than rk4-4)";
  // Gain sets 4 (manual expert set) and 5, 6 (the seed's tuned sets, higher gains).
  for (const std::string gains : {"set4", "set5", "set6"}) {
    auto base = config;
    base.gains = tuning::PidGains::Named(gains, n);
    auto reference_config = base;
    reference_config.simulation.integrator = tuning::IntegratorKind::kRk4;
    reference_config.simulation.rk4.steps_per_interval = 400;
    auto reference_controller = reference_config.MakeController();
    const double g1_reference = reference_config.MakeSimulator().Run(*reference_controller).metrics.g1;
    for (const Setting& s : settings) {
      auto c = base;
      c.simulation.integrator = s.kind;
      if (s.rk4_steps > 0) c.simulation.rk4.steps_per_interval = s.rk4_steps;
      c.simulation.cvode.relative_tolerance = s.rtol;
      c.simulation.cvode.absolute_tolerance = s.rtol * 1e-2;
      const auto simulator = c.MakeSimulator();
      auto controller = c.MakeController();
      std::vector<double> times;
      tuning::SimulationResult result;
      for (int r = 0; r < repeats; ++r) {
        const auto t0 = std::chrono::steady_clock::now();
        result = simulator.Run(*controller);
        times.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
      }
      out["runs"].push_back({{"gains", gains},
                             {"integrator", s.name},
                             {"status", tuning::ToString(result.status)},
                             {"median_wall_time_ms", 1e3 * Median(times)},
                             {"derivative_evaluations", result.derivative_evaluations},
                             {"g1", result.metrics.g1},
                             {"g1_reference", g1_reference},
                             {"g1_relative_error", std::abs(result.metrics.g1 - g1_reference) / g1_reference}});
    }
  }

  // One right-hand-side evaluation and one controller update.
  tuning::PlantDynamics plant(config.plant, config.plant_options);
  Eigen::VectorXd x = plant.InitialState(config.scenario.initial_q, config.scenario.initial_qd), xd(x.size());
  const int evaluations = 200000;
  auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < evaluations; ++i) {
    x[0] += 1e-12;
    plant.Derivative(0.0, x, xd);
  }
  const double rhs_ns = 1e9 * std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / evaluations;
  auto controller = config.MakeController();
  const auto ref = config.scenario.Sample(0.0);
  const Eigen::VectorXd q = config.scenario.initial_q, qd = config.scenario.initial_qd;
  double sink = 0.0;
  t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < evaluations; ++i) sink += controller->Update({i, 0.02 * i, q, qd, ref}).w[0];
  const double update_ns = 1e9 * std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / evaluations;
  out["derivative_evaluation_ns"] = rhs_ns;
  out["controller_update_ns"] = update_ns;
  out["sink"] = sink + xd[0];
  out["links"] = n;
  std::cout << out.dump(2) << "\n";
}
