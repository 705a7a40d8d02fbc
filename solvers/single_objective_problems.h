#pragma once
// Single-objective test problems with known solutions and exact gradients:
// the Rosenbrock function, a bound-constrained quadratic and Hock &
// Schittkowski's problem 71. One fixture set for every single-objective
// backend (NLopt, Ipopt), as Drake's solver tests share theirs.

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "sera/solvers/gradient_problem.h"

namespace sera::solvers {

/// SingleObjectiveBenchmark is a GradientProblem whose minimiser is known in
/// closed form (or to many digits). Use it to check a single-objective solver:
/// start it at StartingPoint() and compare what it returns with
/// KnownSolution() and KnownMinimum().
///
///   std::unique_ptr<SingleObjectiveBenchmark> hs071 = MakeSingleObjectiveBenchmark("hs071");
///   NloptOptions options;
///   options.algorithm = "SLSQP";
///   options.initial_point = hs071->StartingPoint();
///   Summary s = NloptSolver(options).Solve(*hs071);   // f close to hs071->KnownMinimum()
class SingleObjectiveBenchmark : public GradientProblem {
 public:
  int NumObjectives() const final { return 1; }
  /// The customary starting point of the problem (dim n).
  virtual Eigen::VectorXd StartingPoint() const = 0;
  /// The minimiser (dim n).
  virtual Eigen::VectorXd KnownSolution() const = 0;
  /// The objective at KnownSolution().
  virtual double KnownMinimum() const = 0;
};

/// The Rosenbrock function (Rosenbrock 1960) in its chained n-dimensional
/// form f(x) = sum_{i<n-1} 100 (x_{i+1} - x_i^2)^2 + (1 - x_i)^2 on [-5, 5]^n,
/// minimum 0 at x = (1, ..., 1), started from (-1.2, 1, -1.2, 1, ...). The
/// curved valley defeats steepest descent and tests a solver's curvature
/// handling.
class Rosenbrock final : public SingleObjectiveBenchmark {
 public:
  /// num_variables >= 2; throws std::invalid_argument otherwise.
  explicit Rosenbrock(int num_variables = 2);
  std::string Name() const override { return "rosenbrock"; }
  Eigen::VectorXd LowerBounds() const override;
  Eigen::VectorXd UpperBounds() const override;
  bool Evaluate(ConstVectorRef x, VectorRef f, VectorRef g) const override;
  bool Gradient(ConstVectorRef x, VectorRef grad_f, MatrixRef jacobian_g) const override;
  Eigen::VectorXd StartingPoint() const override;
  Eigen::VectorXd KnownSolution() const override;
  double KnownMinimum() const override { return 0.0; }

 private:
  int n_;
};

/// A convex quadratic whose unconstrained minimiser lies outside its box, so
/// that two of its four bounds are active at the solution:
/// f(x) = sum_i w_i (x_i - c_i)^2 with w = (1, 2, 3, 4), c = (2, -3, 0.5, 0.25)
/// on [-1, 1]^4; solution x* = clamp(c) = (1, -1, 0.5, 0.25), f* = 1 + 8 = 9;
/// started from the origin.
class BoundedQuadratic final : public SingleObjectiveBenchmark {
 public:
  std::string Name() const override { return "bounded_quadratic"; }
  Eigen::VectorXd LowerBounds() const override;
  Eigen::VectorXd UpperBounds() const override;
  bool Evaluate(ConstVectorRef x, VectorRef f, VectorRef g) const override;
  bool Gradient(ConstVectorRef x, VectorRef grad_f, MatrixRef jacobian_g) const override;
  Eigen::VectorXd StartingPoint() const override;
  Eigen::VectorXd KnownSolution() const override;
  double KnownMinimum() const override { return 9.0; }
};

/// Problem 71 of Hock & Schittkowski 1981 (the Ipopt tutorial's example):
/// minimise x1 x4 (x1 + x2 + x3) + x3 on [1, 5]^4 subject to
///   g0 = 25 - x1 x2 x3 x4 <= 0  and  g1 = x1^2 + x2^2 + x3^2 + x4^2 - 40 <= 0,
/// started from (1, 5, 5, 1). The original states the second constraint as
/// an equality; sera's Problem has inequalities only, and the equality's
/// multiplier at the solution has the sign of "<= 40" (+0.1615 in Ipopt's
/// convention), so the relaxed problem has the same solution:
/// x* = (1, 4.742999637, 3.821149984, 1.379408291), f* = 17.0140172892, both
/// constraints active.
class Hs071 final : public SingleObjectiveBenchmark {
 public:
  std::string Name() const override { return "hs071"; }
  int NumInequalityConstraints() const override { return 2; }
  Eigen::VectorXd LowerBounds() const override;
  Eigen::VectorXd UpperBounds() const override;
  bool Evaluate(ConstVectorRef x, VectorRef f, VectorRef g) const override;
  bool Gradient(ConstVectorRef x, VectorRef grad_f, MatrixRef jacobian_g) const override;
  Eigen::VectorXd StartingPoint() const override;
  Eigen::VectorXd KnownSolution() const override;
  double KnownMinimum() const override { return 17.014017289134703; }
};

/// "rosenbrock", "bounded_quadratic", "hs071".
std::vector<std::string> SingleObjectiveBenchmarkNames();

/// Builds one of SingleObjectiveBenchmarkNames() (Rosenbrock in 2-D); throws
/// std::invalid_argument naming the allowed names otherwise.
std::unique_ptr<SingleObjectiveBenchmark> MakeSingleObjectiveBenchmark(std::string_view name);

}  // namespace sera::solvers
