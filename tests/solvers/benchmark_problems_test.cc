#include "sera/solvers/benchmark_problems.h"

#include <cmath>
#include <numbers>
#include <stdexcept>

#include <gtest/gtest.h>

#include "sera/solvers/indicators.h"

namespace sera::solvers {
namespace {

Eigen::VectorXd Evaluate(const Problem& p, const Eigen::VectorXd& x) {
  Eigen::VectorXd f(p.NumObjectives()), g(p.NumInequalityConstraints());
  EXPECT_TRUE(p.Evaluate(x, f, g));
  return f;
}

TEST(Zdt, ParetoOptimalDecisionVectorsLandOnTheStatedFronts) {
  for (int number : {1, 2, 3, 4, 6}) {
    const Zdt zdt(number);
    for (double x1 : {0.0, 0.05, 0.3, 0.77, 1.0}) {
      Eigen::VectorXd x = Eigen::VectorXd::Zero(zdt.NumVariables());
      x[0] = x1;
      const Eigen::VectorXd f = Evaluate(zdt, x);
      double f1 = x1;
      if (number == 6) f1 = 1.0 - std::exp(-4.0 * x1) * std::pow(std::sin(6.0 * std::numbers::pi * x1), 6);
      double f2 = 1.0 - std::sqrt(f1);
      if (number == 2 || number == 6) f2 = 1.0 - f1 * f1;
      if (number == 3) f2 = 1.0 - std::sqrt(f1) - f1 * std::sin(10.0 * std::numbers::pi * f1);
      EXPECT_NEAR(f[0], f1, 1e-14) << zdt.Name();
      EXPECT_NEAR(f[1], f2, 1e-12) << zdt.Name() << " x1 " << x1;
    }
  }
  EXPECT_EQ(Zdt(1).NumVariables(), 30);
  EXPECT_EQ(Zdt(4).NumVariables(), 10);
  EXPECT_EQ(Zdt(4).LowerBounds()[1], -5.0);
  EXPECT_EQ(Zdt(6).NumVariables(), 10);
}

TEST(Zdt, SixMinimumF1MatchesTheLiterature) {
  // 0.2807753191 (Zitzler, Deb & Thiele 2000's ZDT6 front starts there).
  EXPECT_NEAR(Zdt::Zdt6MinimumF1(), 0.2807753191, 1e-9);
}

TEST(Dtlz, OptimalDistanceVariablesPutPointsOnTheFront) {
  const Dtlz dtlz1(1, 3), dtlz2(2, 3);
  EXPECT_EQ(dtlz1.NumVariables(), 7);
  EXPECT_EQ(dtlz2.NumVariables(), 12);
  for (double a : {0.0, 0.3, 1.0}) {
    for (double b : {0.0, 0.6, 1.0}) {
      Eigen::VectorXd x1 = Eigen::VectorXd::Constant(7, 0.5);
      x1[0] = a;
      x1[1] = b;
      EXPECT_NEAR(Evaluate(dtlz1, x1).sum(), 0.5, 1e-12);
      Eigen::VectorXd x2 = Eigen::VectorXd::Constant(12, 0.5);
      x2[0] = a;
      x2[1] = b;
      EXPECT_NEAR(Evaluate(dtlz2, x2).norm(), 1.0, 1e-12);
    }
  }
  // Away from x_M = 0.5 the point is behind the front.
  Eigen::VectorXd x = Eigen::VectorXd::Constant(12, 0.9);
  EXPECT_GT(Evaluate(dtlz2, x).norm(), 1.1);
}

TEST(BenchmarkProblem, SampledFrontsAreNonDominatedAndOnTheFront) {
  for (const std::string& name : BenchmarkProblemNames()) {
    const auto problem = MakeBenchmarkProblem(name);
    const Eigen::MatrixXd front = problem->SampleTrueFront(500);
    EXPECT_GE(front.cols(), 450) << name;
    EXPECT_LE(front.cols(), 560) << name;
    EXPECT_EQ(static_cast<Eigen::Index>(NonDominatedIndices(front).size()), front.cols()) << name;
    for (Eigen::Index c = 0; c < front.cols(); ++c) {
      const double f1 = front(0, c);
      if (name == "zdt1" || name == "zdt4") {
        ASSERT_NEAR(front(1, c), 1.0 - std::sqrt(f1), 1e-12);
      }
      if (name == "zdt2" || name == "zdt6") {
        ASSERT_NEAR(front(1, c), 1.0 - f1 * f1, 1e-12);
      }
      if (name == "dtlz1") {
        ASSERT_NEAR(front.col(c).sum(), 0.5, 1e-12);
      }
      if (name == "dtlz2") {
        ASSERT_NEAR(front.col(c).norm(), 1.0, 1e-12);
      }
    }
  }
}

TEST(BenchmarkProblem, ClosedFormHypervolumesMatchDenseSamples) {
  for (const std::string& name : BenchmarkProblemNames()) {
    const auto problem = MakeBenchmarkProblem(name);
    const Eigen::VectorXd ref = problem->ReferencePoint();
    const double exact = problem->TrueFrontHypervolume(ref);
    const bool planar = problem->NumObjectives() == 2;
    const int samples = planar ? 400000 : 40000;
    const double sampled = Hypervolume(problem->SampleTrueFront(samples), ref);
    if (!planar) {
      // The lattice's staircase loss shrinks with the lattice spacing h
      // (about as h): ten times the points, at least twice closer.
      const double coarse = Hypervolume(problem->SampleTrueFront(samples / 10), ref);
      EXPECT_LT(exact - sampled, 0.5 * (exact - coarse)) << name;
    }
    // A sample dominates a little less than the continuous front (ZDT3 has
    // no closed form: its "exact" value is itself a dense sample).
    if (name != "zdt3") {
      EXPECT_LE(sampled, exact + 1e-9) << name;
    }
    EXPECT_NEAR(sampled, exact, planar ? 2e-5 : 5e-3 * exact) << name;
  }
  EXPECT_NEAR(Zdt(1).TrueFrontHypervolume(Eigen::Vector2d(1.1, 1.1)), 1.21 - 1.0 / 3.0, 1e-15);
  EXPECT_NEAR(Dtlz(2, 3).TrueFrontHypervolume(Eigen::Vector3d(1.1, 1.1, 1.1)),
              1.331 - std::numbers::pi / 6.0, 1e-15);
}

TEST(BenchmarkProblem, UnknownNamesAndNumbersAreRejected) {
  EXPECT_THROW(MakeBenchmarkProblem("zdt5"), std::invalid_argument);
  EXPECT_THROW(MakeBenchmarkProblem("dtlz3"), std::invalid_argument);
  EXPECT_THROW(Zdt(7), std::invalid_argument);
  EXPECT_THROW(Zdt(1, 1), std::invalid_argument);
  EXPECT_THROW(Dtlz(2, 1), std::invalid_argument);
  try {
    MakeBenchmarkProblem("foo");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("zdt1|zdt2|zdt3|zdt4|zdt6|dtlz1|dtlz2"), std::string::npos);
  }
}

}  // namespace
}  // namespace sera::solvers
