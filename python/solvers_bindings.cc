// Bindings of solvers/: the Problem interface, subclassable from Python; the
// NSGA-II, NLopt and Ipopt solvers behind one solve(problem) call, with their
// options and summaries; the benchmark problems and the indicators.
//
// The GIL: solve() releases it for the whole run. A C++ problem (sera.Zdt,
// ...) then evaluates in parallel on the solver's threads. A Python problem
// takes the GIL back for each call into Python, and evaluates a batch either
// serially or through its own evaluate_batch(X), so Python code never runs on
// two threads at once and never deadlocks against the caller.
#include <cmath>
#include <exception>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "bindings.h"
#include "interrupt_observer.h"
#include "sera/solvers/benchmark_problems.h"
#include "sera/solvers/gradient_problem.h"
#include "sera/solvers/indicators.h"
#include "sera/solvers/ipopt_solver.h"
#include "sera/solvers/nlopt_solver.h"
#include "sera/solvers/nsga2.h"
#include "sera/solvers/problem.h"
#include "sera/solvers/solver.h"

namespace py = pybind11;

namespace sera::python {
namespace {

using solvers::ConstVectorRef;
using solvers::Problem;
using solvers::VectorRef;

// The points of a 2-D array given one per row (Python) as one per column (C++).
Eigen::MatrixXd Columns(const Eigen::MatrixXd& rows) { return rows.transpose(); }

// PyProblem lets a Python class derive from sera.Problem. Each call into
// Python holds the GIL. A Python exception (or a wrong return value) is kept,
// first one only, so that solve() raises it once the solver has returned:
// solvers turn exceptions into a kFailure summary, which would lose its type.
class PyProblem final : public Problem {
 public:
  std::string Name() const override {
    py::gil_scoped_acquire gil;
    py::function fn = Override("name");
    if (!fn) return Problem::Name();
    return Guard([&] { return fn().cast<std::string>(); });
  }
  int NumObjectives() const override {
    py::gil_scoped_acquire gil;
    return Guard([&] { return Required("num_objectives")().cast<int>(); });
  }
  int NumInequalityConstraints() const override {
    py::gil_scoped_acquire gil;
    py::function fn = Override("num_constraints");
    if (!fn) return 0;
    return Guard([&] { return fn().cast<int>(); });
  }
  Eigen::VectorXd LowerBounds() const override {
    py::gil_scoped_acquire gil;
    return Guard([&] { return Required("lower_bounds")().cast<Eigen::VectorXd>(); });
  }
  Eigen::VectorXd UpperBounds() const override {
    py::gil_scoped_acquire gil;
    return Guard([&] { return Required("upper_bounds")().cast<Eigen::VectorXd>(); });
  }

  // evaluate(x) returns f (a sequence of m numbers, or one number when m = 1)
  // or, with constraints, a pair (f, g); None or False marks a failure.
  bool Evaluate(ConstVectorRef x, VectorRef f, VectorRef g) const override {
    py::gil_scoped_acquire gil;
    return Guard([&] {
      const py::object result = Required("evaluate")(Eigen::VectorXd(x));
      if (result.is_none() || (py::isinstance<py::bool_>(result) && !result.cast<bool>())) {
        return false;
      }
      py::object f_value = result;
      py::object g_value = py::none();
      if (g.size() > 0) {
        if (!py::isinstance<py::tuple>(result) || py::len(result) != 2) {
          throw std::invalid_argument(
              "evaluate(x): a problem with constraints returns the pair (f, g)");
        }
        f_value = result[py::int_(0)];
        g_value = result[py::int_(1)];
      }
      f = ToVector(f_value, f.size(), "evaluate(x): f");
      if (g.size() > 0) g = ToVector(g_value, g.size(), "evaluate(x): g");
      return true;
    });
  }

