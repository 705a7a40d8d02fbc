#include "sera/solvers/single_objective_recorder.h"

#include <limits>
#include <sstream>
#include <utility>

namespace sera::solvers {
namespace {
constexpr std::size_t kRecentPoints = 16;
}  // namespace

SingleObjectiveRecorder::SingleObjectiveRecorder(const Problem& problem, Settings settings)
    : problem_(problem),
      settings_(settings),
      exact_gradient_(dynamic_cast<const GradientProblem*>(&problem) != nullptr),
      start_(std::chrono::steady_clock::now()),
      lower_(problem.LowerBounds()),
      upper_(problem.UpperBounds()) {}

void SingleObjectiveRecorder::SetException(std::exception_ptr error) {
  if (!exception_) exception_ = std::move(error);
  stop_ = CallbackStop::kException;
}

void SingleObjectiveRecorder::SetBudgetStop() {
  if (stop_ == CallbackStop::kNone) stop_ = CallbackStop::kEvaluationBudget;
}

bool SingleObjectiveRecorder::CheckLimits() {
  if (stop_ != CallbackStop::kNone) return false;
  if (settings_.stop_requested != nullptr && settings_.stop_requested->load()) {
    stop_ = CallbackStop::kUserRequested;
  } else if (settings_.max_time_s > 0.0 && Elapsed() >= settings_.max_time_s) {
    stop_ = CallbackStop::kTimeLimit;
  }
  return stop_ == CallbackStop::kNone;
}

void SingleObjectiveRecorder::SetGradientFailure(const Eigen::VectorXd& x) {
  if (stop_ != CallbackStop::kNone) return;
  gradient_failure_x_ = x;
  stop_ = CallbackStop::kGradientFailure;
}

double SingleObjectiveRecorder::Elapsed() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

Solution SingleObjectiveRecorder::ToSolution(const PointEvaluation& value) {
  Solution solution;
  solution.x = value.x;
  solution.f = value.f;
  solution.g = value.g;
  solution.evaluated_ok = value.ok;
  solution.constraint_violation = value.constraint_violation;
  return solution;
}

bool SingleObjectiveRecorder::IsFeasibleWithinTolerance(const Solution& solution) const {
  return solution.evaluated_ok && solution.constraint_violation <= settings_.constraint_tolerance;
}

bool SingleObjectiveRecorder::Better(const Solution& a, const Solution& b) const {
  const bool a_feasible = IsFeasibleWithinTolerance(a);
  const bool b_feasible = IsFeasibleWithinTolerance(b);
  if (a_feasible != b_feasible) return a_feasible;
  if (a_feasible) return a.f[0] < b.f[0];
  if (a.evaluated_ok != b.evaluated_ok) return a.evaluated_ok;
  return a.constraint_violation < b.constraint_violation;
}

const GradientEvaluation* SingleObjectiveRecorder::Find(const Eigen::VectorXd& requested) const {
  const Eigen::VectorXd x = requested.cwiseMax(lower_).cwiseMin(upper_);
  for (std::size_t k = recent_.size(); k-- > 0;) {
    if (recent_[k].value.x.size() == x.size() && recent_[k].value.x == x) return &recent_[k];
  }
  return nullptr;
}

const GradientEvaluation* SingleObjectiveRecorder::Evaluate(const Eigen::VectorXd& requested,
                                                            bool need_gradient) {
  if (stop_ != CallbackStop::kNone) return nullptr;
  try {
    const Eigen::VectorXd x = requested.cwiseMax(lower_).cwiseMin(upper_);
    // The same point again (f, then g, then derivatives): answer from the cache.
    std::size_t cached = recent_.size();
    for (std::size_t k = recent_.size(); k-- > 0;) {
      if (recent_[k].value.x.size() == x.size() && recent_[k].value.x == x) {
        cached = k;
        break;
      }
    }
    if (cached < recent_.size() && (!need_gradient || recent_has_gradient_[cached])) {
      return &recent_[cached];
    }
    if (!CheckLimits()) return nullptr;
    const bool have_value = cached < recent_.size();
    std::int64_t cost = have_value ? 0 : 1;
    if (need_gradient && !exact_gradient_) {
      cost += StencilEvaluations(static_cast<int>(x.size()), settings_.finite_difference.scheme);
    }
    if (settings_.max_evaluations > 0 && evaluations_ + cost > settings_.max_evaluations) {
      stop_ = CallbackStop::kEvaluationBudget;
      return nullptr;
    }
    GradientEvaluation evaluation;
    if (need_gradient) {
      const PointEvaluation* known = have_value ? &recent_[cached].value : nullptr;
      evaluation = EvaluateWithGradient(problem_, x, settings_.finite_difference, known);
    } else {
      evaluation.value = EvaluatePoint(problem_, x);
      evaluation.evaluations = 1;
      evaluation.failed_evaluations = evaluation.value.ok ? 0 : 1;
      evaluation.ok = evaluation.value.ok;
    }
    evaluations_ += evaluation.evaluations;
    failed_evaluations_ += evaluation.failed_evaluations;
    if (have_value) {
      recent_[cached] = std::move(evaluation);
      recent_has_gradient_[cached] = need_gradient;
      return &recent_[cached];
    }
    Record(evaluation);
    recent_.push_back(std::move(evaluation));
    recent_has_gradient_.push_back(need_gradient);
    if (recent_.size() > kRecentPoints) {
      recent_.pop_front();
      recent_has_gradient_.pop_front();
    }
    return &recent_.back();
  } catch (...) {
    SetException(std::current_exception());
    return nullptr;
  }
}

void SingleObjectiveRecorder::Record(const GradientEvaluation& evaluation) {
  const Solution candidate = ToSolution(evaluation.value);
  if (!best_ || Better(candidate, *best_)) best_ = candidate;
  IterationSummary entry;
  entry.iteration = points_;
  entry.evaluations = evaluations_;
  entry.failed_evaluations = failed_evaluations_;
  entry.wall_time_s = Elapsed();
  entry.feasible_count = IsFeasibleWithinTolerance(*best_) ? 1 : 0;
  entry.front_size = 1;
  entry.best_objective = entry.feasible_count ? best_->f[0] : std::numeric_limits<double>::quiet_NaN();
  entry.min_constraint_violation = best_->constraint_violation;
  history_.push_back(entry);
  ++points_;
}

std::string SingleObjectiveRecorder::StopMessage() const {
  std::ostringstream out;
  switch (stop_) {
    case CallbackStop::kNone: break;
    case CallbackStop::kEvaluationBudget:
      out << "evaluation budget max_evaluations = " << settings_.max_evaluations
          << " used up (finite-difference stencils included)";
      break;
    case CallbackStop::kTimeLimit: out << "time limit max_time_s = " << settings_.max_time_s << " s reached"; break;
    case CallbackStop::kUserRequested: out << "stop requested"; break;
    case CallbackStop::kException: {
      out << "the problem threw: ";
      try {
        std::rethrow_exception(exception_);
      } catch (const std::exception& e) {
        out << e.what();
      } catch (...) {
        out << "unknown exception";
      }
      break;
    }
    case CallbackStop::kGradientFailure:
      out << "the derivatives could not be computed at x = [" << gradient_failure_x_.transpose()
          << "]: an evaluation within the finite-difference step failed (or Gradient returned false)";
      break;
  }
  return out.str();
}

void SingleObjectiveRecorder::Fill(Summary* summary, const std::optional<Solution>& solution) const {
  summary->solutions.clear();
  if (solution) {
    summary->solutions.push_back(*solution);
  } else if (best_) {
    summary->solutions.push_back(*best_);
  }
  summary->evaluations = evaluations_;
  summary->failed_evaluations = failed_evaluations_;
  summary->history = history_;
}

}  // namespace sera::solvers
