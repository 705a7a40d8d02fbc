#pragma once
// Ctrl-C during a long C++ run that holds no GIL: an NSGA-II observer that,
// after each generation, takes the GIL and asks Python whether a signal is
// pending; if so it keeps the KeyboardInterrupt and stops the run there, so
// the caller can finish its bookkeeping (a checkpoint, a run folder) and then
// rethrow it. The C++ loop never returns to the interpreter on its own.
#include <exception>

#include <pybind11/pybind11.h>

#include "sera/solvers/nsga2.h"

namespace sera::python {

class InterruptObserver final : public solvers::Nsga2Observer {
 public:
  solvers::ObserverAction OnGeneration(const solvers::Nsga2State& /*state*/) override {
    pybind11::gil_scoped_acquire gil;
    if (PyErr_CheckSignals() == 0) return solvers::ObserverAction::kContinue;
    error_ = std::make_exception_ptr(pybind11::error_already_set());
    return solvers::ObserverAction::kStop;
  }
  // Rethrows the pending KeyboardInterrupt, if any (with the GIL held).
  void RethrowIfInterrupted() const {
    if (error_) std::rethrow_exception(error_);
  }

 private:
  std::exception_ptr error_;
};

}  // namespace sera::python
