# sera.simulate against `sera simulate`: the same metrics to the last bit,
# the same trajectory columns and values, the same error messages.
import csv

import numpy as np
import pytest

import sera


def physics(metrics):
    """The metrics without the run's wall time, which no two runs share, and
    without the CLI's tuning-goal values (not part of sera.simulate's metrics yet)."""
    return {k: v for k, v in metrics.items() if k not in ("wall_time_s", "goals")}


def test_default_case_matches_the_cli(tmp_path, run_cli, read_json):
    result = sera.simulate()
    cli = run_cli("simulate", "--out", tmp_path)
    assert cli.returncode == 0, cli.stderr
    metrics = read_json(tmp_path / "metrics.json")
    # metrics.json adds what the command knows about its inputs.
    for key in ("config", "gains", "integrator", "settling_band", "tracking_threshold_m"):
        metrics.pop(key, None)
    assert physics(result["metrics"]) == physics(metrics)
    assert result["gains"] == "config"  # the embedded default's own gains
    assert result["metrics"]["status"] == "completed"
    assert result["metrics"]["within_rotor_limits"] is True

    with open(tmp_path / "trajectory.csv", newline="") as f:
        rows = list(csv.reader(f))
    assert result["columns"] == rows[0]
    table = np.array(rows[1:], dtype=float)
    trajectory = result["trajectory"]
    assert trajectory.shape == table.shape
    # The CSV keeps 10 significant digits (time 4 decimals).
    np.testing.assert_allclose(trajectory, table, rtol=1e-9, atol=1e-4 * 0.5)
    t = trajectory[:, result["columns"].index("t")]
    assert np.all(np.diff(t) > 0)


def test_gains_by_name_csv_row_and_array_agree(source_dir):
    table = source_dir / "examples" / "seed_tables" / "gain_sets.csv"
    by_name = sera.simulate(gains="set2")
    by_row = sera.simulate(gains=table, row=1)
    with open(table, newline="") as f:
        rows = list(csv.DictReader(f))
    names = [c for c in rows[0] if c.startswith(("kp_", "ki_", "kd_"))]
    as_array = sera.simulate(gains=np.array([float(rows[1][c]) for c in names]))
    assert rows[1]["set"] == "set2"
    assert physics(by_name["metrics"]) == physics(by_row["metrics"]) == physics(as_array["metrics"])
    assert physics(by_name["metrics"]) != physics(sera.simulate(gains="set4")["metrics"])


def test_config_as_path_and_as_dict(source_dir):
    free_fall = sera.simulate(config=source_dir / "examples" / "configs" / "free_fall.yaml")
    assert free_fall["config"].endswith("free_fall.yaml")
    assert free_fall["gains"] == "none"
    z = free_fall["trajectory"][:, free_fall["columns"].index("z")]
    assert z[-1] < z[0]  # no controller: it falls
    # A dict with the YAML layout is the same configuration as the option.
    as_dict = sera.simulate(config={"simulation": {"integrator": "cvode-bdf"}})
    as_kwarg = sera.simulate(integrator="cvode-bdf")
    assert as_dict["integrator"] == "cvode-bdf"
    assert physics(as_dict["metrics"]) == physics(as_kwarg["metrics"])
    assert physics(as_dict["metrics"]) != physics(sera.simulate()["metrics"])


def test_bad_config_raises_value_error_with_the_cli_message(tmp_path, run_cli):
    bad = tmp_path / "bad.yaml"
    bad.write_text("simulation:\n  integratr: rk4\n")
    with pytest.raises(ValueError) as error:
        sera.simulate(config=bad)
    message = str(error.value)
    assert "integratr" in message
    cli = run_cli("simulate", "--config", bad)
    assert cli.returncode == 2
    assert message in cli.stderr

    with pytest.raises(ValueError, match="integratr"):
        sera.simulate(config={"simulation": {"integratr": "rk4"}})
    with pytest.raises(ValueError, match="integrator"):
        sera.simulate(integrator="euler")
    with pytest.raises(ValueError, match="gains"):
        sera.simulate(gains=np.ones(5))
    with pytest.raises(ValueError, match="row"):
        sera.simulate(gains="set2", row=1)
