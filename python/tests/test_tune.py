# sera.tune against `sera tune`: the same front for the same config and seed
# (pareto.csv byte for byte, the returned arrays bit for bit), the same
# checkpoint/resume, and bad input raised as ValueError naming the field.
import csv
import math
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

import sera

# A short scenario keeps each run to a second or two.
SHORT = "scenario:\n  duration_s: 3\ntuning:\n  population: 8\n  generations: 3\n"


@pytest.fixture
def short_config(tmp_path):
    path = tmp_path / "short.yaml"
    path.write_text(SHORT)
    return path


def read_pareto(folder):
    with open(folder / "pareto.csv", newline="") as f:
        return list(csv.DictReader(f))


def test_tune_gives_the_command_lines_front(tmp_path, short_config, run_cli, read_json):
    cli = run_cli("tune", "--config", short_config, "--seed", 4, "--threads", 2, "--quiet", "--out", tmp_path / "cli")
    assert cli.returncode == 0, cli.stderr
    r = sera.tune(short_config, seed=4, threads=1, out=str(tmp_path / "py"))

    assert (tmp_path / "py" / "pareto.csv").read_bytes() == (tmp_path / "cli" / "pareto.csv").read_bytes()
    rows = read_pareto(tmp_path / "cli")
    front = r["front"]
    # pareto.csv keeps the shortest decimal that reads back to the same double.
    assert np.array_equal(front["gains"], np.array([[float(row[n]) for n in r["gain_names"]] for row in rows]))
    goals = np.array([[float(row[n]) if row[n] else math.nan for n in r["goal_names"]] for row in rows])
    assert np.array_equal(front["goals"], goals, equal_nan=True)
    flying = front["flies"]
    assert np.array_equal(front["objectives"][flying], goals[flying][:, : len(r["objective_names"])])
    assert r["columns"] == list(rows[0].keys())
    assert [rec["status"] for rec in front["records"]] == [row["status"] for row in rows]

    summary = read_json(tmp_path / "cli" / "summary.json")
    for key, name in (("a", "point_a"), ("b", "point_b"), ("knee", "knee")):
        expected = summary[name]["front_row"] if summary.get(name) else None
        assert r[key] == expected, key
    assert r["summary"].evaluations == summary["evaluations"] == 8 * 4
    assert r["summary"].iterations == 3
    assert r["report"]["evaluations"] == summary["evaluations"]
    assert r["manual"]["names"] == ["set4", "set3", "set2", "set1"]
    # Whether set 1 flies, the arrays and summary.json agree.
    assert bool(r["manual"]["flies"][3]) == (summary["manual_set1"]["metrics"]["status"] != "diverged")


def test_a_resumed_tune_equals_an_uninterrupted_one(tmp_path, short_config, run_cli):
    checkpoint = tmp_path / "state.json"  # paths as os.PathLike or str
    part = sera.tune(short_config, generations=1, seed=2, checkpoint=checkpoint, out=tmp_path / "part")
    assert part["summary"].iterations == 1
    with pytest.raises(ValueError, match="checkpoint"):  # an existing checkpoint is never replaced silently
        sera.tune(short_config, generations=1, seed=2, checkpoint=checkpoint, out=str(tmp_path / "again"))
    resumed = sera.tune(short_config, generations=3, seed=2, checkpoint=str(checkpoint), resume=True,
                        out=str(tmp_path / "resumed"))
    whole = sera.tune(short_config, generations=3, seed=2, out=str(tmp_path / "whole"))
    assert resumed["report"]["resumed_from_generation"] == 1
    assert np.array_equal(resumed["front"]["gains"], whole["front"]["gains"])
    assert (tmp_path / "resumed" / "pareto.csv").read_bytes() == (tmp_path / "whole" / "pareto.csv").read_bytes()

    # The command resumes a checkpoint written from Python, and the other way round.
    cli = run_cli("tune", "--config", short_config, "--generations", 3, "--seed", 2, "--quiet", "--checkpoint",
                  checkpoint, "--resume", "--out", tmp_path / "cli_resumed")
    assert cli.returncode == 0, cli.stderr
    assert (tmp_path / "cli_resumed" / "pareto.csv").read_bytes() == (tmp_path / "whole" / "pareto.csv").read_bytes()

    # Resuming with another problem is refused, naming what differs.
    with pytest.raises(ValueError, match="different problem(.|\n)*length_m: was 0.1, now 0.2"):
        sera.tune(short_config, generations=3, seed=2, link_length=0.2, checkpoint=checkpoint, resume=True,
                  out=str(tmp_path / "other"))


