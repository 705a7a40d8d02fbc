#include "sera/solvers/ode_integrator.h"

namespace sera::solvers {

const char* ToString(IntegrationStatus status) {
  switch (status) {
    case IntegrationStatus::kSuccess: return "success";
    case IntegrationStatus::kDerivativeFailed: return "derivative_failed";
    case IntegrationStatus::kNonFinite: return "non_finite";
    case IntegrationStatus::kSolverFailed: return "solver_failed";
  }
  return "unknown";
}

}  // namespace sera::solvers
