// The `sera` Python module: bindings over sera's library functions and its
// Problem/Solver abstraction; it holds no logic of its own. C++ exceptions map
// to Python's through pybind11's table: std::invalid_argument (bad input,
// whose message names the field and the allowed range) -> ValueError,
// std::out_of_range -> IndexError, any other std::exception -> RuntimeError.
#include <pybind11/pybind11.h>

#include "bindings.h"
#include "sera/version.h"

PYBIND11_MODULE(sera, m) {
  m.doc() = "sera: robot autonomy as optimization problems (PID auto-tuning, NSGA-II, "
            "NLopt, Ipopt, recovery and value-of-learning experiments).";
  m.attr("__version__") = SERA_VERSION;
  sera::python::BindSolvers(m);
  sera::python::BindSimulate(m);
  sera::python::BindTuningProblem(m);
  sera::python::BindTune(m);
  pybind11::module_ learn = m.def_submodule("learn", "The learning experiments of seed ch. 2, 3 and 4.");
  sera::python::BindLearn(learn);
  sera::python::BindReflect(learn);
}
