// A problem that overrides EvaluateBatch (a vectorised model, a GPU, MPI
// ranks) is evaluated through its override by NSGA-II, the results it
// returns are the ones the solver uses, and its failure flags count.
#include <atomic>
#include <cmath>

#include <gtest/gtest.h>

#include "sera/solvers/nsga2.h"
#include "sera/solvers/problem.h"

namespace sera::solvers {
namespace {

// Schaffer's problem: f1 = x^2, f2 = (x - 2)^2 on [-5, 5]; front x in [0, 2].
class Schaffer : public Problem {
 public:
  int NumObjectives() const override { return 2; }
  Eigen::VectorXd LowerBounds() const override { return Eigen::VectorXd::Constant(1, -5.0); }
  Eigen::VectorXd UpperBounds() const override { return Eigen::VectorXd::Constant(1, 5.0); }
  bool Evaluate(ConstVectorRef x, VectorRef f, VectorRef) const override {
    ++evaluate_calls;
    f[0] = x[0] * x[0];
    f[1] = (x[0] - 2.0) * (x[0] - 2.0);
    return true;
  }
  mutable std::atomic<long> evaluate_calls{0};
};

// The same problem evaluated a whole batch at a time; points with x > 4 are
// reported as failed (as a diverged simulation would be).
class BatchedSchaffer final : public Schaffer {
 public:
  void EvaluateBatch(const Eigen::MatrixXd& x, int, Eigen::MatrixXd* f, Eigen::MatrixXd* g,
                     std::vector<std::uint8_t>* ok) const override {
    ++batch_calls;
    columns += x.cols();
    f->resize(2, x.cols());
    g->resize(0, x.cols());
    ok->assign(static_cast<std::size_t>(x.cols()), 1);
    f->row(0) = x.row(0).array().square();
    f->row(1) = (x.row(0).array() - 2.0).square();
    for (Eigen::Index k = 0; k < x.cols(); ++k) {
      if (x(0, k) > 4.0) (*ok)[static_cast<std::size_t>(k)] = 0;
    }
  }
  mutable long batch_calls = 0;
  mutable long columns = 0;
};

Nsga2Options Options() {
  Nsga2Options o;
  o.population_size = 12;
  o.generations = 5;
  o.seed = 11;
  return o;
}

TEST(EvaluateBatchOverride, Nsga2EvaluatesThroughTheOverrideOnly) {
  const BatchedSchaffer problem;
  const Summary s = Nsga2(Options()).Solve(problem);
  ASSERT_TRUE(s.IsSolutionUsable()) << s.message;
  EXPECT_EQ(problem.evaluate_calls.load(), 0);  // never the per-point path
  EXPECT_EQ(problem.columns, s.evaluations);    // every evaluation went through the batch
  EXPECT_EQ(problem.batch_calls, 6);            // initial population + 5 generations, one batch each
  for (const Solution& x : s.solutions) {
    // The objectives reported are the override's (computed independently here).
    EXPECT_NEAR(x.f[0], x.x[0] * x.x[0], 1e-12);
    EXPECT_NEAR(x.f[1], (x.x[0] - 2.0) * (x.x[0] - 2.0), 1e-12);
    EXPECT_LE(x.x[0], 4.0);  // the override's failed points never reach the front
  }
}

TEST(EvaluateBatchOverride, FailuresFlaggedByTheOverrideAreCounted) {
  const BatchedSchaffer batched;
  const Schaffer plain;
  const Summary with_failures = Nsga2(Options()).Solve(batched);
  const Summary without = Nsga2(Options()).Solve(plain);
  // Same seed, same initial population: the plain run has no failures, the
  // batched one reports those of its points with x > 4 (in [-5, 5] some fall there).
  EXPECT_EQ(without.failed_evaluations, 0);
  EXPECT_GT(with_failures.failed_evaluations, 0);
  for (const Solution& x : with_failures.solutions) EXPECT_LE(x.x[0], 4.0);
}

}  // namespace
}  // namespace sera::solvers
