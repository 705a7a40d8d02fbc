#include "sera/solvers/single_objective_problems.h"

#include <stdexcept>

namespace sera::solvers {

Rosenbrock::Rosenbrock(int num_variables) : n_(num_variables) {
  if (num_variables < 2) {
    throw std::invalid_argument("Rosenbrock: expected num_variables >= 2, got " +
                                std::to_string(num_variables));
  }
}

Eigen::VectorXd Rosenbrock::LowerBounds() const { return Eigen::VectorXd::Constant(n_, -5.0); }
Eigen::VectorXd Rosenbrock::UpperBounds() const { return Eigen::VectorXd::Constant(n_, 5.0); }

bool Rosenbrock::Evaluate(ConstVectorRef x, VectorRef f, VectorRef) const {
  double sum = 0.0;
  for (int i = 0; i + 1 < n_; ++i) {
    const double a = x[i + 1] - x[i] * x[i];
    const double b = 1.0 - x[i];
    sum += 100.0 * a * a + b * b;
  }
  f[0] = sum;
  return true;
}

bool Rosenbrock::Gradient(ConstVectorRef x, VectorRef grad_f, MatrixRef) const {
  grad_f.setZero();
  for (int i = 0; i + 1 < n_; ++i) {
    const double a = x[i + 1] - x[i] * x[i];
    grad_f[i] += -400.0 * a * x[i] - 2.0 * (1.0 - x[i]);
    grad_f[i + 1] += 200.0 * a;
  }
  return true;
}

Eigen::VectorXd Rosenbrock::StartingPoint() const {
  Eigen::VectorXd x(n_);
  for (int i = 0; i < n_; ++i) x[i] = i % 2 == 0 ? -1.2 : 1.0;
  return x;
}

Eigen::VectorXd Rosenbrock::KnownSolution() const { return Eigen::VectorXd::Ones(n_); }

namespace {
const Eigen::Vector4d kQuadraticWeights(1.0, 2.0, 3.0, 4.0);
const Eigen::Vector4d kQuadraticCenter(2.0, -3.0, 0.5, 0.25);
}  // namespace

Eigen::VectorXd BoundedQuadratic::LowerBounds() const { return Eigen::VectorXd::Constant(4, -1.0); }
Eigen::VectorXd BoundedQuadratic::UpperBounds() const { return Eigen::VectorXd::Constant(4, 1.0); }

bool BoundedQuadratic::Evaluate(ConstVectorRef x, VectorRef f, VectorRef) const {
  f[0] = (kQuadraticWeights.array() * (x - kQuadraticCenter).array().square()).sum();
  return true;
}

bool BoundedQuadratic::Gradient(ConstVectorRef x, VectorRef grad_f, MatrixRef) const {
  grad_f = 2.0 * (kQuadraticWeights.array() * (x - kQuadraticCenter).array()).matrix();
  return true;
}

Eigen::VectorXd BoundedQuadratic::StartingPoint() const { return Eigen::VectorXd::Zero(4); }

Eigen::VectorXd BoundedQuadratic::KnownSolution() const {
  return kQuadraticCenter.cwiseMax(-1.0).cwiseMin(1.0);
}

Eigen::VectorXd Hs071::LowerBounds() const { return Eigen::VectorXd::Constant(4, 1.0); }
Eigen::VectorXd Hs071::UpperBounds() const { return Eigen::VectorXd::Constant(4, 5.0); }

bool Hs071::Evaluate(ConstVectorRef x, VectorRef f, VectorRef g) const {
  f[0] = x[0] * x[3] * (x[0] + x[1] + x[2]) + x[2];
  g[0] = 25.0 - x[0] * x[1] * x[2] * x[3];
  g[1] = x.squaredNorm() - 40.0;
  return true;
}

bool Hs071::Gradient(ConstVectorRef x, VectorRef grad_f, MatrixRef jacobian_g) const {
  grad_f[0] = x[3] * (2.0 * x[0] + x[1] + x[2]);
  grad_f[1] = x[0] * x[3];
  grad_f[2] = x[0] * x[3] + 1.0;
  grad_f[3] = x[0] * (x[0] + x[1] + x[2]);
  jacobian_g(0, 0) = -x[1] * x[2] * x[3];
  jacobian_g(0, 1) = -x[0] * x[2] * x[3];
  jacobian_g(0, 2) = -x[0] * x[1] * x[3];
  jacobian_g(0, 3) = -x[0] * x[1] * x[2];
  jacobian_g.row(1) = 2.0 * x.transpose();
  return true;
}

Eigen::VectorXd Hs071::StartingPoint() const { return Eigen::Vector4d(1.0, 5.0, 5.0, 1.0); }

Eigen::VectorXd Hs071::KnownSolution() const {
  return Eigen::Vector4d(1.0, 4.742999637, 3.821149984, 1.379408291);
}

std::vector<std::string> SingleObjectiveBenchmarkNames() {
  return {"rosenbrock", "bounded_quadratic", "hs071"};
}

std::unique_ptr<SingleObjectiveBenchmark> MakeSingleObjectiveBenchmark(std::string_view name) {
  if (name == "rosenbrock") return std::make_unique<Rosenbrock>(2);
  if (name == "bounded_quadratic") return std::make_unique<BoundedQuadratic>();
  if (name == "hs071") return std::make_unique<Hs071>();
  throw std::invalid_argument("single-objective benchmark: expected one of rosenbrock, "
                              "bounded_quadratic, hs071, got '" + std::string(name) + "'");
}

}  // namespace sera::solvers
