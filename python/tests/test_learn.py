# sera.learn against `sera learn reset` and `sera learn vol` for the same
# settings and seed.
import numpy as np

import sera


def test_reset_matches_the_cli(tmp_path, run_cli, read_json):
    result = sera.learn.reset(env="maze4", method="msr", runs=4, seed=3, threads=2)
    cli = run_cli("learn", "reset", "--env", "maze4", "--method", "msr", "--runs", 4, "--seed", 3,
                  "--out", tmp_path)
    assert cli.returncode == 0, cli.stderr
    cli_json = read_json(tmp_path / "results.json")
    expected = cli_json["methods"]["msr"]
    msr = dict(result["methods"]["msr"])
    runs = msr.pop("per_run")
    assert msr == expected
    assert result["env"] == {key: cli_json["env"][key] for key in result["env"]}
    assert runs["resets"].shape == (4,)
    assert np.mean(runs["resets"]) == expected["resets"]["mean"]


def test_reset_all_methods_and_thread_independence():
    one = sera.learn.reset(env="maze4", runs=3, seed=2, threads=1, max_episodes=400)
    two = sera.learn.reset(env="maze4", runs=3, seed=2, threads=2, max_episodes=400)
    assert set(one["methods"]) == {"standard", "fp", "msr", "srr", "reset-policy"}
    for name in one["methods"]:
        assert np.array_equal(one["methods"][name]["per_run"]["resets"], two["methods"][name]["per_run"]["resets"])


def test_vol_matches_the_cli(tmp_path, run_cli, read_json):
    result = sera.learn.vol(strategy="realistic", model="mle", runs=3, steps=15, seed=4)
    cli = run_cli("learn", "vol", "--strategy", "realistic", "--model", "mle", "--runs", 3,
                  "--steps", 15, "--seed", 4, "--out", tmp_path)
    assert cli.returncode == 0, cli.stderr
    row = read_json(tmp_path / "results.json")["rows"][0]
    summary = result["summary"]
    for key in ("decisions_to_learn", "decision_accuracy_pct", "failures", "forced_learnings",
                "needed_steps", "learning_episodes", "unconverged_learning_phases", "runs"):
        assert summary[key] == row[key], key
    assert result["per_run"]["failures"].shape == (3,)
