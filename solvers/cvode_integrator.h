#pragma once
// SUNDIALS CVODE (6.x) behind the OdeIntegrator interface: variable-order BDF
// with Newton iterations and a dense direct linear solver (for stiff systems,
// e.g. the actuator-lag variant), or Adams–Moulton with fixed-point iterations.
// Every SUNDIALS handle, the SUNContext first among them, is owned by RAII.
// The integrator is re-initialised at each interval's start (the input jumps
// there) and stops exactly at the interval's end. A CVODE failure is returned
// as a status; an exception thrown by the system is caught inside the C
// callback and rethrown after CVODE returns.
//
//   CvodeIntegrator cvode(CvodeOptions{.method = CvodeMethod::kBdf, .relative_tolerance = 1e-10});
//   auto status = cvode.Integrate(system, 0.0, 0.02, x);

#include <exception>
#include <memory>

#include "sera/solvers/ode_integrator.h"

namespace sera::solvers {

enum class CvodeMethod { kBdf, kAdams };

struct CvodeOptions {
  CvodeMethod method = CvodeMethod::kBdf;
  double relative_tolerance = 1e-8;
  double absolute_tolerance = 1e-10;
  long max_steps_per_interval = 20000;
  bool IsValid(std::string* why) const;
};

class CvodeIntegrator final : public OdeIntegrator {
 public:
  /// Throws std::invalid_argument when the options are invalid.
  explicit CvodeIntegrator(const CvodeOptions& options = {});
  ~CvodeIntegrator() override;
  CvodeIntegrator(const CvodeIntegrator&) = delete;
  CvodeIntegrator& operator=(const CvodeIntegrator&) = delete;

  IntegrationStatus Integrate(OdeSystem& system, double t0, double t1,
                              Eigen::VectorXd& x) override;
  std::string Name() const override;

  /// Internal CVODE steps taken since construction.
  long internal_steps() const { return internal_steps_; }

 private:
  struct Handles;
  void Allocate(int dimension, double t0, const Eigen::VectorXd& x);

  CvodeOptions options_;
  std::unique_ptr<Handles> handles_;
  long internal_steps_ = 0;

 public:
  // Callback state; public only for the C trampoline in the .cc.
  struct CallbackData {
    OdeSystem* system = nullptr;
    Eigen::VectorXd x, x_dot;
    long* evaluations = nullptr;
    std::exception_ptr error;
    bool derivative_failed = false;
  };

 private:
  CallbackData callback_;
};

}  // namespace sera::solvers
