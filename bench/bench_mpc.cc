// MPC per-sample cost on the seed's aerial manipulator: the exact
// linearisation (ceres::Jet), the ZOH discretisation (matrix exponential),
// the condensing and the box-QP solve, timed separately; then a closed-loop
// MPC run of the seed's 5.5 scenario with its per-sample solve time
// (median, p95, max). Then, on the embedded default case (the x500 with rotor
// limits, sera tune's goals), one whole flight per MPC variant: linearised
// every sample or only when an angle moved by 1, 2 or 5 deg, offset-free
// on or off, with a 0.2 kg payload the MPC does not know: the flight's wall
// time, the solve times, tune's objectives and hard-goal verdict, lowest
// altitude and rotor forces. Prints JSON.
// Usage: bench_mpc [seconds of the seed scenario] [variants: all | every,2deg,...]
#include <algorithm>
#include <chrono>
#include <ctime>
#include <cstdlib>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Cholesky>

#include <ceres/ceres.h>
#include <nlohmann/json.hpp>

#include "sera/toolbox/config/simulation_config.h"
#include "sera/toolbox/jobs/compare_mpc.h"
#include "sera/tuning/linear_mpc.h"
#include "sera/tuning/mpc_controller.h"

using namespace sera;
using Clock = std::chrono::steady_clock;

namespace {
double Seconds(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }
double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}
// The same condensed MPC step as a bounded linear least-squares problem for
// Ceres (the candidate): residuals W^(1/2) (A U - b), U boxed.
class LinearResiduals final : public ceres::CostFunction {
 public:
  LinearResiduals(Eigen::MatrixXd a, Eigen::VectorXd b) : a_(std::move(a)), b_(std::move(b)) {
    set_num_residuals(static_cast<int>(a_.rows()));
    mutable_parameter_block_sizes()->push_back(static_cast<int>(a_.cols()));
  }
  bool Evaluate(double const* const* x, double* residuals, double** jacobians) const override {
    const Eigen::Map<const Eigen::VectorXd> u(x[0], a_.cols());
    Eigen::Map<Eigen::VectorXd>(residuals, a_.rows()) = a_ * u - b_;
    if (jacobians && jacobians[0])
      Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(jacobians[0], a_.rows(), a_.cols()) = a_;
    return true;
  }

 private:
  Eigen::MatrixXd a_;
  Eigen::VectorXd b_;
};

