#include "sera/solvers/solver.h"

#include <chrono>
#include <cstdio>
#include <exception>
#include <string>

namespace sera::solvers {

const char* TerminationTypeName(TerminationType type) {
  switch (type) {
    case TerminationType::kNotRun: return "not_run";
    case TerminationType::kMaxIterations: return "max_iterations";
    case TerminationType::kMaxEvaluations: return "max_evaluations";
    case TerminationType::kConverged: return "converged";
    case TerminationType::kUserRequested: return "user_requested";
    case TerminationType::kInvalidInput: return "invalid_input";
    case TerminationType::kFailure: return "failure";
  }
  return "unknown";
}

bool Summary::IsSolutionUsable() const {
  const bool ended_normally = termination == TerminationType::kMaxIterations ||
                              termination == TerminationType::kMaxEvaluations ||
                              termination == TerminationType::kConverged ||
                              termination == TerminationType::kUserRequested;
  return ended_normally && !solutions.empty();
}

std::string Summary::BriefReport() const {
  if (termination == TerminationType::kNotRun) return message;
  int feasible = 0;
  for (const Solution& solution : solutions) feasible += solution.feasible() ? 1 : 0;
  char buffer[512];
  std::snprintf(buffer, sizeof(buffer),
                "%s on %s: %s (%s); %zu solution(s), %d feasible; %d iterations, %lld "
                "evaluations (%lld failed), %.3f s",
                solver_name.c_str(), problem_name.c_str(), TerminationTypeName(termination),
                message.c_str(), solutions.size(), feasible, iterations,
                static_cast<long long>(evaluations), static_cast<long long>(failed_evaluations),
                wall_time_s);
  return buffer;
}

Summary Solver::Solve(const Problem& problem) {
  Summary summary;
  summary.solver_name = Name();
  const auto start = std::chrono::steady_clock::now();
  auto elapsed = [&start] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  try {
    summary.problem_name = problem.Name();
    std::string why;
    if (!CheckProblem(problem, &why) || !ValidateOptions(problem, &why)) {
      summary.termination = TerminationType::kInvalidInput;
      summary.message = why;
      summary.wall_time_s = elapsed();
      return summary;
    }
    summary.message.clear();
    DoSolve(problem, &summary);
  } catch (const std::exception& e) {
    summary.termination = TerminationType::kFailure;
    summary.message = std::string("exception: ") + e.what();
  } catch (...) {
    summary.termination = TerminationType::kFailure;
    summary.message = "unknown exception";
  }
  summary.wall_time_s = elapsed();
  return summary;
}

}  // namespace sera::solvers
