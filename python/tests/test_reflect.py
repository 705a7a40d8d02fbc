# sera.learn.reflect against `sera learn reflect` with tiny episode budgets:
# the same cases for the same seed, the not-new rule, and bad input named.
import math

import numpy as np
import pytest

import sera

TINY = dict(episode_scale=0.0005, weights=[0.1, 0.2], duration=3.0, runs=2)
TINY_CLI = ["--episode-scale", 0.0005, "--weights", 0.1, 0.2, "--duration", 3, "--runs", 2]


def same_case(py, js):
    for key in ("run", "from_kg", "weight_kg", "alpha", "new_situation", "episode_max", "episodes", "failures",
                "status", "converged"):
        assert py[key] == js[key], key
    for key in ("tc", "tc_before"):  # results.json writes an infinite TC (a crash) as null
        assert (math.isinf(py[key]) and js[key] is None) or py[key] == js[key], key
    for execution in ("monitored", "deployed"):
        for key, value in js[execution].items():
            assert py[execution][key] == pytest.approx(value, rel=1e-12, abs=0), (execution, key)


def test_reflect_gives_the_commands_results(tmp_path, run_cli, read_json):
    cli = run_cli("learn", "reflect", "--study", "mission", *TINY_CLI, "--seed", 3, "--out", tmp_path)
    assert cli.returncode == 0, cli.stderr
    js = read_json(tmp_path / "results.json")
    r = sera.learn.reflect("mission", seed=3, threads=2, **TINY)

    assert list(r["pretrain"]["episodes"]) == js["pretrain"]["episodes"]
    assert r["settings"]["episode_max_init_scaled"] == js["settings"]["episode_max_init_scaled"]
    changes = js["mission"]["changes"]
    assert len(changes) == 2  # one change (0.1 -> 0.2 kg) per run
    for run in range(2):
        same_case(r["mission"]["reflective"][run][0], changes[run]["reflective"])
        same_case(r["mission"]["always"][run][0], changes[run]["always"])
    series = r["mission"]["series"]
    assert len(series) == 2 and series[0]["t_s"].shape == series[0]["eta1_rad"].shape
    assert "independent" not in r and "max_payload" not in r


def test_a_situation_that_is_not_new_costs_nothing():
    # alpha_th = 1: alpha < 1 always, so no change is new (L187): no episode,
    # no failure, TC := 0, and the policy in use is deployed unchanged.
    r = sera.learn.reflect("mission", alpha_th=1.0, **TINY)
    for run in r["mission"]["reflective"]:
        for case in run:
            assert not case["new_situation"] and case["status"] == "not-new"
            assert case["episodes"] == 0 and case["failures"] == 0 and case["tc"] == 0.0
            assert case["deployed"] == case["monitored"]


def test_independent_and_max_payload_studies():
    r = sera.learn.reflect("independent", episode_scale=0.0005, weights=[0.1, 0.3], duration=2.0, runs=1)
    monitor = r["independent"]["monitor"][0]
    assert [len(r["independent"]["monitor"]), len(monitor)] == [1, 2]
    assert all(0.0 <= m["alpha"] <= 1.0 for m in monitor)
    assert [(v["c1"], v["c2"], v["tc_threshold"]) for v in r["independent"]["table23"]] == [
        (80, 20, 0.7), (80, 20, 0.6), (20, 80, 0.7)]
    m = sera.learn.reflect("max-payload", episode_scale=0.0005, weights=[0.1], duration=2.0, runs=1,
                           max_payload_step=0.1, max_payload_limit=0.3)
    assert m["max_payload"]["max_payload_kg"].shape == (1,)
    searched = [c["weight_kg"] for c in m["max_payload"]["search"][0]]
    assert searched == sorted(searched) and all(w <= 0.3 + 1e-12 for w in searched)


def test_thresholds_follow_the_command(tmp_path, run_cli, read_json):
    # seed: Table 2.2's pair, as `--thresholds seed`; dcq_e and alpha_th win over either.
    cli = run_cli("learn", "reflect", "--study", "mission", *TINY_CLI, "--thresholds", "seed", "--out", tmp_path)
    assert cli.returncode == 0, cli.stderr
    js = read_json(tmp_path / "results.json")
    r = sera.learn.reflect("mission", thresholds="seed", **TINY)
    assert js["settings"]["dcq_e"] == 0.15 and js["settings"]["alpha_th"] == 0.5
    for run in range(2):
        same_case(r["mission"]["reflective"][run][0], js["mission"]["changes"][run]["reflective"])
    explicit = sera.learn.reflect("mission", thresholds="seed", dcq_e=0.01, alpha_th=0.2, **TINY)
    measured = sera.learn.reflect("mission", **TINY)
    for run in range(2):
        assert explicit["mission"]["reflective"][run][0]["alpha"] == measured["mission"]["reflective"][run][0]["alpha"]
    with pytest.raises(ValueError, match="thresholds"):
        sera.learn.reflect("mission", thresholds="paper", **TINY)


def test_bad_input_names_the_option():
    for kwargs, field in ((dict(alpha_th=1.5), "alpha-th"), (dict(weights=[0.2, 0.1]), "weights"),
                          (dict(episode_scale=0.0), "episode-scale"), (dict(gains="nosuchset"), "gains"),
                          (dict(relearn="lukewarm"), "relearn")):
        tiny = dict(duration=1.0, episode_scale=0.0005, weights=[0.1, 0.2])
        tiny.update(kwargs)
        with pytest.raises(ValueError, match=field):
            sera.learn.reflect("independent", **tiny)
    with pytest.raises(ValueError, match="study"):
        sera.learn.reflect("everything")