// One flight of the default case per MPC variant (see the header).
nlohmann::json DefaultCaseVariants(const std::string& which) {
  struct Variant {
    std::string name;
    double relinearise_deg;
    bool offset_free;
    double payload_kg;
  };
  const std::vector<Variant> variants = {{"every_sample", 0.0, true, 0.0},  {"every_sample_no_offset_free", 0.0, false, 0.0},
                                         {"relinearise_1deg", 1.0, true, 0.0}, {"relinearise_2deg", 2.0, true, 0.0},
                                         {"relinearise_5deg", 5.0, true, 0.0}, {"every_sample_payload", 0.0, true, 0.2},
                                         {"every_sample_payload_no_offset_free", 0.0, false, 0.2},
                                         {"relinearise_2deg_payload", 2.0, true, 0.2}};
  nlohmann::json out = nlohmann::json::array();
  for (const Variant& v : variants) {
    if (which != "all" && which.find(v.name) == std::string::npos) continue;
    toolbox::SimulationConfig c = toolbox::DefaultSimulationConfig();
    toolbox::ApplyArmOverrides(c, std::nullopt, std::nullopt, v.payload_kg);
    c.mpc.options.relinearise_rad = v.relinearise_deg * 3.14159265358979323846 / 180.0;
    c.mpc.options.offset_free = v.offset_free;
    const auto t0 = Clock::now();
    const std::clock_t cpu0 = std::clock();
    const toolbox::MethodOutcome o = toolbox::RunMpcMethod({c, "", 1, 1, false, std::nullopt});
    const double cpu = static_cast<double>(std::clock() - cpu0) / CLOCKS_PER_SEC;
    const double wall = Seconds(t0, Clock::now());
    const auto& m = o.result.metrics;
    const auto& t = o.result.trajectory;
    nlohmann::json j = {{"variant", v.name},
                        {"payload_kg", v.payload_kg},
                        {"status", tuning::ToString(o.result.status)},
                        {"flight_wall_time_s", wall},
                        {"flight_cpu_time_s", cpu},  // the process's CPU time: robust to a loaded machine
                        {"linearisations", o.details["linearisations"]},
                        {"real_time", o.details["real_time"]},
                        {"goals", o.details["goals"]},
                        {"min_altitude_m", m.min_altitude_m ? nlohmann::json(*m.min_altitude_m) : nlohmann::json(nullptr)},
                        {"max_position_deviation_m", m.max_position_deviation_m ? nlohmann::json(*m.max_position_deviation_m) : nlohmann::json(nullptr)}};
    if (t.size() > 0) {
      j["rotor_force_min_n"] = t.rotor_forces.topRows(t.size()).minCoeff();
      j["rotor_force_max_n"] = t.rotor_forces.topRows(t.size()).maxCoeff();
      // The largest position error over the last 2 s, on the circle.
      const int last = static_cast<int>(t.size()) - 1;
      double worst = 0.0;
      for (int k = std::max(0, last - 100); k <= last; ++k)
        worst = std::max(worst, (t.q.row(k).head<3>() - t.reference.row(k).head<3>()).norm());
      j["max_position_error_last_2s_m"] = worst;
    }
    out.push_back(j);
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  const double duration = argc > 1 ? std::atof(argv[1]) : 32.0;
  const std::string variants = argc > 2 ? argv[2] : "";
  if (!variants.empty() && duration <= 0.0) {
    std::cout << nlohmann::json{{"default_case", DefaultCaseVariants(variants)}}.dump(2) << "\n";
    return 0;
  }
  toolbox::SimulationConfig config;
  config.scenario.duration_s = duration;
  const tuning::LinearizedModel model(config.nominal_model);
  Eigen::VectorXd x0(18);
  x0 << config.scenario.initial_q, config.scenario.initial_qd;
  const models::AerialManipulator<double> plant(config.nominal_model);
  const Eigen::VectorXd u0 = model.WrenchToInputs(plant.HoverInput(models::VectorQ<double>(config.scenario.initial_q)));
  const int repeats = 200;
  std::vector<double> linearise, discretise, solve;
  nlohmann::json qp_candidates;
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
  // Candidate 2: Ceres on the same QP written as least squares, H = A^T A,
  // g = -A^T b (Cholesky factor of H as A), bounds on the parameter block.
  std::vector<double> ceres_times;
  double qp_objective_gap = 0.0;
  {
    Eigen::MatrixXd h(70, 70);
    Eigen::VectorXd g(70);
    // A realistic MPC Hessian: rebuild one from the step above with a known box.
    const Eigen::VectorXd lower = Eigen::VectorXd::Constant(70, -1.0), upper = Eigen::VectorXd::Constant(70, 1.0);
    Eigen::MatrixXd m = Eigen::MatrixXd::Random(250, 70);
    h = m.transpose() * m + 1e-3 * Eigen::MatrixXd::Identity(70, 70);
    g = 10 * Eigen::VectorXd::Random(70);
    const Eigen::LLT<Eigen::MatrixXd> llt(h);
    const Eigen::MatrixXd a = llt.matrixU();
    const Eigen::VectorXd b = -llt.matrixL().solve(g);
    const solvers::BoxQpResult reference = solvers::SolveBoxQp(h, g, lower, upper, {});
    std::vector<double> ours;
    for (int r = 0; r < 50; ++r) {
      auto t0 = Clock::now();
      solvers::SolveBoxQp(h, g, lower, upper, {});
      ours.push_back(Seconds(t0, Clock::now()));
      std::vector<double> u(70, 0.0);
      ceres::Problem problem;
      problem.AddResidualBlock(new LinearResiduals(a, b), nullptr, u.data());
      for (int i = 0; i < 70; ++i) {
        problem.SetParameterLowerBound(u.data(), i, lower[i]);
        problem.SetParameterUpperBound(u.data(), i, upper[i]);
      }
      ceres::Solver::Options options;
      options.linear_solver_type = ceres::DENSE_QR;
      options.function_tolerance = 1e-12;
      options.gradient_tolerance = 1e-10;
      options.max_num_iterations = 200;
      ceres::Solver::Summary summary;
      t0 = Clock::now();
      ceres::Solve(options, &problem, &summary);
      ceres_times.push_back(Seconds(t0, Clock::now()));
      const Eigen::Map<const Eigen::VectorXd> uc(u.data(), 70);
      qp_objective_gap = (0.5 * uc.dot(h * uc) + g.dot(uc)) - reference.objective;
    }
    nlohmann::json candidates;
    candidates["problem"] = "dense 70-variable box-constrained QP (random SPD Hessian from 250 x 70 rows, box [-1, 1])";
    candidates["projected_newton_median_ms"] = 1e3 * Median(ours);
    candidates["ceres_bounded_least_squares_median_ms"] = 1e3 * Median(ceres_times);
    candidates["ceres_objective_minus_projected_newton"] = qp_objective_gap;
    candidates["ipopt_reference"] = "the issue measured Ipopt 3.11 at a median 9 ms on such a QP on this machine";
    qp_candidates = candidates;
  }
  nlohmann::json out;
  out["qp_solver_candidates"] = qp_candidates;
  out["median_linearise_ms"] = 1e3 * Median(linearise);
  out["median_discretise_ms_excluding_linearise"] = 1e3 * Median(discretise);
  out["median_condense_and_qp_ms"] = 1e3 * Median(solve);

  const auto simulator = config.MakeSimulator();
  tuning::MpcController mpc(config.nominal_model, config.scenario, config.controller_options.rotor_band,
                           config.controller_options.allocation, {});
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
  if (!variants.empty()) out["default_case"] = DefaultCaseVariants(variants);
  std::cout << out.dump(2) << "\n";
}