  // evaluate_batch(X), when the subclass defines it: X is K x n, one point
  // per row; it returns F (K x m) or, with constraints, (F, G) with G K x p.
  // A row with a non-finite value counts as a failed evaluation. Without it,
  // the points are evaluated one after another with evaluate(x).
  void EvaluateBatch(const Eigen::MatrixXd& x, int /*num_threads*/, Eigen::MatrixXd* f,
                     Eigen::MatrixXd* g, std::vector<std::uint8_t>* ok) const override {
    py::gil_scoped_acquire gil;
    py::function batch = Override("evaluate_batch");
    if (!batch) {
      Problem::EvaluateBatch(x, /*num_threads=*/1, f, g, ok);
      return;
    }
    const int m = NumObjectives();
    const int p = NumInequalityConstraints();
    const auto k = x.cols();
    Guard([&] {
      const py::object result = batch(Eigen::MatrixXd(x.transpose()));
      py::object f_value = result;
      py::object g_value = py::none();
      if (p > 0) {
        if (!py::isinstance<py::tuple>(result) || py::len(result) != 2) {
          throw std::invalid_argument(
              "evaluate_batch(X): a problem with constraints returns the pair (F, G)");
        }
        f_value = result[py::int_(0)];
        g_value = result[py::int_(1)];
      }
      *f = ToMatrix(f_value, k, m, "evaluate_batch(X): F").transpose();
      *g = p > 0 ? Eigen::MatrixXd(ToMatrix(g_value, k, p, "evaluate_batch(X): G").transpose())
                 : Eigen::MatrixXd(0, k);
    });
    ok->assign(k, 1);
    for (Eigen::Index j = 0; j < k; ++j) {
      (*ok)[j] = f->col(j).allFinite() && g->col(j).allFinite();
    }
  }

  // The first exception a call into Python raised since the last call, if any.
  std::exception_ptr TakeError() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return std::exchange(error_, nullptr);
  }

 private:
  py::function Override(const char* name) const {
    return py::get_override(static_cast<const Problem*>(this), name);
  }
  py::function Required(const char* name) const {
    py::function fn = Override(name);
    if (!fn) {
      throw std::invalid_argument(std::string("sera.Problem: the subclass must define ") + name +
                                  "()");
    }
    return fn;
  }
  template <class Call>
  auto Guard(Call&& call) const -> decltype(call()) {
    try {
      return call();
    } catch (...) {
      std::lock_guard<std::mutex> lock(mutex_);
      if (!error_) error_ = std::current_exception();
      throw;
    }
  }
  static Eigen::VectorXd ToVector(const py::object& value, Eigen::Index size, const char* what) {
    if (size == 1 && (py::isinstance<py::float_>(value) || py::isinstance<py::int_>(value))) {
      return Eigen::VectorXd::Constant(1, value.cast<double>());
    }
    Eigen::VectorXd v = value.cast<Eigen::VectorXd>();
    if (v.size() != size) {
      throw std::invalid_argument(std::string(what) + ": expected " + std::to_string(size) +
                                  " values, got " + std::to_string(v.size()));
    }
    return v;
  }
  static Eigen::MatrixXd ToMatrix(const py::object& value, Eigen::Index rows, Eigen::Index cols,
                                  const char* what) {
    Eigen::MatrixXd v = value.cast<Eigen::MatrixXd>();
    if (v.rows() != rows || v.cols() != cols) {
      throw std::invalid_argument(std::string(what) + ": expected shape (" +
                                  std::to_string(rows) + ", " + std::to_string(cols) +
                                  "), got (" + std::to_string(v.rows()) + ", " +
                                  std::to_string(v.cols()) + ")");
    }
    return v;
  }

