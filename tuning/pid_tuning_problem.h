#pragma once
// The multi-objective PID auto-tuning problem (5.25): the 3 (6 + n) gains
// [Kp, Ki, Kd] of x, y, z, phi, theta, psi, eta_1..eta_n within LB <= K <= UB,
// objectives G1 (tracking error) and G2 (control rate), optionally the
// overshoot of link 1 (the seed's 3-objective case). Each evaluation is one
// closed-loop simulation. A diverged simulation is not an error: it is a
// constraint violation g = fraction of the run not completed (> 0), so that
// NSGA-II's constraint-domination ranks surviving gain sets first and ranks
// earlier divergence worse.
//
//   PidTuningProblem problem(simulator, nominal_model, controller_options, {});
//   Summary summary = solvers::Nsga2(options).Solve(problem);
//   SimulationResult knee = problem.Simulate(summary.solutions[k].x);

#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

#include "models/aerial_manipulator_parameters.h"
#include "solvers/problem.h"
#include "tuning/cascaded_pid_controller.h"
#include "tuning/closed_loop_simulator.h"

namespace sera::tuning {

enum class TuningObjective { kG1, kG2, kOvershootLink1 };
/// "g1", "g2", "overshoot1_deg".
const char* ObjectiveColumn(TuningObjective objective);
/// "g1,g2" or "g1,g2,overshoot1"; throws std::invalid_argument otherwise.
std::vector<TuningObjective> ParseObjectives(const std::string& text);

struct PidTuningOptions {
  std::vector<TuningObjective> objectives = {TuningObjective::kG1, TuningObjective::kG2};
  /// Per-gain bounds in PidGains::GainNames order; empty: Table 5.2's [0, 50].
  Eigen::VectorXd lower_bounds;
  Eigen::VectorXd upper_bounds;
};

class PidTuningProblem final : public solvers::Problem {
 public:
  /// Throws std::invalid_argument for bounds of the wrong size or with
  /// lower > upper or a negative lower bound.
  PidTuningProblem(ClosedLoopSimulator simulator, models::AerialManipulatorParameters nominal_model,
                   CascadedPidOptions controller_options, PidTuningOptions options);

  std::string Name() const override { return "pid_tuning"; }
  int NumObjectives() const override { return static_cast<int>(options_.objectives.size()); }
  int NumInequalityConstraints() const override { return 1; }
  Eigen::VectorXd LowerBounds() const override { return lower_; }
  Eigen::VectorXd UpperBounds() const override { return upper_; }
  bool Evaluate(solvers::ConstVectorRef x, solvers::VectorRef f, solvers::VectorRef g) const override;

  /// The full simulation behind one evaluation (for reports).
  SimulationResult Simulate(const Eigen::VectorXd& gains) const;
  /// Objectives of a finished simulation, in options().objectives order.
  Eigen::VectorXd Objectives(const SimulationResult& result) const;
  const PidTuningOptions& options() const { return options_; }
  /// Evaluations whose simulation diverged since construction (thread-safe).
  std::int64_t diverged_evaluations() const { return diverged_.load(); }
  const ClosedLoopSimulator& simulator() const { return simulator_; }

 private:
  ClosedLoopSimulator simulator_;
  models::AerialManipulatorParameters nominal_model_;
  CascadedPidOptions controller_options_;
  PidTuningOptions options_;
  Eigen::VectorXd lower_, upper_;
  mutable std::atomic<std::int64_t> diverged_{0};
};

}  // namespace sera::tuning
