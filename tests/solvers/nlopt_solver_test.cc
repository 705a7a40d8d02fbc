// NloptSolver: the shared fixtures solved to tolerance by local, global and
// gradient-based algorithms (exact and finite-difference gradients), NLopt's
// results mapped to terminations, exact evaluation budgets, exceptions kept
// across the C callback, and options that take effect.
#include "sera/solvers/nlopt_solver.h"

#include <atomic>
#include <chrono>
#include <cmath>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "sera/solvers/benchmark_problems.h"
#include "tests/solvers/single_objective_test_fixtures.h"

namespace sera::solvers {
namespace {

using fixtures::ExpectSolved;
using fixtures::InfeasibleProblem;
using fixtures::ThrowingProblem;
using fixtures::WithoutGradient;

NloptOptions Options(const std::string& algorithm, const SingleObjectiveBenchmark& problem) {
  NloptOptions options;
  options.algorithm = algorithm;
  options.initial_point = problem.StartingPoint();
  options.relative_xtol = 1e-10;
  options.relative_ftol = 1e-14;
  // COBYLA's linear models need about 32000 points on Rosenbrock; MMA by
  // differences 5 evaluations per point.
  options.max_evaluations = 100000;
  return options;
}

TEST(NloptSolver, LocalAlgorithmsSolveTheSharedFixtures) {
  // Every local algorithm on every fixture it can handle: BOBYQA, Nelder-Mead
  // and L-BFGS have no nonlinear constraints, so they skip HS071.
  for (const std::string algorithm : {"BOBYQA", "COBYLA", "NELDERMEAD", "LBFGS", "SLSQP", "MMA", "CCSAQ"}) {
    for (const std::string& name : SingleObjectiveBenchmarkNames()) {
      const auto problem = MakeSingleObjectiveBenchmark(name);
      const std::string canonical = ResolveNloptAlgorithm(algorithm);
      if (problem->NumInequalityConstraints() > 0 && !NloptAlgorithmSupportsInequalities(canonical)) continue;
      SCOPED_TRACE(algorithm + " on " + name);
      NloptOptions options = Options(algorithm, *problem);
      // NLopt's MMA stalls at the first feasible point it reaches from
      // HS071's infeasible start (1, 5, 5, 1) (f = 24.6, not a KKT point);
      // its quadratic sibling CCSAQ does not. MMA starts feasible instead,
      // with the default x tolerance (at 1e-10 it creeps along the active
      // constraints until the budget ends).
      if (algorithm == "MMA" && name == "hs071") {
        options.initial_point = Eigen::Vector4d(2, 3, 3, 2);
        options.relative_xtol = 1e-8;
      }
      const Summary summary = NloptSolver(options).Solve(*problem);
      EXPECT_EQ(summary.termination, TerminationType::kConverged) << summary.BriefReport();
      ExpectSolved(summary, *problem, 1e-6, 1e-3);
      EXPECT_EQ(summary.solver_name, "nlopt/" + canonical);
      EXPECT_EQ(summary.iterations, static_cast<int>(summary.history.size()));
    }
  }
}

TEST(NloptSolver, GradientAlgorithmsWorkWithFiniteDifferences) {
  // The same fixtures without their gradients: central differences suffice,
  // and every stencil evaluation is counted.
  for (const std::string algorithm : {"LBFGS", "SLSQP", "MMA", "CCSAQ"}) {
    for (const std::string& name : SingleObjectiveBenchmarkNames()) {
      const auto problem = MakeSingleObjectiveBenchmark(name);
      if (problem->NumInequalityConstraints() > 0 &&
          !NloptAlgorithmSupportsInequalities(ResolveNloptAlgorithm(algorithm))) {
        continue;
      }
      SCOPED_TRACE(algorithm + " on " + name + " by finite differences");
      const WithoutGradient hidden(*problem);
      NloptOptions options = Options(algorithm, *problem);
      if (algorithm == "MMA" && name == "hs071") {
        options.initial_point = Eigen::Vector4d(2, 3, 3, 2);
        options.relative_xtol = 1e-8;
      }
      const Summary exact = NloptSolver(options).Solve(*problem);
      const Summary fd = NloptSolver(options).Solve(hidden);
      ExpectSolved(fd, *problem, 1e-6, 1e-3);
      // Exact gradients cost one evaluation per point; differences 2n more.
      EXPECT_EQ(exact.evaluations, exact.iterations);
      EXPECT_GT(fd.evaluations, fd.iterations + problem->NumVariables());
    }
  }
}

TEST(NloptSolver, GlobalAlgorithmsFindTheBoundedMinimum) {
  const BoundedQuadratic quadratic;
  for (const std::string algorithm : {"CRS2", "DIRECT", "ISRES"}) {
    SCOPED_TRACE(algorithm);
    NloptOptions options = Options(algorithm, quadratic);
    options.max_evaluations = 20000;
    options.relative_xtol = 1e-6;
    const Summary summary = NloptSolver(options).Solve(quadratic);
    ASSERT_TRUE(summary.IsSolutionUsable()) << summary.BriefReport();
    ExpectSolved(summary, quadratic, 1e-3, 2e-2);
  }
  // ISRES handles HS071's constraints; a global search gets near, not exact.
  const Hs071 hs071;
  NloptOptions options = Options("ISRES", hs071);
  options.max_evaluations = 30000;
  options.constraint_tolerance = 1e-4;
  const Summary summary = NloptSolver(options).Solve(hs071);
  ExpectSolved(summary, hs071, 0.2, 0.5, 1e-4);
}

TEST(NloptSolver, StochasticAlgorithmsAreReproducibleBySeed) {
  const Rosenbrock rosenbrock;
  NloptOptions options = Options("CRS2", rosenbrock);
  options.max_evaluations = 500;
  const Summary a = NloptSolver(options).Solve(rosenbrock);
  const Summary b = NloptSolver(options).Solve(rosenbrock);
  options.seed = 2;
  const Summary c = NloptSolver(options).Solve(rosenbrock);
  ASSERT_TRUE(a.IsSolutionUsable() && c.IsSolutionUsable());
  EXPECT_EQ(a.solutions[0].x, b.solutions[0].x);
  EXPECT_EQ(a.evaluations, b.evaluations);
  EXPECT_NE(a.solutions[0].x, c.solutions[0].x);
}

TEST(NloptSolver, AugmentedLagrangianGivesBobyqaConstraints) {
  const Hs071 hs071;
  NloptOptions options = Options("AUGLAG", hs071);
  options.local_algorithm = "LN_BOBYQA";
  options.constraint_tolerance = 1e-6;
  const Summary summary = NloptSolver(options).Solve(hs071);
  ExpectSolved(summary, hs071, 1e-4, 1e-2);
  options.local_algorithm.clear();
  const Summary refused = NloptSolver(options).Solve(hs071);
  EXPECT_EQ(refused.termination, TerminationType::kInvalidInput);
  EXPECT_NE(refused.message.find("local_algorithm"), std::string::npos) << refused.message;
}

TEST(NloptSolver, EvaluationBudgetIsExactAndUsable) {
  const Rosenbrock rosenbrock;
  NloptOptions options = Options("BOBYQA", rosenbrock);
  options.max_evaluations = 20;
  Summary summary = NloptSolver(options).Solve(rosenbrock);
  EXPECT_EQ(summary.termination, TerminationType::kMaxEvaluations) << summary.BriefReport();
  EXPECT_EQ(summary.evaluations, 20);
  EXPECT_TRUE(summary.IsSolutionUsable());
  EXPECT_LT(summary.solutions[0].f[0], 24.2);  // better than the start, f(-1.2, 1) = 24.2
  // With differenced gradients a point costs 1 + 2n = 5 evaluations: 23 allow
  // four points and never a partial stencil.
  const WithoutGradient hidden(rosenbrock);
  options.algorithm = "LBFGS";
  options.max_evaluations = 23;
  summary = NloptSolver(options).Solve(hidden);
  EXPECT_EQ(summary.termination, TerminationType::kMaxEvaluations) << summary.BriefReport();
  EXPECT_LE(summary.evaluations, 23);
  EXPECT_GE(summary.evaluations, 19);
  EXPECT_NE(summary.message.find("max_evaluations = 23"), std::string::npos) << summary.message;
}

// (x - 0.3)^2 + 1 rounded down to multiples of 1e-6, with the gradient of
// the smooth function: near the minimum the values stop following the
// gradient, and SLSQP ends "round-off limited" at a point that is as good as
// the quantisation allows.
class QuantisedQuadratic final : public GradientProblem {
 public:
  std::string Name() const override { return "quantised_quadratic"; }
  int NumObjectives() const override { return 1; }
  Eigen::VectorXd LowerBounds() const override { return Eigen::VectorXd::Constant(2, -5.0); }
  Eigen::VectorXd UpperBounds() const override { return Eigen::VectorXd::Constant(2, 5.0); }
  bool Evaluate(ConstVectorRef x, VectorRef f, VectorRef) const override {
    f[0] = std::floor(((x.array() - 0.3).square().sum() + 1.0) / 1e-6) * 1e-6;
    return true;
  }
  bool Gradient(ConstVectorRef x, VectorRef grad_f, MatrixRef) const override {
    grad_f = 2.0 * (x.array() - 0.3).matrix();
    return true;
  }
};

TEST(NloptSolver, RoundOffStopKeepsItsPoint) {
  const QuantisedQuadratic problem;
  NloptOptions options;
  options.algorithm = "SLSQP";
  options.initial_point = Eigen::Vector2d(-2.0, 3.0);
  options.relative_xtol = 0.0;
  options.relative_ftol = 0.0;
  NloptSolver solver(options);
  const Summary summary = solver.Solve(problem);
  ASSERT_EQ(solver.last_result(), "NLOPT_ROUNDOFF_LIMITED") << summary.BriefReport();
  EXPECT_EQ(summary.termination, TerminationType::kConverged);
  EXPECT_NE(summary.message.find("round-off limited"), std::string::npos) << summary.message;
  ASSERT_TRUE(summary.IsSolutionUsable());
  EXPECT_LE((summary.solutions[0].x - Eigen::Vector2d(0.3, 0.3)).norm(), 1e-3);
  EXPECT_NEAR(summary.solutions[0].f[0], 1.0, 1e-12);
}

TEST(NloptSolver, InfeasibleProblemIsAFailureNotAConvergence) {
  const InfeasibleProblem problem;
  for (const std::string algorithm : {"COBYLA", "SLSQP"}) {
    NloptOptions options;
    options.algorithm = algorithm;
    options.initial_point = Eigen::VectorXd::Constant(1, 0.3);
    options.max_evaluations = 2000;
    const Summary summary = NloptSolver(options).Solve(problem);
    EXPECT_EQ(summary.termination, TerminationType::kFailure) << algorithm << ": " << summary.BriefReport();
    EXPECT_FALSE(summary.IsSolutionUsable());
    ASSERT_EQ(summary.solutions.size(), 1u);
    EXPECT_GT(summary.solutions[0].constraint_violation, 0.5);  // at best 1 = max(0,1-x)+max(0,x)
  }
}

TEST(NloptSolver, ExceptionInTheObjectiveIsReportedWithItsMessage) {
  // Derivative-free (objective callback), gradient-based by differences
  // (the throw happens inside a parallel stencil batch) and constrained
  // (the constraint callback evaluates first for some algorithms).
  struct Case {
    const char* algorithm;
    int constraints;
    int threads;
  };
  for (const Case c : {Case{"BOBYQA", 0, 1}, Case{"LBFGS", 0, 2}, Case{"COBYLA", 2, 1}, Case{"SLSQP", 2, 2}}) {
    SCOPED_TRACE(c.algorithm);
    const ThrowingProblem problem(12, c.constraints);
    NloptOptions options;
    options.algorithm = c.algorithm;
    options.initial_point = Eigen::Vector2d(-1.2, 1.0);
    options.finite_difference.num_threads = c.threads;
    const Summary summary = NloptSolver(options).Solve(problem);
    EXPECT_EQ(summary.termination, TerminationType::kFailure);
    EXPECT_NE(summary.message.find(std::string(ThrowingProblem::kMessage) + " 12"), std::string::npos)
        << summary.message;
    EXPECT_EQ(summary.message.find("nlopt failure"), std::string::npos) << summary.message;
    // Counts and the best point so far survive the exception.
    EXPECT_LE(summary.evaluations, 11);
    EXPECT_FALSE(summary.solutions.empty());
  }
}

TEST(NloptSolver, UnknownAlgorithmIsRefusedNamingIt) {
  const Rosenbrock rosenbrock;
  NloptOptions options;
  options.algorithm = "LN_NOSUCHTHING";
  std::string why;
  EXPECT_FALSE(options.IsValid(&why));
  EXPECT_NE(why.find("LN_NOSUCHTHING"), std::string::npos) << why;
  const Summary summary = NloptSolver(options).Solve(rosenbrock);
  EXPECT_EQ(summary.termination, TerminationType::kInvalidInput);
  EXPECT_NE(summary.message.find("'LN_NOSUCHTHING'"), std::string::npos) << summary.message;
  EXPECT_NE(summary.message.find("algorithm"), std::string::npos);
  EXPECT_THROW(ResolveNloptAlgorithm("bobyqa2"), std::invalid_argument);
  EXPECT_EQ(ResolveNloptAlgorithm("bobyqa"), "LN_BOBYQA");
  EXPECT_EQ(ResolveNloptAlgorithm("ld_slsqp"), "LD_SLSQP");
  EXPECT_EQ(ResolveNloptAlgorithm("Nelder-Mead"), "LN_NELDERMEAD");
  // Every alias resolves to an algorithm NLopt knows.
  const std::vector<std::string> names = NloptAlgorithmNames();
  for (const std::string alias : {"BOBYQA", "COBYLA", "NELDERMEAD", "CRS2", "ISRES", "DIRECT", "LBFGS",
                                  "SLSQP", "MMA", "CCSAQ", "TNEWTON", "VAR2", "MLSL", "SBPLX"}) {
    EXPECT_NE(std::find(names.begin(), names.end(), ResolveNloptAlgorithm(alias)), names.end()) << alias;
  }
}

TEST(NloptSolver, ConstraintsWithAnAlgorithmWithoutThemAreRefused) {
  const Hs071 hs071;
  const Summary summary = NloptSolver(Options("BOBYQA", hs071)).Solve(hs071);
  EXPECT_EQ(summary.termination, TerminationType::kInvalidInput);
  EXPECT_NE(summary.message.find("LN_BOBYQA does not support inequality constraints"), std::string::npos)
      << summary.message;
  EXPECT_NE(summary.message.find("LN_COBYLA"), std::string::npos);
}

TEST(NloptSolver, BadInputIsRefusedNamingTheField) {
  const Rosenbrock rosenbrock;
  NloptOptions options = Options("BOBYQA", rosenbrock);
  options.initial_point = Eigen::Vector2d(0.0, 7.0);
  Summary s = NloptSolver(options).Solve(rosenbrock);
  EXPECT_EQ(s.termination, TerminationType::kInvalidInput);
  EXPECT_NE(s.message.find("initial_point[1]: expected a value in [-5, 5], got 7"), std::string::npos) << s.message;
  options = Options("BOBYQA", rosenbrock);
  options.max_evaluations = 0;
  s = NloptSolver(options).Solve(rosenbrock);
  EXPECT_NE(s.message.find("max_evaluations: expected a value >= 1, got 0"), std::string::npos) << s.message;
  options = Options("BOBYQA", rosenbrock);
  options.relative_xtol = -1;
  EXPECT_NE(NloptSolver(options).Solve(rosenbrock).message.find("relative_xtol"), std::string::npos);
  options = Options("BOBYQA", rosenbrock);
  options.finite_difference.relative_step = 0.0;
  EXPECT_NE(NloptSolver(options).Solve(rosenbrock).message.find("relative_step"), std::string::npos);
  // Two objectives: NLopt minimises one.
  const Zdt zdt1(1);
  s = NloptSolver(NloptOptions{}).Solve(zdt1);
  EXPECT_EQ(s.termination, TerminationType::kInvalidInput);
  EXPECT_NE(s.message.find("one objective"), std::string::npos) << s.message;
}

TEST(NloptSolver, StoppingOptionsTakeEffect) {
  const Rosenbrock rosenbrock;
  // stop_value ends the run as soon as it is reached.
  NloptOptions options = Options("BOBYQA", rosenbrock);
  options.stop_value = 1e-2;
  Summary s = NloptSolver(options).Solve(rosenbrock);
  EXPECT_EQ(s.termination, TerminationType::kConverged);
  EXPECT_NE(s.message.find("stop_value"), std::string::npos) << s.message;
  EXPECT_LE(s.solutions[0].f[0], 1e-2);
  EXPECT_GT(s.solutions[0].f[0], 1e-6);
  // A loose x tolerance stops earlier than a tight one.
  options = Options("NELDERMEAD", rosenbrock);
  const std::int64_t tight = NloptSolver(options).Solve(rosenbrock).evaluations;
  options.relative_xtol = 1e-3;
  options.relative_ftol = 0.0;
  s = NloptSolver(options).Solve(rosenbrock);
  EXPECT_NE(s.message.find("x tolerance"), std::string::npos) << s.message;
  EXPECT_LT(s.evaluations, tight);
  // An absolute f tolerance likewise.
  options = Options("NELDERMEAD", rosenbrock);
  options.relative_xtol = 0.0;
  options.relative_ftol = 0.0;
  options.absolute_ftol = 1e-3;
  s = NloptSolver(options).Solve(rosenbrock);
  EXPECT_NE(s.message.find("f tolerance"), std::string::npos) << s.message;
  EXPECT_LT(s.evaluations, tight);
  // The initial step sets how far BOBYQA's first 2n + 1 trial points reach.
  const BoundedQuadratic quadratic;
  options = Options("BOBYQA", quadratic);
  options.max_evaluations = 9;
  const Summary default_step = NloptSolver(options).Solve(quadratic);
  options.initial_step = Eigen::VectorXd::Constant(4, 1e-3);
  const Summary small_step = NloptSolver(options).Solve(quadratic);
  EXPECT_LE(small_step.solutions[0].x.lpNorm<Eigen::Infinity>(), 1e-3 + 1e-12);
  EXPECT_GE(default_step.solutions[0].x.lpNorm<Eigen::Infinity>(), 0.1);
  // A population changes CRS2's run.
  options = Options("CRS2", rosenbrock);
  options.max_evaluations = 300;
  const Summary crs_default = NloptSolver(options).Solve(rosenbrock);
  options.population = 200;
  const Summary crs_200 = NloptSolver(options).Solve(rosenbrock);
  EXPECT_NE(crs_default.solutions[0].x, crs_200.solutions[0].x);
}

// Sleeps a little in every evaluation, to test the time limit.
class SlowSphere final : public Problem {
 public:
  int NumObjectives() const override { return 1; }
  Eigen::VectorXd LowerBounds() const override { return Eigen::VectorXd::Constant(2, -1.0); }
  Eigen::VectorXd UpperBounds() const override { return Eigen::VectorXd::Constant(2, 1.0); }
  bool Evaluate(ConstVectorRef x, VectorRef f, VectorRef) const override {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
    f[0] = (x.array() - 0.3).square().sum();
    return true;
  }
};

TEST(NloptSolver, TimeLimitAndStopFlagEndTheRun) {
  const SlowSphere sphere;
  NloptOptions options;
  options.algorithm = "CRS2";
  options.max_time_s = 0.1;
  options.relative_xtol = 0.0;
  options.relative_ftol = 0.0;
  Summary s = NloptSolver(options).Solve(sphere);
  EXPECT_EQ(s.termination, TerminationType::kMaxEvaluations);
  EXPECT_NE(s.message.find("time limit max_time_s = 0.1"), std::string::npos) << s.message;
  EXPECT_LT(s.wall_time_s, 1.0);
  EXPECT_TRUE(s.IsSolutionUsable());
  std::atomic<bool> stop{true};
  options.max_time_s = 0.0;
  options.stop_requested = &stop;
  s = NloptSolver(options).Solve(sphere);
  EXPECT_EQ(s.termination, TerminationType::kUserRequested);
  EXPECT_EQ(s.evaluations, 0);
}

TEST(NloptSolver, SummaryBeforeSolveSaysNotRunAndHistoryIsMonotone) {
  EXPECT_EQ(Summary{}.BriefReport(), "Solve was not called.");
  const Rosenbrock rosenbrock;
  const Summary s = NloptSolver(Options("SLSQP", rosenbrock)).Solve(rosenbrock);
  ASSERT_FALSE(s.history.empty());
  EXPECT_EQ(s.history.front().iteration, 0);
  EXPECT_DOUBLE_EQ(s.history.front().best_objective, 24.2);  // f at (-1.2, 1)
  for (std::size_t k = 1; k < s.history.size(); ++k) {
    EXPECT_LE(s.history[k].best_objective, s.history[k - 1].best_objective);
    EXPECT_GE(s.history[k].evaluations, s.history[k - 1].evaluations);
  }
  EXPECT_DOUBLE_EQ(s.history.back().best_objective, s.solutions[0].f[0]);
}

}  // namespace
}  // namespace sera::solvers
