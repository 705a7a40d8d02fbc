# The GIL: solve() releases it, a Python problem takes it back per call, so
# Python threads may run solves at once and every result is the one a lone,
# single-threaded run gives.
import threading

import numpy as np

import sera
from test_solvers import PyZdt1, PyZdt1Batch, Rosenbrock, nsga2


def run_in_threads(jobs):
    results = [None] * len(jobs)
    errors = []

    def work(i, job):
        try:
            results[i] = job()
        except BaseException as e:  # noqa: BLE001 (reported below)
            errors.append(e)

    threads = [threading.Thread(target=work, args=(i, job)) for i, job in enumerate(jobs)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(timeout=600)
    assert not any(t.is_alive() for t in threads), "a solve did not return (deadlock?)"
    assert not errors, errors
    return results


def test_concurrent_solves_of_python_and_cpp_problems_match_lone_runs():
    expected_py = nsga2(seed=11).solve(PyZdt1())
    expected_cpp = nsga2(seed=11).solve(sera.Zdt(1))
    jobs = [
        lambda: nsga2(seed=11).solve(PyZdt1()),
        lambda: nsga2(seed=11, num_threads=2).solve(PyZdt1Batch()),
        lambda: nsga2(seed=11, num_threads=2).solve(sera.Zdt(1)),
        lambda: nsga2(seed=11, num_threads=2).solve(PyZdt1()),
    ]
    results = run_in_threads(jobs)
    for r in results:
        assert np.array_equal(r.x, expected_py.x)
    assert np.array_equal(results[2].x, expected_cpp.x)


def test_python_problem_with_parallel_finite_differences():
    # The gradient stencils of LD_ algorithms go through the batch call; with
    # several threads asked for, a Python problem still evaluates serially.
    class Counting(Rosenbrock):
        def __init__(self):
            super().__init__()
            self.active = 0
            self.overlaps = 0

        def evaluate(self, x):
            self.active += 1
            self.overlaps += self.active > 1
            try:
                return super().evaluate(x)
            finally:
                self.active -= 1

    problem = Counting()
    fd = sera.FiniteDifferenceOptions()
    fd.num_threads = 4
    solver = sera.Nlopt(algorithm="LBFGS", initial_point=[-1.2, 1.0], max_evaluations=20000,
                        finite_difference=fd)
    results = run_in_threads([lambda: solver.solve(problem), lambda: solver.solve(Rosenbrock())])
    assert problem.overlaps == 0
    for s in results:
        assert s.is_solution_usable(), s.message
        np.testing.assert_allclose(s.solutions[0].x, [1.0, 1.0], atol=1e-3)
    assert np.array_equal(results[0].x, results[1].x)


def test_tune_releases_the_gil_and_runs_in_threads(tmp_path):
    # Two sera.tune calls in Python threads give the lone run's front, and a
    # third Python thread keeps running meanwhile (it would get no tick at all
    # if a tune held the GIL for its whole run).
    config = {"scenario": {"duration_s": 3}, "tuning": {"population": 8, "generations": 2}}
    lone = sera.tune(config, seed=5, threads=1, out=str(tmp_path / "lone"))
    ticks = [0]
    stop = threading.Event()

    def tick():
        while not stop.is_set():
            ticks[0] += 1
            stop.wait(0.001)

    ticker = threading.Thread(target=tick)
    ticker.start()
    try:
        before = ticks[0]
        results = run_in_threads([
            lambda: sera.tune(config, seed=5, threads=1, out=str(tmp_path / "a")),
            lambda: sera.tune(config, seed=5, threads=2, out=str(tmp_path / "b")),
        ])
        during = ticks[0] - before
    finally:
        stop.set()
        ticker.join()
    for r in results:
        assert np.array_equal(r["front"]["gains"], lone["front"]["gains"])
        assert (tmp_path / r["out_dir"].split("/")[-1] / "pareto.csv").read_bytes() == \
            (tmp_path / "lone" / "pareto.csv").read_bytes()
    assert during > 10, f"the ticker thread ran {during} times during two tunes"
