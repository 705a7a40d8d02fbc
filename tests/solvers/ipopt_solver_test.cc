// IpoptSolver: the shared fixtures solved to tolerance (exact and
// finite-difference gradients), iteration and evaluation limits, an
// infeasible problem, exceptions kept across the callbacks, and options by
// name (unknown, wrong type, out of range, applied).
#include "sera/solvers/ipopt_solver.h"

#include <atomic>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <unistd.h>

#include <gtest/gtest.h>

#include "sera/solvers/benchmark_problems.h"
#include "tests/solvers/single_objective_test_fixtures.h"

namespace sera::solvers {
namespace {

using fixtures::ExpectSolved;
using fixtures::InfeasibleProblem;
using fixtures::ThrowingProblem;
using fixtures::WithoutGradient;

IpoptOptions Options(const SingleObjectiveBenchmark& problem) {
  IpoptOptions options;
  options.initial_point = problem.StartingPoint();
  return options;
}

TEST(IpoptSolver, SolvesTheSharedFixtures) {
  for (const std::string& name : SingleObjectiveBenchmarkNames()) {
    const auto problem = MakeSingleObjectiveBenchmark(name);
    const WithoutGradient hidden(*problem);
    for (const Problem* p : {static_cast<const Problem*>(problem.get()), static_cast<const Problem*>(&hidden)}) {
      SCOPED_TRACE(p->Name());
      IpoptSolver solver(Options(*problem));
      const Summary summary = solver.Solve(*p);
      EXPECT_EQ(summary.termination, TerminationType::kConverged) << summary.BriefReport();
      EXPECT_EQ(solver.last_status(), "Solve_Succeeded");
      // Ipopt relaxes bounds and constraints by 1e-8 (bound_relax_factor).
      ExpectSolved(summary, *problem, 1e-6, 1e-5, 1e-7);
      EXPECT_EQ(summary.solver_name, "ipopt");
      EXPECT_GT(summary.iterations, 0);
      EXPECT_EQ(static_cast<std::int64_t>(summary.history.size()) <= summary.evaluations, true);
    }
  }
}

TEST(IpoptSolver, IterationLimitIsReported) {
  const Rosenbrock rosenbrock;
  IpoptOptions options = Options(rosenbrock);
  options.max_iterations = 3;
  const Summary summary = IpoptSolver(options).Solve(rosenbrock);
  EXPECT_EQ(summary.termination, TerminationType::kMaxIterations) << summary.BriefReport();
  EXPECT_EQ(summary.iterations, 3);
  EXPECT_TRUE(summary.IsSolutionUsable());
  EXPECT_LT(summary.solutions[0].f[0], 24.2);  // better than the start
}

TEST(IpoptSolver, EvaluationBudgetCountsStencilsAndIsNeverExceeded) {
  const Rosenbrock rosenbrock;
  const WithoutGradient hidden(rosenbrock);
  for (std::int64_t budget : {5, 17, 40}) {
    IpoptOptions options = Options(rosenbrock);
    options.max_evaluations = budget;
    const Summary summary = IpoptSolver(options).Solve(hidden);
    EXPECT_EQ(summary.termination, TerminationType::kMaxEvaluations) << summary.BriefReport();
    EXPECT_LE(summary.evaluations, budget);
    EXPECT_GT(summary.evaluations, budget - 5);  // one point and its stencil cost 5
    EXPECT_TRUE(summary.IsSolutionUsable());
    EXPECT_NE(summary.message.find("max_evaluations = " + std::to_string(budget)), std::string::npos);
  }
}

TEST(IpoptSolver, InfeasibleProblemIsReportedAsSuch) {
  const InfeasibleProblem problem;
  IpoptOptions options;
  options.initial_point = Eigen::VectorXd::Constant(1, 0.3);
  IpoptSolver solver(options);
  const Summary summary = solver.Solve(problem);
  EXPECT_EQ(summary.termination, TerminationType::kFailure);
  EXPECT_NE(summary.message.find("infeasible"), std::string::npos) << summary.message;
  EXPECT_EQ(solver.last_status(), "Infeasible_Problem_Detected");
  EXPECT_FALSE(summary.IsSolutionUsable());
}

TEST(IpoptSolver, ExceptionInTheObjectiveIsReportedWithItsMessage) {
  for (int constraints : {0, 2}) {
    for (int threads : {1, 2}) {
      SCOPED_TRACE(std::to_string(constraints) + " constraints, " + std::to_string(threads) + " threads");
      const ThrowingProblem problem(12, constraints);
      IpoptOptions options;
      options.initial_point = Eigen::Vector2d(-1.2, 1.0);
      options.finite_difference.num_threads = threads;
      const Summary summary = IpoptSolver(options).Solve(problem);
      EXPECT_EQ(summary.termination, TerminationType::kFailure);
      EXPECT_NE(summary.message.find(std::string(ThrowingProblem::kMessage) + " 12"), std::string::npos)
          << summary.message;
      EXPECT_LE(summary.evaluations, 11);
      EXPECT_FALSE(summary.solutions.empty());
    }
  }
}

TEST(IpoptSolver, UnknownOrBadNamedOptionsAreRefusedNamingThem) {
  const Rosenbrock rosenbrock;
  struct Case {
    const char* name;
    const char* value;
    const char* expected;
  };
  for (const Case c : {Case{"no_such_option", "1", "unknown Ipopt option 'no_such_option'"},
                       Case{"mu_strategy", "sideways", "ipopt_options['mu_strategy']: expected one of monotone adaptive, got 'sideways'"},
                       Case{"max_cpu_time", "soon", "ipopt_options['max_cpu_time']: expected a number, got 'soon'"},
                       Case{"acceptable_iter", "-3", "ipopt_options['acceptable_iter']: expected an integer in [0, +inf), got -3"},
                       Case{"acceptable_iter", "2.5", "expected an integer, got '2.5'"},
                       Case{"tol", "1e-3", "set it through IpoptOptions::tolerance"},
                       Case{"hessian_approximation", "exact", "expected limited-memory"}}) {
    IpoptOptions options = Options(rosenbrock);
    options.ipopt_options[c.name] = c.value;
    const Summary summary = IpoptSolver(options).Solve(rosenbrock);
    EXPECT_EQ(summary.termination, TerminationType::kInvalidInput) << c.name;
    EXPECT_NE(summary.message.find(c.expected), std::string::npos) << summary.message;
    EXPECT_EQ(summary.evaluations, 0);
  }
}

TEST(IpoptSolver, NamedOptionsTakeEffect) {
  const Rosenbrock rosenbrock;
  // A history of one pair makes L-BFGS a poorer model: more iterations.
  IpoptOptions options = Options(rosenbrock);
  const Summary default_history = IpoptSolver(options).Solve(rosenbrock);
  options.ipopt_options["limited_memory_max_history"] = "1";
  const Summary short_history = IpoptSolver(options).Solve(rosenbrock);
  ASSERT_EQ(short_history.termination, TerminationType::kConverged) << short_history.BriefReport();
  EXPECT_GT(short_history.iterations, default_history.iterations);
  // output_file: Ipopt's own log, written only when asked for.
  const std::filesystem::path log =
      std::filesystem::temp_directory_path() / ("sera_ipopt_test_" + std::to_string(::getpid()) + ".log");
  options = Options(rosenbrock);
  options.ipopt_options["output_file"] = log.string();
  ASSERT_EQ(IpoptSolver(options).Solve(rosenbrock).termination, TerminationType::kConverged);
  std::ifstream in(log);
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_NE(text.str().find("EXIT: Optimal Solution Found"), std::string::npos);
  std::filesystem::remove(log);
  // Typed fields: a looser tolerance stops earlier.
  options = Options(rosenbrock);
  options.tolerance = 1e-3;
  EXPECT_LT(IpoptSolver(options).Solve(rosenbrock).iterations, default_history.iterations);
}

TEST(IpoptSolver, BadInputIsRefusedNamingTheField) {
  const Rosenbrock rosenbrock;
  IpoptOptions options = Options(rosenbrock);
  options.initial_point = Eigen::Vector3d(0, 0, 0);
  Summary s = IpoptSolver(options).Solve(rosenbrock);
  EXPECT_EQ(s.termination, TerminationType::kInvalidInput);
  EXPECT_NE(s.message.find("initial_point: expected 2 values, got 3"), std::string::npos) << s.message;
  options = Options(rosenbrock);
  options.tolerance = 0.0;
  s = IpoptSolver(options).Solve(rosenbrock);
  EXPECT_NE(s.message.find("tolerance: expected a finite value > 0, got 0"), std::string::npos) << s.message;
  options = Options(rosenbrock);
  options.max_evaluations = -1;
  EXPECT_NE(IpoptSolver(options).Solve(rosenbrock).message.find("max_evaluations"), std::string::npos);
  const Zdt zdt1(1);
  s = IpoptSolver(IpoptOptions{}).Solve(zdt1);
  EXPECT_EQ(s.termination, TerminationType::kInvalidInput);
  EXPECT_NE(s.message.find("one objective"), std::string::npos) << s.message;
}

TEST(IpoptSolver, StopFlagEndsTheRun) {
  const Rosenbrock rosenbrock;
  std::atomic<bool> stop{true};
  IpoptOptions options = Options(rosenbrock);
  options.stop_requested = &stop;
  const Summary s = IpoptSolver(options).Solve(rosenbrock);
  EXPECT_EQ(s.termination, TerminationType::kUserRequested) << s.BriefReport();
  EXPECT_EQ(s.evaluations, 0);
}

}  // namespace
}  // namespace sera::solvers
