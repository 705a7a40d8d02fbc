#include "sera/solvers/cvode_integrator.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

namespace sera::solvers {
namespace {

int CvodeRightHandSide(realtype t, N_Vector y, N_Vector y_dot, void* user_data) {
  auto* data = static_cast<CvodeIntegrator::CallbackData*>(user_data);
  const long n = N_VGetLength_Serial(y);
  const double* y_ptr = N_VGetArrayPointer(y);
  for (long i = 0; i < n; ++i) data->x[i] = y_ptr[i];
  ++*data->evaluations;
  try {
    if (!data->system->Derivative(t, data->x, data->x_dot)) {
      data->derivative_failed = true;
      return -1;  // unrecoverable: the model cannot be evaluated here
    }
  } catch (...) {
    data->error = std::current_exception();
    return -1;
  }
  double* out = N_VGetArrayPointer(y_dot);
  for (long i = 0; i < n; ++i) {
    if (!std::isfinite(data->x_dot[i])) return 1;  // recoverable: CVODE retries a smaller step
    out[i] = data->x_dot[i];
  }
  return 0;
}

// CVODE reports errors through this handler; the status carries them instead.
void SilentErrorHandler(int, const char*, const char*, char* message, void* user_data) {
  auto* last_error = static_cast<std::string*>(user_data);
  *last_error = message ? message : "";
}

}  // namespace

struct CvodeIntegrator::Handles {
  SUNContext context = nullptr;
  N_Vector y = nullptr;
  SUNMatrix matrix = nullptr;
  SUNLinearSolver linear_solver = nullptr;
  SUNNonlinearSolver nonlinear_solver = nullptr;
  void* cvode = nullptr;
  int dimension = 0;
  // Freed in reverse order of creation; the context last.
  ~Handles() {
    if (cvode) CVodeFree(&cvode);
    if (nonlinear_solver) SUNNonlinSolFree(nonlinear_solver);
    if (linear_solver) SUNLinSolFree(linear_solver);
    if (matrix) SUNMatDestroy(matrix);
    if (y) N_VDestroy(y);
    if (context) SUNContext_Free(&context);
  }
};

bool CvodeOptions::IsValid(std::string* why) const {
  auto fail = [&](const std::string& message) {
    if (why) *why = message;
    return false;
  };
  if (!(relative_tolerance > 0 && relative_tolerance < 1))
    return fail("cvode relative_tolerance: expected 0 < rtol < 1, got " + std::to_string(relative_tolerance));
  if (!(absolute_tolerance > 0 && absolute_tolerance < 1))
    return fail("cvode absolute_tolerance: expected 0 < atol < 1, got " + std::to_string(absolute_tolerance));
  if (max_steps_per_interval < 1)
    return fail("cvode max_steps_per_interval: expected >= 1, got " + std::to_string(max_steps_per_interval));
  return true;
}

CvodeIntegrator::CvodeIntegrator(const CvodeOptions& options) : options_(options) {
  std::string why;
  if (!options_.IsValid(&why)) throw std::invalid_argument(why);
  callback_.evaluations = &derivative_evaluations_;
}

CvodeIntegrator::~CvodeIntegrator() = default;

std::string CvodeIntegrator::Name() const {
  char buffer[96];
  std::snprintf(buffer, sizeof buffer, "cvode-%s(rtol %.0e, atol %.0e)",
                options_.method == CvodeMethod::kBdf ? "bdf" : "adams",
                options_.relative_tolerance, options_.absolute_tolerance);
  return buffer;
}

void CvodeIntegrator::Allocate(int n, double t0, const Eigen::VectorXd& x) {
  auto h = std::make_unique<Handles>();
  auto check = [](bool ok, const char* what) {
    if (!ok) throw std::runtime_error(std::string("CVODE set-up failed: ") + what);
  };
  check(SUNContext_Create(nullptr, &h->context) == 0, "SUNContext_Create");
  h->y = N_VNew_Serial(n, h->context);
  check(h->y != nullptr, "N_VNew_Serial");
  for (int i = 0; i < n; ++i) NV_Ith_S(h->y, i) = x[i];
  const int lmm = options_.method == CvodeMethod::kBdf ? CV_BDF : CV_ADAMS;
  h->cvode = CVodeCreate(lmm, h->context);
  check(h->cvode != nullptr, "CVodeCreate");
  check(CVodeInit(h->cvode, CvodeRightHandSide, t0, h->y) == CV_SUCCESS, "CVodeInit");
  check(CVodeSetErrHandlerFn(h->cvode, SilentErrorHandler, &last_error_) == CV_SUCCESS,
        "CVodeSetErrHandlerFn");
  check(CVodeSStolerances(h->cvode, options_.relative_tolerance, options_.absolute_tolerance) ==
            CV_SUCCESS,
        "CVodeSStolerances");
  check(CVodeSetUserData(h->cvode, &callback_) == CV_SUCCESS, "CVodeSetUserData");
  check(CVodeSetMaxNumSteps(h->cvode, options_.max_steps_per_interval) == CV_SUCCESS,
        "CVodeSetMaxNumSteps");
  if (options_.method == CvodeMethod::kBdf) {
    h->matrix = SUNDenseMatrix(n, n, h->context);
    check(h->matrix != nullptr, "SUNDenseMatrix");
    h->linear_solver = SUNLinSol_Dense(h->y, h->matrix, h->context);
    check(h->linear_solver != nullptr, "SUNLinSol_Dense");
    // No Jacobian function: CVODE builds the Newton matrix by its own
    // difference quotients; the dynamics themselves stay exact.
    check(CVodeSetLinearSolver(h->cvode, h->linear_solver, h->matrix) == CV_SUCCESS,
          "CVodeSetLinearSolver");
  } else {
    h->nonlinear_solver = SUNNonlinSol_FixedPoint(h->y, 0, h->context);
    check(h->nonlinear_solver != nullptr, "SUNNonlinSol_FixedPoint");
    check(CVodeSetNonlinearSolver(h->cvode, h->nonlinear_solver) == CV_SUCCESS,
          "CVodeSetNonlinearSolver");
  }
  h->dimension = n;
  handles_ = std::move(h);
}

IntegrationStatus CvodeIntegrator::Integrate(OdeSystem& system, double t0, double t1,
                                             Eigen::VectorXd& x) {
  const int n = system.Dimension();
  callback_.system = &system;
  callback_.x.resize(n);
  callback_.x_dot.resize(n);
  callback_.error = nullptr;
  callback_.derivative_failed = false;
  last_error_.clear();
  if (!x.allFinite()) return IntegrationStatus::kNonFinite;
  if (!handles_ || handles_->dimension != n) {
    Allocate(n, t0, x);
  } else {
    for (int i = 0; i < n; ++i) NV_Ith_S(handles_->y, i) = x[i];
    if (CVodeReInit(handles_->cvode, t0, handles_->y) != CV_SUCCESS) {
      return IntegrationStatus::kSolverFailed;
    }
  }
  if (CVodeSetStopTime(handles_->cvode, t1) != CV_SUCCESS) return IntegrationStatus::kSolverFailed;
  double t_reached = t0;
  const int flag = CVode(handles_->cvode, t1, handles_->y, &t_reached, CV_NORMAL);
  long steps = 0;
  CVodeGetNumSteps(handles_->cvode, &steps);
  internal_steps_ += steps;
  if (callback_.error) std::rethrow_exception(callback_.error);
  if (callback_.derivative_failed) return IntegrationStatus::kDerivativeFailed;
  if (flag < 0) return IntegrationStatus::kSolverFailed;
  for (int i = 0; i < n; ++i) x[i] = NV_Ith_S(handles_->y, i);
  if (!x.allFinite()) return IntegrationStatus::kNonFinite;
  return IntegrationStatus::kSuccess;
}

}  // namespace sera::solvers
