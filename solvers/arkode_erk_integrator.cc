#include "sera/solvers/arkode_erk_integrator.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include <arkode/arkode_erkstep.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>

namespace sera::solvers {
namespace {

int ArkodeRightHandSide(realtype t, N_Vector y, N_Vector y_dot, void* user_data) {
  auto* data = static_cast<ArkodeErkIntegrator::CallbackData*>(user_data);
  const long n = N_VGetLength_Serial(y);
  const double* y_ptr = N_VGetArrayPointer(y);
  for (long i = 0; i < n; ++i) data->x[i] = y_ptr[i];
  ++*data->evaluations;
  try {
    if (!data->system->Derivative(t, data->x, data->x_dot)) {
      data->derivative_failed = true;
      return -1;
    }
  } catch (...) {
    data->error = std::current_exception();
    return -1;
  }
  double* out = N_VGetArrayPointer(y_dot);
  for (long i = 0; i < n; ++i) out[i] = data->x_dot[i];
  return 0;
}

void KeepMessage(int, const char*, const char*, char* message, void* user_data) {
  *static_cast<std::string*>(user_data) = message ? message : "";
}

}  // namespace

struct ArkodeErkIntegrator::Handles {
  SUNContext context = nullptr;
  N_Vector y = nullptr;
  void* arkode = nullptr;
  int dimension = 0;
  ~Handles() {
    if (arkode) ERKStepFree(&arkode);
    if (y) N_VDestroy(y);
    if (context) SUNContext_Free(&context);
  }
};

bool ArkodeErkOptions::IsValid(std::string* why) const {
  auto fail = [&](const std::string& message) {
    if (why) *why = message;
    return false;
  };
  if (!(relative_tolerance > 0 && relative_tolerance < 1))
    return fail("arkode relative_tolerance: expected 0 < rtol < 1, got " + std::to_string(relative_tolerance));
  if (!(absolute_tolerance > 0 && absolute_tolerance < 1))
    return fail("arkode absolute_tolerance: expected 0 < atol < 1, got " + std::to_string(absolute_tolerance));
  if (max_steps_per_interval < 1)
    return fail("arkode max_steps_per_interval: expected >= 1, got " + std::to_string(max_steps_per_interval));
  return true;
}

ArkodeErkIntegrator::ArkodeErkIntegrator(const ArkodeErkOptions& options) : options_(options) {
  std::string why;
  if (!options_.IsValid(&why)) throw std::invalid_argument(why);
  callback_.evaluations = &derivative_evaluations_;
}

ArkodeErkIntegrator::~ArkodeErkIntegrator() = default;

std::string ArkodeErkIntegrator::Name() const {
  char buffer[96];
  std::snprintf(buffer, sizeof buffer, "arkode-erk-%s(rtol %.0e, atol %.0e)",
                options_.table == ArkodeErkTable::kDormandPrince745 ? "dp745" : "bs423",
                options_.relative_tolerance, options_.absolute_tolerance);
  return buffer;
}

void ArkodeErkIntegrator::Allocate(int n, double t0, const Eigen::VectorXd& x) {
  auto h = std::make_unique<Handles>();
  auto check = [](bool ok, const char* what) {
    if (!ok) throw std::runtime_error(std::string("ARKODE set-up failed: ") + what);
  };
  check(SUNContext_Create(nullptr, &h->context) == 0, "SUNContext_Create");
  h->y = N_VNew_Serial(n, h->context);
  check(h->y != nullptr, "N_VNew_Serial");
  for (int i = 0; i < n; ++i) NV_Ith_S(h->y, i) = x[i];
  h->arkode = ERKStepCreate(ArkodeRightHandSide, t0, h->y, h->context);
  check(h->arkode != nullptr, "ERKStepCreate");
  check(ERKStepSetErrHandlerFn(h->arkode, KeepMessage, &last_error_) == ARK_SUCCESS, "ERKStepSetErrHandlerFn");
  check(ERKStepSStolerances(h->arkode, options_.relative_tolerance, options_.absolute_tolerance) == ARK_SUCCESS,
        "ERKStepSStolerances");
  check(ERKStepSetUserData(h->arkode, &callback_) == ARK_SUCCESS, "ERKStepSetUserData");
  check(ERKStepSetMaxNumSteps(h->arkode, options_.max_steps_per_interval) == ARK_SUCCESS, "ERKStepSetMaxNumSteps");
  const ARKODE_ERKTableID table = options_.table == ArkodeErkTable::kDormandPrince745
                                      ? ARKODE_DORMAND_PRINCE_7_4_5
                                      : ARKODE_BOGACKI_SHAMPINE_4_2_3;
  check(ERKStepSetTableNum(h->arkode, table) == ARK_SUCCESS, "ERKStepSetTableNum");
  h->dimension = n;
  handles_ = std::move(h);
}

IntegrationStatus ArkodeErkIntegrator::Integrate(OdeSystem& system, double t0, double t1, Eigen::VectorXd& x) {
  const int n = system.Dimension();
  callback_.system = &system;
  callback_.x.resize(n);
  callback_.x_dot.resize(n);
  callback_.error = nullptr;
  callback_.derivative_failed = false;
  last_error_.clear();
  if (!x.allFinite()) return IntegrationStatus::kNonFinite;
  if (!handles_ || handles_->dimension != n) Allocate(n, t0, x);
  for (int i = 0; i < n; ++i) NV_Ith_S(handles_->y, i) = x[i];
  // Reset keeps the options and the counters and drops the method's history.
  if (ERKStepReset(handles_->arkode, t0, handles_->y) != ARK_SUCCESS) return IntegrationStatus::kSolverFailed;
  if (ERKStepSetInitStep(handles_->arkode, h_next_ > 0.0 ? std::min(h_next_, t1 - t0) : t1 - t0) != ARK_SUCCESS)
    return IntegrationStatus::kSolverFailed;
  if (ERKStepSetStopTime(handles_->arkode, t1) != ARK_SUCCESS) return IntegrationStatus::kSolverFailed;
  long steps_before = 0;
  ERKStepGetNumSteps(handles_->arkode, &steps_before);
  double t_reached = t0;
  const int flag = ERKStepEvolve(handles_->arkode, t1, handles_->y, &t_reached, ARK_NORMAL);
  long steps_after = 0;
  ERKStepGetNumSteps(handles_->arkode, &steps_after);
  internal_steps_ += steps_after - steps_before;
  double h_last = 0.0;
  if (ERKStepGetCurrentStep(handles_->arkode, &h_last) == ARK_SUCCESS && h_last > 0.0) h_next_ = h_last;
  if (callback_.error) std::rethrow_exception(callback_.error);
  if (callback_.derivative_failed) return IntegrationStatus::kDerivativeFailed;
  if (flag < 0) return IntegrationStatus::kSolverFailed;
  for (int i = 0; i < n; ++i) x[i] = NV_Ith_S(handles_->y, i);
  if (!x.allFinite()) return IntegrationStatus::kNonFinite;
  return IntegrationStatus::kSuccess;
}

}  // namespace sera::solvers
