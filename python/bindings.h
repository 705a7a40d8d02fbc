#pragma once
// The parts of the `sera` Python module, one per layer; python/sera_module.cc
// calls them in order. Conventions on the Python side: a point is a 1-D
// array; a set of points is a 2-D array with one point per ROW (K x n), the
// NumPy habit, where the C++ side keeps one per column.

#include <pybind11/pybind11.h>

namespace sera::python {

// sera.Problem, sera.Nsga2, sera.Nlopt, sera.Ipopt, sera.Summary, the
// benchmark problems and the indicators.
void BindSolvers(pybind11::module_& m);

// sera.simulate.
void BindSimulate(pybind11::module_& m);

// sera.PidTuningProblem (after BindSolvers: it derives from sera.Problem).
void BindTuningProblem(pybind11::module_& m);

// sera.tune.
void BindTune(pybind11::module_& m);

// sera.learn.reset, sera.learn.vol.
void BindLearn(pybind11::module_& learn);

// sera.learn.reflect.
void BindReflect(pybind11::module_& learn);

}  // namespace sera::python