  mutable std::mutex mutex_;
  mutable std::exception_ptr error_;
};

// Runs solver.Solve without the GIL, then raises what Python must see: the
// problem's own exception, a pending interrupt, or ValueError for invalid
// options or problem (kInvalidInput). Every other outcome is in the summary.
solvers::Summary Solve(solvers::Solver& solver, const Problem& problem,
                       const InterruptObserver* interrupt = nullptr) {
  solvers::Summary summary;
  {
    py::gil_scoped_release release;
    summary = solver.Solve(problem);
  }
  if (const auto* py_problem = dynamic_cast<const PyProblem*>(&problem)) {
    if (std::exception_ptr error = py_problem->TakeError()) std::rethrow_exception(error);
  }
  if (interrupt != nullptr) interrupt->RethrowIfInterrupted();
  if (summary.termination == solvers::TerminationType::kInvalidInput) {
    throw std::invalid_argument(summary.message);
  }
  if (summary.failed_evaluations > 0) {
    // A NaN objective is a failed evaluation, not a value: say so, since the
    // front it leaves looks like any other.
    const std::string warning = std::to_string(summary.failed_evaluations) + " of " +
                                std::to_string(summary.evaluations) +
                                " evaluations failed (None, NaN or infinity in f or g): they count as infeasible "
                                "with infinite constraint violation";
    if (PyErr_WarnEx(PyExc_RuntimeWarning, warning.c_str(), 1) != 0) throw py::error_already_set();
  }
  return summary;
}

// Solve on a copy of the solver, copied back under the GIL: the backends keep
// their last status, and Python threads may share one solver object.
template <class BackendSolver>
solvers::Summary SolveCopy(BackendSolver& solver, const Problem& problem) {
  BackendSolver run = solver;
  struct CopyBack {
    BackendSolver& to;
    BackendSolver& from;
    ~CopyBack() { to = from; }
  } copy_back{solver, run};
  return Solve(run, problem);
}

// Options from an options object and/or keyword arguments named like its
// fields, e.g. sera.Nsga2(population_size=100, seed=3); then IsValid.
template <class Options>
Options MakeOptions(const py::object& base, const py::kwargs& kwargs) {
  py::object options = base.is_none() ? py::cast(Options{}) : py::cast(base.cast<Options>());
  for (const auto& [key, value] : kwargs) {
    const std::string name = py::str(key);
    if (name.empty() || name[0] == '_' || !py::hasattr(options, key)) {
      throw py::type_error("unknown option '" + name + "' of " +
                           py::str(options.get_type().attr("__name__")).cast<std::string>());
    }
    options.attr(key) = value;
  }
  Options result = options.cast<Options>();
  std::string why;
  if (!result.IsValid(&why)) throw std::invalid_argument(why);
  return result;
}

// Rows of x, f and g of a summary's solutions (K x n, K x m, K x p).
template <class Field>
Eigen::MatrixXd SolutionRows(const solvers::Summary& s, Field field) {
  if (s.solutions.empty()) return Eigen::MatrixXd(0, 0);
  Eigen::MatrixXd rows(s.solutions.size(), (s.solutions[0].*field).size());
  for (std::size_t k = 0; k < s.solutions.size(); ++k) rows.row(k) = (s.solutions[k].*field).transpose();
  return rows;
}

void BindProblem(py::module_& m) {
  py::class_<Problem, PyProblem>(m, "Problem", R"(A problem every sera solver runs.

Subclass it and define num_objectives(), lower_bounds(), upper_bounds() and
evaluate(x); optionally name(), num_constraints() (g_j(x) <= 0 is feasible)
and evaluate_batch(X). Call super().__init__() first. All objectives are
minimised.

evaluate(x) gets a 1-D array of n variables and returns f (m numbers, or one
number when m = 1) or, with constraints, the pair (f, g); None marks a failed
evaluation (the solver treats it as infeasible). evaluate_batch(X) gets a
K x n array, one point per row, and returns F (K x m) or (F, G).

A Python problem is evaluated under the GIL, one point or one batch at a
time; C++ problems (sera.Zdt, ...) evaluate in parallel.)")
      .def(py::init<>())
      .def("name", &Problem::Name)
      .def("num_objectives", &Problem::NumObjectives)
      .def("num_constraints", &Problem::NumInequalityConstraints)
      .def("lower_bounds", &Problem::LowerBounds)
      .def("upper_bounds", &Problem::UpperBounds)
      .def("num_variables", &Problem::NumVariables)
      .def(
          "evaluate_point",
          [](const Problem& problem, const Eigen::VectorXd& x) {
            const solvers::PointEvaluation e = solvers::EvaluatePoint(problem, x);
            if (const auto* py_problem = dynamic_cast<const PyProblem*>(&problem)) {
              if (std::exception_ptr error = py_problem->TakeError()) std::rethrow_exception(error);
            }
            py::dict d;
            d["x"] = e.x;
            d["f"] = e.f;
            d["g"] = e.g;
            d["ok"] = e.ok;
            d["constraint_violation"] = e.constraint_violation;
            return d;
          },
          py::arg("x"),
          "Evaluates one point as a solver does: dict with x, f, g, ok, constraint_violation.");

  py::class_<solvers::BenchmarkProblem, Problem>(m, "BenchmarkProblem",
                                                 "A problem whose Pareto front is known.")
      .def(
          "sample_true_front",
          [](const solvers::BenchmarkProblem& p, int num_points) {
            return Eigen::MatrixXd(p.SampleTrueFront(num_points).transpose());
          },
          py::arg("num_points"), "About num_points points of the true front, one per row.")
      .def("reference_point", &solvers::BenchmarkProblem::ReferencePoint)
      .def("true_front_hypervolume", &solvers::BenchmarkProblem::TrueFrontHypervolume,
           py::arg("reference"));
  py::class_<solvers::Zdt, solvers::BenchmarkProblem>(m, "Zdt",
                                                      "ZDT1-4, ZDT6 (Zitzler, Deb & Thiele 2000).")
      .def(py::init<int, int>(), py::arg("number"), py::arg("num_variables") = 0);
  py::class_<solvers::Dtlz, solvers::BenchmarkProblem>(
      m, "Dtlz", "DTLZ1, DTLZ2 (Deb, Thiele, Laumanns & Zitzler 2005).")
      .def(py::init<int, int, int>(), py::arg("number"), py::arg("num_objectives") = 3,
           py::arg("k") = 0);
  m.def("benchmark_problem", &solvers::MakeBenchmarkProblem, py::arg("name"),
        "zdt1, zdt2, zdt3, zdt4, zdt6, dtlz1 or dtlz2 with their default sizes.");
}

void BindResults(py::module_& m) {
  py::class_<solvers::Solution>(m, "Solution", "One point a solver returned.")
      .def_readonly("x", &solvers::Solution::x)
      .def_readonly("f", &solvers::Solution::f)
      .def_readonly("g", &solvers::Solution::g)
      .def_readonly("constraint_violation", &solvers::Solution::constraint_violation)
      .def_readonly("evaluated_ok", &solvers::Solution::evaluated_ok)
      .def_property_readonly("feasible", &solvers::Solution::feasible);

  py::class_<solvers::IterationSummary>(m, "IterationSummary")
      .def_readonly("iteration", &solvers::IterationSummary::iteration)
      .def_readonly("evaluations", &solvers::IterationSummary::evaluations)
      .def_readonly("failed_evaluations", &solvers::IterationSummary::failed_evaluations)
      .def_readonly("wall_time_s", &solvers::IterationSummary::wall_time_s)
      .def_readonly("feasible_count", &solvers::IterationSummary::feasible_count)
      .def_readonly("front_size", &solvers::IterationSummary::front_size)
      .def_readonly("hypervolume", &solvers::IterationSummary::hypervolume)
      .def_readonly("best_objective", &solvers::IterationSummary::best_objective)
      .def_readonly("min_constraint_violation",
                    &solvers::IterationSummary::min_constraint_violation);

  py::class_<solvers::Summary>(m, "Summary", R"(What a solve() returned.

solutions: the final non-dominated points (NSGA-II) or the best point
(NLopt, Ipopt); x, f, g: the same as arrays, one solution per row;
termination: "max_iterations", "converged", ...; history: one entry per
iteration.)")
      .def_readonly("solver_name", &solvers::Summary::solver_name)
      .def_readonly("problem_name", &solvers::Summary::problem_name)
      .def_property_readonly("termination",
                             [](const solvers::Summary& s) {
                               return std::string(solvers::TerminationTypeName(s.termination));
                             })
      .def_readonly("message", &solvers::Summary::message)
      .def_readonly("solutions", &solvers::Summary::solutions)
      .def_readonly("evaluations", &solvers::Summary::evaluations)
      .def_readonly("failed_evaluations", &solvers::Summary::failed_evaluations)
      .def_readonly("iterations", &solvers::Summary::iterations)
      .def_readonly("wall_time_s", &solvers::Summary::wall_time_s)
      .def_readonly("history", &solvers::Summary::history)
      .def_property_readonly("x", [](const solvers::Summary& s) { return SolutionRows(s, &solvers::Solution::x); })
      .def_property_readonly("f", [](const solvers::Summary& s) { return SolutionRows(s, &solvers::Solution::f); })
      .def_property_readonly("g", [](const solvers::Summary& s) { return SolutionRows(s, &solvers::Solution::g); })
      .def("is_solution_usable", &solvers::Summary::IsSolutionUsable)
      .def("brief_report", &solvers::Summary::BriefReport)
      .def("__repr__", &solvers::Summary::BriefReport);
}

void BindSolverClasses(py::module_& m) {
  py::class_<solvers::Nsga2Options>(m, "Nsga2Options",
                                    "Options of sera.Nsga2 (defaults: seed Table 5.2).")
      .def(py::init<>())
      .def_readwrite("population_size", &solvers::Nsga2Options::population_size)
      .def_readwrite("generations", &solvers::Nsga2Options::generations)
      .def_readwrite("crossover_probability", &solvers::Nsga2Options::crossover_probability)
      .def_readwrite("mutation_probability", &solvers::Nsga2Options::mutation_probability)
      .def_readwrite("crossover_eta", &solvers::Nsga2Options::crossover_eta)
      .def_readwrite("mutation_eta", &solvers::Nsga2Options::mutation_eta)
      .def_readwrite("seed", &solvers::Nsga2Options::seed)
      .def_readwrite("num_threads", &solvers::Nsga2Options::num_threads)
      .def_readwrite("hypervolume_reference", &solvers::Nsga2Options::hypervolume_reference);

  py::class_<solvers::Nsga2>(m, "Nsga2", R"(NSGA-II (Deb et al. 2002).

    solver = sera.Nsga2(population_size=100, generations=250, seed=3,
                        hypervolume_reference=[1.1, 1.1])
    summary = solver.solve(problem)

Keyword arguments are the fields of sera.Nsga2Options; a bad value raises
ValueError naming it. Results are bit-identical for a seed, whatever
num_threads. Ctrl-C stops the run after the current generation.)")
      .def(py::init([](const py::object& options, const py::kwargs& kwargs) {
             return solvers::Nsga2(MakeOptions<solvers::Nsga2Options>(options, kwargs));
           }),
           py::arg("options") = py::none())
      .def_property_readonly("options", &solvers::Nsga2::options)
      .def(
          "solve",
          [](const solvers::Nsga2& solver, const Problem& problem) {
            InterruptObserver interrupt;
            solvers::Nsga2Options options = solver.options();
            options.observers.push_back(&interrupt);
            solvers::Nsga2 run(std::move(options));
            return Solve(run, problem, &interrupt);
          },
          py::arg("problem"));

  py::enum_<solvers::DifferenceScheme>(m, "DifferenceScheme")
      .value("central", solvers::DifferenceScheme::kCentral)
      .value("richardson", solvers::DifferenceScheme::kRichardson);
  py::class_<solvers::FiniteDifferenceOptions>(m, "FiniteDifferenceOptions")
      .def(py::init<>())
      .def_readwrite("relative_step", &solvers::FiniteDifferenceOptions::relative_step)
      .def_readwrite("scheme", &solvers::FiniteDifferenceOptions::scheme)
      .def_readwrite("num_threads", &solvers::FiniteDifferenceOptions::num_threads);

  py::class_<solvers::NloptOptions>(m, "NloptOptions", "Options of sera.Nlopt.")
      .def(py::init<>())
      .def_readwrite("algorithm", &solvers::NloptOptions::algorithm)
      .def_readwrite("local_algorithm", &solvers::NloptOptions::local_algorithm)
      .def_readwrite("initial_point", &solvers::NloptOptions::initial_point)
      .def_readwrite("initial_step", &solvers::NloptOptions::initial_step)
      .def_readwrite("relative_ftol", &solvers::NloptOptions::relative_ftol)
      .def_readwrite("absolute_ftol", &solvers::NloptOptions::absolute_ftol)
      .def_readwrite("relative_xtol", &solvers::NloptOptions::relative_xtol)
      .def_readwrite("absolute_xtol", &solvers::NloptOptions::absolute_xtol)
      .def_readwrite("stop_value", &solvers::NloptOptions::stop_value)
      .def_readwrite("max_evaluations", &solvers::NloptOptions::max_evaluations)
      .def_readwrite("max_time_s", &solvers::NloptOptions::max_time_s)
      .def_readwrite("constraint_tolerance", &solvers::NloptOptions::constraint_tolerance)
      .def_readwrite("population", &solvers::NloptOptions::population)
      .def_readwrite("seed", &solvers::NloptOptions::seed)
      .def_readwrite("finite_difference", &solvers::NloptOptions::finite_difference);
  py::class_<solvers::NloptSolver>(m, "Nlopt", R"(NLopt (local and global algorithms) on a
single-objective problem, e.g. sera.Nlopt(algorithm="COBYLA",
initial_point=x0, max_evaluations=2000).solve(problem). Keyword arguments are
the fields of sera.NloptOptions.)")
      .def(py::init([](const py::object& options, const py::kwargs& kwargs) {
             return solvers::NloptSolver(MakeOptions<solvers::NloptOptions>(options, kwargs));
           }),
           py::arg("options") = py::none())
      .def_property_readonly("options", &solvers::NloptSolver::options)
      .def_property_readonly("last_result", &solvers::NloptSolver::last_result)
      .def(
          "solve", [](solvers::NloptSolver& solver, const Problem& problem) { return SolveCopy(solver, problem); },
          py::arg("problem"));

  py::class_<solvers::IpoptOptions>(m, "IpoptOptions", "Options of sera.Ipopt.")
      .def(py::init<>())
      .def_readwrite("initial_point", &solvers::IpoptOptions::initial_point)
      .def_readwrite("max_iterations", &solvers::IpoptOptions::max_iterations)
      .def_readwrite("max_evaluations", &solvers::IpoptOptions::max_evaluations)
      .def_readwrite("max_time_s", &solvers::IpoptOptions::max_time_s)
      .def_readwrite("tolerance", &solvers::IpoptOptions::tolerance)
      .def_readwrite("constraint_tolerance", &solvers::IpoptOptions::constraint_tolerance)
      .def_readwrite("ipopt_options", &solvers::IpoptOptions::ipopt_options)
      .def_readwrite("finite_difference", &solvers::IpoptOptions::finite_difference);
  py::class_<solvers::IpoptSolver>(m, "Ipopt", R"(Ipopt's interior-point method on a smooth
single-objective problem with constraints, e.g. sera.Ipopt(initial_point=x0,
ipopt_options={"mu_strategy": "adaptive"}).solve(problem). Keyword arguments
are the fields of sera.IpoptOptions.)")
      .def(py::init([](const py::object& options, const py::kwargs& kwargs) {
             return solvers::IpoptSolver(MakeOptions<solvers::IpoptOptions>(options, kwargs));
           }),
           py::arg("options") = py::none())
      .def_property_readonly("options", &solvers::IpoptSolver::options)
      .def_property_readonly("last_status", &solvers::IpoptSolver::last_status)
      .def(
          "solve", [](solvers::IpoptSolver& solver, const Problem& problem) { return SolveCopy(solver, problem); },
          py::arg("problem"));
}

void BindIndicators(py::module_& m) {
  m.def(
      "hypervolume",
      [](const Eigen::MatrixXd& points, const Eigen::VectorXd& reference) {
        return solvers::Hypervolume(Columns(points), reference);
      },
      py::arg("points"), py::arg("reference"),
      "Hypervolume dominated by points (K x m, one per row) up to reference (m).");
  m.def(
      "inverted_generational_distance",
      [](const Eigen::MatrixXd& approximation, const Eigen::MatrixXd& reference_front) {
        return solvers::InvertedGenerationalDistance(Columns(approximation), Columns(reference_front));
      },
      py::arg("approximation"), py::arg("reference_front"), "IGD; both K x m, one point per row.");
  m.def(
      "non_dominated_indices",
      [](const Eigen::MatrixXd& points) { return solvers::NonDominatedIndices(Columns(points)); },
      py::arg("points"), "Rows of points (K x m) no other row dominates, ascending.");
  m.def(
      "knee_point_index",
      [](const Eigen::MatrixXd& front) { return solvers::KneePointIndex(Columns(front)); },
      py::arg("front"), "Row of the knee point of a front (K x m).");
}

}  // namespace

void BindSolvers(py::module_& m) {
  BindProblem(m);
  BindResults(m);
  BindSolverClasses(m);
  BindIndicators(m);
}

}  // namespace sera::python
