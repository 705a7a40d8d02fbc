// The tuning problem as NSGA-II sees it, keeping the evaluation of every
// member of the current population: after the run, the front's metrics come
// from the flights NSGA-II flew, not from flying the front once more.
//
//   RememberedEvaluations remembered(problem);
//   observers.push_back(&remembered);          // forgets what left the population
//   const solvers::Summary s = run.Solve(remembered, observers);
//   const tuning::GoalEvaluation* e = remembered.Find(s.solutions[0].x);  // null: fly it
#pragma once

#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "sera/solvers/nsga2.h"
#include "sera/solvers/wrapped_problem.h"
#include "sera/tuning/pid_tuning_problem.h"

namespace sera::toolbox {

class RememberedEvaluations final : public solvers::WrappedProblem, public solvers::Nsga2Observer {
 public:
  /// problem must outlive this.
  explicit RememberedEvaluations(const tuning::PidTuningProblem& problem)
      : WrappedProblem(problem), problem_(problem) {}

  /// The problem's EvaluateBatch (the same f, g and ok, under this one's
  /// stop flag), keeping each column's evaluation.
  void EvaluateBatch(const Eigen::MatrixXd& x, int num_threads, Eigen::MatrixXd* f, Eigen::MatrixXd* g,
                     std::vector<std::uint8_t>* ok) const override;
  /// Forgets the evaluations of gain sets not in the state's population, so
  /// that at most two populations' (parents and offspring) are kept.
  solvers::ObserverAction OnGeneration(const solvers::Nsga2State& state) override;

  /// The evaluation of exactly these gains, when kept; else null.
  const tuning::GoalEvaluation* Find(const Eigen::VectorXd& gains) const;
  size_t size() const { return kept_.size(); }

 private:
  static std::vector<double> Key(const Eigen::VectorXd& gains) { return {gains.data(), gains.data() + gains.size()}; }
  const tuning::PidTuningProblem& problem_;
  mutable std::map<std::vector<double>, tuning::GoalEvaluation> kept_;  // Solve's thread alone writes it
};

}  // namespace sera::toolbox
