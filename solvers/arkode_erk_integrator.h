#pragma once
// SUNDIALS ARKODE's ERKStep (6.x) behind the OdeIntegrator interface: an
// explicit embedded Runge–Kutta pair with ARKODE's own step-size and error
// control, reset at each interval's start (the input jumps there) with the
// previous interval's last step as the first guess, and stopped exactly at the
// interval's end. The cross-check of EmbeddedRkIntegrator (our own stepper of
// the same pairs). Handles are owned by RAII, SUNContext first; an exception
// from the system is caught in the C callback and rethrown after ERKStep
// returns; a failure (too many steps, ...) is kSolverFailed with ARKODE's
// message in last_error().
//
//   ArkodeErkIntegrator erk(ArkodeErkOptions{.relative_tolerance = 1e-7});
//   auto status = erk.Integrate(system, 0.0, 0.02, x);

#include <exception>
#include <memory>

#include "sera/solvers/ode_integrator.h"

namespace sera::solvers {

enum class ArkodeErkTable { kDormandPrince745, kBogackiShampine423 };

struct ArkodeErkOptions {
  ArkodeErkTable table = ArkodeErkTable::kDormandPrince745;
  double relative_tolerance = 1e-7;
  double absolute_tolerance = 1e-9;
  long max_steps_per_interval = 10000;
  bool IsValid(std::string* why) const;
};

class ArkodeErkIntegrator final : public OdeIntegrator {
 public:
  /// Throws std::invalid_argument when the options are invalid.
  explicit ArkodeErkIntegrator(const ArkodeErkOptions& options = {});
  ~ArkodeErkIntegrator() override;
  ArkodeErkIntegrator(const ArkodeErkIntegrator&) = delete;
  ArkodeErkIntegrator& operator=(const ArkodeErkIntegrator&) = delete;

  IntegrationStatus Integrate(OdeSystem& system, double t0, double t1, Eigen::VectorXd& x) override;
  std::string Name() const override;
  void Reset() override { h_next_ = 0.0; }
  /// Internal ERKStep steps since construction.
  long internal_steps() const { return internal_steps_; }

  // Callback state; public only for the C trampoline in the .cc.
  struct CallbackData {
    OdeSystem* system = nullptr;
    Eigen::VectorXd x, x_dot;
    long* evaluations = nullptr;
    std::exception_ptr error;
    bool derivative_failed = false;
  };

 private:
  struct Handles;
  void Allocate(int dimension, double t0, const Eigen::VectorXd& x);

  ArkodeErkOptions options_;
  std::unique_ptr<Handles> handles_;
  long internal_steps_ = 0;
  double h_next_ = 0.0;
  CallbackData callback_;
};

}  // namespace sera::solvers
