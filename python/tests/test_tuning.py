# sera.PidTuningProblem solved by sera.Nsga2 against `sera tune` for the same
# seed: the same front, bit for bit.
import csv

import numpy as np
import pytest

import sera


def test_nsga2_on_the_tuning_problem_matches_sera_tune(tmp_path, run_cli):
    # A cold start: the bare solver has no warm start (sera tune opens with the config's gains).
    cli = run_cli("tune", "--population", 8, "--generations", 2, "--seed", 3, "--quiet", "--initial-population", "none",
                  "--link-length", 0.12, "--out", tmp_path)
    assert cli.returncode == 0, cli.stderr
    with open(tmp_path / "pareto.csv", newline="") as f:
        rows = list(csv.DictReader(f))

    problem = sera.PidTuningProblem(link_length=0.12)
    names = problem.gain_names()
    assert len(names) == problem.num_variables() == 27
    front = sera.Nsga2(population_size=8, generations=2, seed=3, num_threads=2).solve(problem)
    # pareto.csv keeps the shortest decimal that reads back to the same double.
    cli_x = np.array([[float(r[n]) for n in names] for r in rows])
    # The default objectives are the soft goals tracking and smoothness.
    cli_f = np.array([[float(r["tracking"]), float(r["smoothness"])] for r in rows])
    assert np.array_equal(front.x, cli_x)
    assert np.array_equal(front.f, cli_f)

    metrics = problem.simulate(front.x[0])
    assert metrics["g1"] == float(rows[0]["g1"]) and metrics["g2"] == float(rows[0]["g2"])


def test_bad_tuning_arguments():
    with pytest.raises(ValueError, match="objectives"):
        sera.PidTuningProblem(objectives="g1,g3")
    with pytest.raises(ValueError, match="controller.type"):
        sera.PidTuningProblem(config={"controller": {"type": "none"}})
