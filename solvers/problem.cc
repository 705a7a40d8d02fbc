#include "sera/solvers/problem.h"

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <sstream>

#include <omp.h>

namespace sera::solvers {

void Problem::EvaluateBatch(const Eigen::MatrixXd& x, int num_threads, Eigen::MatrixXd* f,
                            Eigen::MatrixXd* g, std::vector<std::uint8_t>* ok) const {
  const int count = static_cast<int>(x.cols());
  const int m = NumObjectives();
  const int p = NumInequalityConstraints();
  f->resize(m, count);
  g->resize(p, count);
  ok->assign(count, 0);
  std::vector<std::exception_ptr> errors(count);
  // schedule(dynamic, 1): evaluation cost varies (a diverging simulation stops
  // early), and each column is written by exactly one iteration, so the
  // schedule changes only timing, never values.
#pragma omp parallel for schedule(dynamic, 1) num_threads(num_threads > 0 ? num_threads : omp_get_max_threads()) if (num_threads != 1)
  for (int k = 0; k < count; ++k) {
    if (StopRequested()) continue;  // reported after the loop
    try {
      auto fk = f->col(k);
      auto gk = g->col(k);
      fk.setConstant(std::numeric_limits<double>::quiet_NaN());
      gk.setZero();
      const bool success = Evaluate(x.col(k), fk, gk);
      (*ok)[k] = success && fk.allFinite() && gk.allFinite() ? 1 : 0;
    } catch (...) {
      errors[k] = std::current_exception();
    }
  }
  for (const auto& error : errors) {
    if (error) std::rethrow_exception(error);
  }
  if (StopRequested()) throw EvaluationStopped();
}

bool CheckProblem(const Problem& problem, std::string* why) {
  std::ostringstream out;
  const Eigen::VectorXd lower = problem.LowerBounds();
  const Eigen::VectorXd upper = problem.UpperBounds();
  if (problem.NumObjectives() < 1) {
    out << "problem '" << problem.Name() << "': NumObjectives() must be >= 1, got "
        << problem.NumObjectives();
  } else if (problem.NumInequalityConstraints() < 0) {
    out << "problem '" << problem.Name() << "': NumInequalityConstraints() must be >= 0, got "
        << problem.NumInequalityConstraints();
  } else if (lower.size() < 1) {
    out << "problem '" << problem.Name() << "': expected at least one variable, got none";
  } else if (lower.size() != upper.size()) {
    out << "problem '" << problem.Name() << "': LowerBounds() has " << lower.size()
        << " entries but UpperBounds() has " << upper.size();
  } else {
    for (Eigen::Index i = 0; i < lower.size(); ++i) {
      if (std::isnan(lower[i]) || std::isnan(upper[i]) || lower[i] > upper[i]) {
        out << "problem '" << problem.Name() << "': variable " << i
            << " expected lower <= upper, got [" << lower[i] << ", " << upper[i] << "]";
        break;
      }
    }
  }
  const std::string message = out.str();
  if (message.empty()) return true;
  if (why != nullptr) *why = message;
  return false;
}

double ConstraintViolation(ConstVectorRef g) {
  double violation = 0.0;
  for (Eigen::Index j = 0; j < g.size(); ++j) violation += std::max(0.0, g[j]);
  return violation;
}

PointEvaluation EvaluatePoint(const Problem& problem, const Eigen::VectorXd& x) {
  PointEvaluation result;
  result.x = x;
  result.f = Eigen::VectorXd::Constant(problem.NumObjectives(),
                                       std::numeric_limits<double>::quiet_NaN());
  result.g = Eigen::VectorXd::Zero(problem.NumInequalityConstraints());
  const bool success = problem.Evaluate(result.x, result.f, result.g);
  result.ok = success && result.f.allFinite() && result.g.allFinite();
  result.constraint_violation =
      result.ok ? ConstraintViolation(result.g) : std::numeric_limits<double>::infinity();
  return result;
}

}  // namespace sera::solvers
