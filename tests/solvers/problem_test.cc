#include "sera/solvers/problem.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

namespace sera::solvers {
namespace {

// f = (x0 + x1, x0 * x1), g = x0 - 0.5; fails for x0 < 0, NaN for x1 < 0,
// throws for x0 > 10.
class Toy final : public Problem {
 public:
  std::string Name() const override { return "toy"; }
  int NumObjectives() const override { return 2; }
  int NumInequalityConstraints() const override { return 1; }
  Eigen::VectorXd LowerBounds() const override { return Eigen::Vector2d(-1, -1); }
  Eigen::VectorXd UpperBounds() const override { return Eigen::Vector2d(20, 1); }
  bool Evaluate(ConstVectorRef x, VectorRef f, VectorRef g) const override {
    if (x[0] > 10.0) throw std::runtime_error("column with x0 = " + std::to_string(x[0]));
    if (x[0] < 0.0) return false;
    f[0] = x[0] + x[1];
    f[1] = x[1] < 0.0 ? std::nan("") : x[0] * x[1];
    g[0] = x[0] - 0.5;
    return true;
  }
};

TEST(Problem, DefaultBatchEvaluatesEveryColumnLikeEvaluate) {
  const Toy toy;
  Eigen::MatrixXd x(2, 50);
  for (int k = 0; k < 50; ++k) {
    x(0, k) = -0.5 + 0.2 * k;
    x(1, k) = k % 7 == 0 ? -0.5 : 0.01 * k;
  }
  for (int threads : {1, 2, 0}) {
    Eigen::MatrixXd f, g;
    std::vector<std::uint8_t> ok;
    toy.EvaluateBatch(x.leftCols(50), threads, &f, &g, &ok);
    ASSERT_EQ(f.cols(), 50);
    ASSERT_EQ(g.rows(), 1);
    for (int k = 0; k < 50; ++k) {
      const PointEvaluation p = EvaluatePoint(toy, x.col(k));
      ASSERT_EQ(ok[k] != 0, p.ok) << k;
      if (p.ok) {
        EXPECT_EQ(f.col(k), p.f);
        EXPECT_EQ(g.col(k), p.g);
      }
    }
  }
  EXPECT_EQ(EvaluatePoint(toy, Eigen::Vector2d(-0.5, 0.5)).ok, false);  // returned false
  EXPECT_EQ(EvaluatePoint(toy, Eigen::Vector2d(0.5, -0.5)).ok, false);  // NaN
}

TEST(Problem, BatchRethrowsTheLowestColumnsException) {
  const Toy toy;
  Eigen::MatrixXd x(2, 6);
  x << 1, 11, 2, 12, 3, 13,
       0, 0, 0, 0, 0, 0;
  Eigen::MatrixXd f, g;
  std::vector<std::uint8_t> ok;
  try {
    toy.EvaluateBatch(x, 2, &f, &g, &ok);
    FAIL() << "expected an exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("x0 = 11"), std::string::npos) << e.what();
  }
}

TEST(Problem, EvaluatePointComputesTheConstraintViolation) {
  const Toy toy;
  const PointEvaluation feasible = EvaluatePoint(toy, Eigen::Vector2d(0.25, 0.5));
  EXPECT_TRUE(feasible.ok);
  EXPECT_EQ(feasible.constraint_violation, 0.0);
  const PointEvaluation infeasible = EvaluatePoint(toy, Eigen::Vector2d(2.0, 0.5));
  EXPECT_DOUBLE_EQ(infeasible.constraint_violation, 1.5);
  EXPECT_EQ(EvaluatePoint(toy, Eigen::Vector2d(-0.5, 0.5)).constraint_violation,
            std::numeric_limits<double>::infinity());
  EXPECT_DOUBLE_EQ(ConstraintViolation(Eigen::Vector3d(-1.0, 0.25, 2.0)), 2.25);
}

TEST(CheckProblem, SaysWhatIsWrong) {
  std::string why;
  EXPECT_TRUE(CheckProblem(Toy(), &why));
  class NoObjectives final : public Problem {
   public:
    int NumObjectives() const override { return 0; }
    Eigen::VectorXd LowerBounds() const override { return Eigen::VectorXd::Zero(1); }
    Eigen::VectorXd UpperBounds() const override { return Eigen::VectorXd::Ones(1); }
    bool Evaluate(ConstVectorRef, VectorRef, VectorRef) const override { return true; }
  };
  EXPECT_FALSE(CheckProblem(NoObjectives(), &why));
  EXPECT_NE(why.find("NumObjectives"), std::string::npos) << why;
  class Mismatch final : public Problem {
   public:
    int NumObjectives() const override { return 1; }
    Eigen::VectorXd LowerBounds() const override { return Eigen::VectorXd::Zero(2); }
    Eigen::VectorXd UpperBounds() const override { return Eigen::VectorXd::Ones(3); }
    bool Evaluate(ConstVectorRef, VectorRef, VectorRef) const override { return true; }
  };
  EXPECT_FALSE(CheckProblem(Mismatch(), &why));
  EXPECT_NE(why.find("UpperBounds() has 3"), std::string::npos) << why;
}

}  // namespace
}  // namespace sera::solvers
