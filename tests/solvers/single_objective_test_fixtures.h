#pragma once
// Fixtures shared by the tests of every single-objective backend (NLopt,
// Ipopt): the known-answer problems of solvers/single_objective_problems.h,
// the same problems with their gradients hidden (to exercise finite
// differences), an infeasible problem and problems that throw.

#include <atomic>
#include <stdexcept>
#include <string>

#include <Eigen/Core>
#include <gtest/gtest.h>

#include "sera/solvers/single_objective_problems.h"
#include "sera/solvers/solver.h"
#include "sera/solvers/wrapped_problem.h"

namespace sera::solvers::fixtures {

/// A problem seen through the plain Problem interface only: no Gradient, so
/// gradient-based solvers must difference it.
class WithoutGradient final : public WrappedProblem {
 public:
  using WrappedProblem::WrappedProblem;
  std::string Name() const override { return inner().Name() + "_fd"; }
};

/// x in [-2, 2] with g0 = 1 - x <= 0 and g1 = x <= 0: no feasible point.
class InfeasibleProblem final : public Problem {
 public:
  std::string Name() const override { return "infeasible"; }
  int NumObjectives() const override { return 1; }
  int NumInequalityConstraints() const override { return 2; }
  Eigen::VectorXd LowerBounds() const override { return Eigen::VectorXd::Constant(1, -2.0); }
  Eigen::VectorXd UpperBounds() const override { return Eigen::VectorXd::Constant(1, 2.0); }
  bool Evaluate(ConstVectorRef x, VectorRef f, VectorRef g) const override {
    f[0] = x[0] * x[0];
    g[0] = 1.0 - x[0];
    g[1] = x[0];
    return true;
  }
};

/// Rosenbrock (2-D) whose evaluation number `throw_at` (1-based, counted
/// across threads) throws std::runtime_error with a recognisable message;
/// with constraints > 0 it has that many inactive constraints x_i - 10 <= 0.
class ThrowingProblem final : public Problem {
 public:
  static constexpr const char* kMessage = "simulator exploded at evaluation";
  ThrowingProblem(int throw_at, int constraints = 0) : throw_at_(throw_at), constraints_(constraints) {}
  std::string Name() const override { return "throwing"; }
  int NumObjectives() const override { return 1; }
  int NumInequalityConstraints() const override { return constraints_; }
  Eigen::VectorXd LowerBounds() const override { return rosenbrock_.LowerBounds(); }
  Eigen::VectorXd UpperBounds() const override { return rosenbrock_.UpperBounds(); }
  bool Evaluate(ConstVectorRef x, VectorRef f, VectorRef g) const override {
    if (++count_ == throw_at_) throw std::runtime_error(std::string(kMessage) + " " + std::to_string(throw_at_));
    for (int j = 0; j < constraints_; ++j) g[j] = x[j % 2] - 10.0;
    return rosenbrock_.Evaluate(x, f, g);
  }
  int count() const { return count_.load(); }

 private:
  Rosenbrock rosenbrock_;
  int throw_at_;
  int constraints_;
  mutable std::atomic<int> count_{0};
};

/// Checks that a summary's best point is the benchmark's known solution.
inline void ExpectSolved(const Summary& summary, const SingleObjectiveBenchmark& problem,
                         double f_tolerance, double x_tolerance, double g_tolerance = 1e-6) {
  ASSERT_TRUE(summary.IsSolutionUsable()) << summary.BriefReport();
  ASSERT_EQ(summary.solutions.size(), 1u);
  const Solution& best = summary.solutions[0];
  EXPECT_NEAR(best.f[0], problem.KnownMinimum(), f_tolerance) << summary.BriefReport();
  EXPECT_LE((best.x - problem.KnownSolution()).lpNorm<Eigen::Infinity>(), x_tolerance)
      << "x = " << best.x.transpose() << "\n" << summary.BriefReport();
  EXPECT_LE(best.constraint_violation, g_tolerance) << summary.BriefReport();
  EXPECT_TRUE(best.evaluated_ok);
}

}  // namespace sera::solvers::fixtures
