#pragma once
// The MPC's weights as a tuning problem on `sera tune`'s goals, the fair
// counterpart of tuning PID gains: the variables are log10 of the positive
// weights of MpcWeights (MpcWeightNames order, the zero ones stay zero),
// each within +- `decades` of the configured weight; an evaluation flies the
// MPC with those weights on every plant case of a PidTuningProblem and
// scores the flights with that problem's goals (PidTuningProblem::Combine
// and Score): the same soft goals as objectives, the same hard goals as
// constraints, the worst case over the same plants, scenarios and noise
// realisations. Loop goals (margins, poles) are properties of PID gains and
// are not scored here (they read as met). The MPC flies with the rotor band
// and allocation of the problem's controller options, as the PID does.
//
//   const PidTuningProblem goals = toolbox::MakeTuningProblem(config);
//   MpcTuningProblem problem(goals, MpcOptions{}, 2.0);
//   Summary s = solvers::Nsga2(options).Solve(problem);
//   MpcOptions tuned = problem.OptionsAt(s.solutions[k].x);

#include <vector>

#include "sera/solvers/problem.h"
#include "sera/tuning/mpc_controller.h"
#include "sera/tuning/pid_tuning_problem.h"

namespace sera::tuning {

class MpcTuningProblem final : public solvers::Problem {
 public:
  /// `goals` is not owned and must outlive this. decades > 0. Throws
  /// std::invalid_argument for invalid options, decades <= 0 or no positive weight.
  MpcTuningProblem(const PidTuningProblem& goals, MpcOptions configured, double decades);

  std::string Name() const override { return "mpc_tuning"; }
  int NumObjectives() const override { return goals_.NumObjectives(); }
  int NumInequalityConstraints() const override { return goals_.NumInequalityConstraints(); }
  Eigen::VectorXd LowerBounds() const override { return centre_.array() - decades_; }
  Eigen::VectorXd UpperBounds() const override { return centre_.array() + decades_; }
  bool Evaluate(solvers::ConstVectorRef x, solvers::VectorRef f, solvers::VectorRef g) const override;

  /// The options with the weights of x.
  MpcOptions OptionsAt(const Eigen::VectorXd& x) const;
  /// The configured weights as variables (the centre of the box).
  const Eigen::VectorXd& configured() const { return centre_; }
  /// The names of the tuned weights, in variable order.
  std::vector<std::string> VariableNames() const;
  /// Every plant case flown with the options of x (metrics only).
  std::vector<SimulationResult> Fly(const Eigen::VectorXd& x) const;

 private:
  const PidTuningProblem& goals_;
  MpcOptions configured_;
  double decades_;
  std::vector<int> tuned_;  // indices into MpcWeightNames
  Eigen::VectorXd centre_;
};

}  // namespace sera::tuning
