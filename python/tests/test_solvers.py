# sera.Problem defined in Python, solved by sera.Nsga2, sera.Nlopt and
# sera.Ipopt through the same solve(); a Python ZDT1 against the C++ one.
import math

import numpy as np
import pytest

import sera

N = 30  # ZDT1's variables (Zitzler, Deb & Thiele 2000)


def zdt1_tail_sum(t):
    # sum(x_2..x_n) in the order the C++ ZDT1 adds them, so that both give the
    # same bits: Eigen sums the 29-entry tail of an aligned 30-vector with
    # SSE2 pairs starting at its second entry (two accumulators of two lanes),
    # then adds the first entry. A plain left-to-right sum differs in the last
    # bit for some points, which is enough for NSGA-II's selection to diverge.
    lanes = [t[1], t[2], t[3], t[4]]
    for i in range(5, len(t), 4):
        for j in range(4):
            lanes[j] += t[i + j]
    return ((lanes[0] + lanes[2]) + (lanes[1] + lanes[3])) + t[0]


class PyZdt1(sera.Problem):
    """ZDT1 written in Python (Zitzler, Deb & Thiele 2000, eq. T1)."""

    def name(self):
        return "py_zdt1"

    def num_objectives(self):
        return 2

    def lower_bounds(self):
        return np.zeros(N)

    def upper_bounds(self):
        return np.ones(N)

    def evaluate(self, x):
        f1 = x[0]
        g = 1.0 + 9.0 * zdt1_tail_sum(x[1:]) / (N - 1)
        return [f1, g * (1.0 - math.sqrt(f1 / g))]


class PyZdt1Batch(PyZdt1):
    """The same ZDT1 with a NumPy batch call (one point per row)."""

    def evaluate_batch(self, X):
        t = X[:, 1:]
        lanes = [t[:, 1].copy(), t[:, 2].copy(), t[:, 3].copy(), t[:, 4].copy()]
        for i in range(5, t.shape[1], 4):
            for j in range(4):
                lanes[j] += t[:, i + j]
        tail = ((lanes[0] + lanes[2]) + (lanes[1] + lanes[3])) + t[:, 0]
        f1 = X[:, 0]
        g = 1.0 + 9.0 * tail / (N - 1)
        return np.column_stack([f1, g * (1.0 - np.sqrt(f1 / g))])


def nsga2(**kwargs):
    options = dict(population_size=40, generations=40, seed=5, hypervolume_reference=[1.1, 1.1])
    options.update(kwargs)
    return sera.Nsga2(**options)


def test_python_zdt1_gives_the_cpp_front_bit_for_bit():
    cpp = nsga2(num_threads=2).solve(sera.Zdt(1))
    py = nsga2().solve(PyZdt1())
    batch = nsga2().solve(PyZdt1Batch())
    assert cpp.termination == py.termination == "max_iterations"
    assert py.problem_name == "py_zdt1"
    for summary in (py, batch):
        assert np.array_equal(summary.x, cpp.x)
        assert np.array_equal(summary.f, cpp.f)
        assert summary.history[-1].hypervolume == cpp.history[-1].hypervolume
        assert summary.evaluations == cpp.evaluations == 40 * 41
    hv = sera.hypervolume(cpp.f, [1.1, 1.1])
    assert hv == cpp.history[-1].hypervolume
    # A 40 x 40 run is far from converged but well inside the true front's.
    zdt1 = sera.Zdt(1)
    assert 0.0 < hv < zdt1.true_front_hypervolume(np.array([1.1, 1.1]))


def test_a_different_seed_gives_a_different_front():
    assert not np.array_equal(nsga2(seed=5).solve(PyZdt1()).x, nsga2(seed=6).solve(PyZdt1()).x)


class Rosenbrock(sera.Problem):
    """f = (1 - x)^2 + 100 (y - x^2)^2 on [-2, 2]^2, minimum 0 at (1, 1)."""

    def num_objectives(self):
        return 1

    def lower_bounds(self):
        return [-2.0, -2.0]

    def upper_bounds(self):
        return [2.0, 2.0]

    def evaluate(self, x):
        return (1 - x[0]) ** 2 + 100 * (x[1] - x[0] ** 2) ** 2


class Hs071(sera.Problem):
    """Hock & Schittkowski problem 71: f* = 17.0140173 at
    x* = (1, 4.7429994, 3.8211503, 1.3794082); x1 x2 x3 x4 >= 25 and
    sum x_i^2 = 40 (as two inequalities)."""

    def num_objectives(self):
        return 1

    def num_constraints(self):
        return 3

    def lower_bounds(self):
        return np.ones(4)

    def upper_bounds(self):
        return np.full(4, 5.0)

    def evaluate(self, x):
        f = x[0] * x[3] * (x[0] + x[1] + x[2]) + x[2]
        s = float(np.dot(x, x))
        return [f], [25.0 - np.prod(x), s - 40.0, 40.0 - s]


def test_nlopt_and_ipopt_solve_python_problems():
    rosenbrock = sera.Nlopt(algorithm="BOBYQA", initial_point=[-1.2, 1.0], max_evaluations=5000)
    s = rosenbrock.solve(Rosenbrock())
    assert s.is_solution_usable(), s.message
    np.testing.assert_allclose(s.solutions[0].x, [1.0, 1.0], atol=1e-4)

    x0 = np.array([1.0, 5.0, 5.0, 1.0])
    for solver in (sera.Nlopt(algorithm="SLSQP", initial_point=x0, max_evaluations=5000),
                   sera.Ipopt(initial_point=x0)):
        s = solver.solve(Hs071())
        assert s.is_solution_usable(), s.message
        assert s.solutions[0].f[0] == pytest.approx(17.0140173, abs=1e-5)
        np.testing.assert_allclose(s.x[0], [1.0, 4.7429994, 3.8211503, 1.3794082], atol=1e-4)


def test_evaluate_point_and_failures():
    class Failing(Rosenbrock):
        def evaluate(self, x):
            return None if x[0] > 0 else super().evaluate(x)

    p = Failing()
    assert p.evaluate_point([-1.0, 1.0])["f"][0] == 4.0
    bad = p.evaluate_point([1.0, 1.0])
    assert not bad["ok"] and math.isinf(bad["constraint_violation"])
    s = sera.Nsga2(population_size=8, generations=3).solve(p)
    assert s.failed_evaluations > 0
    assert all(sol.x[0] <= 0 for sol in s.solutions)
