# Errors reach Python as Python exceptions, with sera's messages.
import numpy as np
import pytest

import sera
from test_solvers import PyZdt1, Rosenbrock


def test_invalid_options_raise_value_error_naming_the_field():
    with pytest.raises(ValueError, match="population_size"):
        sera.Nsga2(population_size=2)
    with pytest.raises(ValueError, match="mutation_probability"):
        sera.Nsga2(mutation_probability=1.5)
    with pytest.raises(TypeError, match="unknown option 'populaton_size'"):
        sera.Nsga2(populaton_size=10)
    with pytest.raises(ValueError, match="algorithm"):
        sera.Nlopt(algorithm="NO_SUCH").solve(Rosenbrock())


def test_invalid_problem_raises_value_error():
    class Inverted(Rosenbrock):
        def lower_bounds(self):
            return [1.0, 1.0]

        def upper_bounds(self):
            return [0.0, 0.0]

    with pytest.raises(ValueError, match=r"variable 0 expected lower <= upper"):
        sera.Nsga2(population_size=8, generations=1).solve(Inverted())


def test_the_problems_own_exception_comes_back_unchanged():
    class Broken(PyZdt1):
        def evaluate(self, x):
            raise ZeroDivisionError("my model blew up")

    with pytest.raises(ZeroDivisionError, match="my model blew up"):
        sera.Nsga2(population_size=8, generations=2).solve(Broken())

    class BrokenRosenbrock(Rosenbrock):
        def evaluate(self, x):
            raise KeyError("missing table")

    for solver in (sera.Ipopt(initial_point=[0.5, 0.5]), sera.Nlopt(initial_point=[0.5, 0.5])):
        with pytest.raises(KeyError, match="missing table"):
            solver.solve(BrokenRosenbrock())


def test_wrong_return_values_are_named():
    class WrongSize(PyZdt1):
        def evaluate(self, x):
            return [1.0, 2.0, 3.0]

    with pytest.raises(ValueError, match=r"evaluate\(x\): f: expected 2 values, got 3"):
        sera.Nsga2(population_size=8, generations=1).solve(WrongSize())

    class WrongBatch(PyZdt1):
        def evaluate_batch(self, X):
            return np.zeros((X.shape[0], 3))

    with pytest.raises(ValueError, match=r"evaluate_batch\(X\): F: expected shape"):
        sera.Nsga2(population_size=8, generations=1).solve(WrongBatch())

    class Missing(sera.Problem):
        def num_objectives(self):
            return 1

    with pytest.raises(ValueError, match="must define lower_bounds"):
        sera.Nsga2(population_size=8, generations=1).solve(Missing())


def test_unknown_names():
    with pytest.raises(ValueError, match="zdt"):
        sera.benchmark_problem("zdt7")
    with pytest.raises(ValueError, match="env"):
        sera.learn.reset(env="no_such_maze_file.txt", runs=1)
    with pytest.raises(ValueError, match="max_episodes"):
        sera.learn.reset(max_episodes=0, runs=1)
    with pytest.raises(ValueError, match="strategy"):
        sera.learn.vol(strategy="sometimes")


def test_out_is_a_folder_never_a_command_and_never_replaced(tmp_path, monkeypatch):
    # gnuplot reads a file name that begins with '|' as a pipe to a shell.
    monkeypatch.chdir(tmp_path)
    settings = {"scenario": {"duration_s": 2}, "tuning": {"population": 8, "generations": 1}}
    out = "|touch PWNED_PY #"
    sera.tune(settings, out=out, threads=1)
    assert not (tmp_path / "PWNED_PY").exists()
    assert (tmp_path / out / "pareto.csv").is_file()
    with pytest.raises(ValueError, match="already holds .* pass --overwrite"):
        sera.tune(settings, out=out, threads=1)
    sera.tune(settings, out=out, threads=1, overwrite=True)


def test_failed_evaluations_are_warned_about():
    class HalfNan(PyZdt1):
        def evaluate(self, x):
            f = super().evaluate(x)
            return [float("nan"), f[1]] if x[0] > 0.5 else f

    with pytest.warns(RuntimeWarning, match=r"evaluations failed \(None, NaN or infinity"):
        sera.Nsga2(population_size=8, generations=2).solve(HalfNan())


def test_type_errors_name_the_keyword():
    with pytest.raises(TypeError, match=r"population: expected Optional\[int\], got str \('ten'\)"):
        sera.tune(population="ten")
    with pytest.raises(TypeError, match=r"out: expected a path \(str or os.PathLike\) or None, got int"):
        sera.tune(out=5)
    with pytest.raises(TypeError, match=r"config: expected None, a dict or a path"):
        sera.simulate(config=3.5)
    with pytest.raises(TypeError, match=r"row: expected Optional\[int\], got float"):
        sera.simulate(gains="set4", row=1.5)
    with pytest.raises(TypeError, match=r"seed: expected an integer in \[0, 18446744073709551615\], got int \(-1\)"):
        sera.learn.reflect(seed=-1)
    with pytest.raises(TypeError, match=r"change_probability: expected float, got str"):
        sera.learn.vol(change_probability="high")
    with pytest.raises(TypeError, match=r"max_steps: expected Optional\[int\], got str"):
        sera.learn.reset(max_steps="many")


def test_thread_counts_are_bounded():
    # Each would otherwise ask OpenMP for that many threads.
    with pytest.raises(ValueError, match=r"threads: expected 0\.\.4096"):
        sera.learn.reset(env="maze4", runs=1, threads=100000)
    with pytest.raises(ValueError, match=r"threads: expected 0\.\.4096"):
        sera.learn.vol(runs=1, steps=5, threads=5000)
    with pytest.raises(ValueError, match=r"--threads: expected 0\.\.4096"):
        sera.learn.reflect(runs=1, threads=99999)
    with pytest.raises(ValueError, match=r"--threads: expected 0\.\.4096"):
        sera.tune(threads=5000)