def test_a_dict_config_is_the_yaml_file(tmp_path, short_config):
    # Cold starts: a warm start from set 4 can make set 4 the whole short front for any seed.
    from_file = sera.tune(short_config, seed=6, generations=1, initial_population="none", out=str(tmp_path / "file"))
    from_dict = sera.tune({"scenario": {"duration_s": 3}, "tuning": {"population": 8, "generations": 1}},
                          seed=6, initial_population="none", out=str(tmp_path / "dict"))
    assert np.array_equal(from_file["front"]["gains"], from_dict["front"]["gains"])
    other_seed = sera.tune(short_config, seed=7, generations=1, initial_population="none",
                           out=str(tmp_path / "seed7"))
    assert not np.array_equal(from_file["front"]["gains"], other_seed["front"]["gains"])


def test_bad_input_raises_value_error_naming_the_field(tmp_path):
    cases = [
        (dict(config={"tuning": {"mutation_probability": 2}}), "tuning.mutation_probability"),
        (dict(config={"tuning": {"goals": [{"type": "tracking"}, {"type": "wobble", "hard": True}]}}),
         r"tuning.goals\[1\].type"),
        (dict(config={"plant": {"colour": "red"}}), "plant.colour"),
        (dict(population=2), "population"),
        (dict(generations=-1), "generations"),
        (dict(objectives="g1,speed"), "speed"),
        (dict(payloads="0,-1"), "payloads"),
        (dict(initial_population="set9"), "initial-population"),
        (dict(resume=True), "checkpoint"),
        (dict(link_length=-0.1), "link"),
    ]
    for kwargs, field in cases:
        with pytest.raises(ValueError, match=field):
            sera.tune(out=str(tmp_path / "never"), **kwargs)
    assert not (tmp_path / "never").exists()
    with pytest.raises(ValueError, match="no_such.yaml"):
        sera.tune(str(tmp_path / "no_such.yaml"), out=str(tmp_path / "never"))


def test_ctrl_c_stops_after_a_generation_and_the_run_resumes(tmp_path, short_config, read_json):
    # A child process tunes with a checkpoint; SIGINT once the checkpoint
    # exists stops it after that generation with KeyboardInterrupt, its folder
    # and checkpoint written; resuming one generation further gives the front
    # of an uninterrupted run of that length.
    checkpoint = tmp_path / "state.json"
    script = (
        "import sys, sera\n"
        "try:\n"
        f"    sera.tune({str(short_config)!r}, generations=1000, seed=9, threads=1, checkpoint={str(checkpoint)!r},"
        f" out={str(tmp_path / 'interrupted')!r})\n"
        "except KeyboardInterrupt:\n"
        "    sys.exit(42)\n"
    )
    child = subprocess.Popen([sys.executable, "-c", script], env=os.environ.copy())
    deadline = time.time() + 120
    while not checkpoint.exists() and time.time() < deadline and child.poll() is None:
        time.sleep(0.02)
    assert checkpoint.exists(), "no checkpoint written"
    child.send_signal(signal.SIGINT)
    assert child.wait(timeout=120) == 42
    stopped = read_json(tmp_path / "interrupted" / "summary.json")["generations_completed"]
    assert 0 <= stopped < 1000

    resumed = sera.tune(short_config, generations=stopped + 1, seed=9, checkpoint=str(checkpoint), resume=True,
                        out=str(tmp_path / "resumed"))
    whole = sera.tune(short_config, generations=stopped + 1, seed=9, out=str(tmp_path / "whole"))
    assert resumed["report"]["resumed_from_generation"] == stopped
    assert (tmp_path / "resumed" / "pareto.csv").read_bytes() == (tmp_path / "whole" / "pareto.csv").read_bytes()


def test_rows_name_their_missed_hard_goals_and_idealised_rotors_warn(tmp_path, source_dir):
    # The seed case: idealised rotors (limits off) under the default goals,
    # whose rotor band [0, m g] its gains cannot keep.
    text = (source_dir / "examples" / "configs" / "seed_case.yaml").read_text()
    text = text[: text.index("\nscenario:") + 1] + "scenario:\n  duration_s: 3\n  reference: {approach_s: 0}\n"
    text += "tuning:\n  population: 8\n  generations: 1\n"
    config = tmp_path / "seed_short.yaml"
    config.write_text(text)
    r = sera.tune(str(config), threads=1, out=str(tmp_path / "run"))
    rows = read_pareto(tmp_path / "run")
    misses = r["front"]["hard_goals_missed"]
    assert len(misses) == len(rows)
    for row, missed, meets in zip(rows, misses, r["front"]["meets_hard_goals"]):
        assert row["hard_goals_missed"] == "; ".join(missed)
        assert bool(missed) == (not meets)
    set4 = r["manual"]["hard_goals_missed"][0]
    assert any(m.startswith("rotor_forces: demanded ") for m in set4), set4
    assert all(rec["within_rotor_limits"] in (True, False, None) for rec in r["front"]["records"])
    if r["knee"] is not None and not r["front"]["records"][r["knee"]]["within_rotor_limits"]:
        assert any("knee) demanded rotor forces" in w for w in r["warnings"]), r["warnings"]
