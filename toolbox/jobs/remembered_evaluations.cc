#include "sera/toolbox/jobs/remembered_evaluations.h"

#include <set>

namespace sera::toolbox {

void RememberedEvaluations::EvaluateBatch(const Eigen::MatrixXd& x, int num_threads, Eigen::MatrixXd* f,
                                          Eigen::MatrixXd* g, std::vector<std::uint8_t>* ok) const {
  const PassStopFlag pass(*this);
  std::vector<tuning::GoalEvaluation> evaluations;
  problem_.EvaluateBatch(x, num_threads, f, g, ok, &evaluations);
  for (Eigen::Index k = 0; k < x.cols(); ++k) kept_[Key(x.col(k))] = std::move(evaluations[k]);
}

solvers::ObserverAction RememberedEvaluations::OnGeneration(const solvers::Nsga2State& state) {
  std::set<std::vector<double>> members;
  for (Eigen::Index k = 0; k < state.x.cols(); ++k) members.insert(Key(state.x.col(k)));
  for (auto it = kept_.begin(); it != kept_.end();) it = members.count(it->first) ? std::next(it) : kept_.erase(it);
  return solvers::ObserverAction::kContinue;
}

const tuning::GoalEvaluation* RememberedEvaluations::Find(const Eigen::VectorXd& gains) const {
  const auto it = kept_.find(Key(gains));
  return it == kept_.end() ? nullptr : &it->second;
}

}  // namespace sera::toolbox
