# examples/python/ run as a user runs them, so that they cannot rot.
import importlib.util
import os
import subprocess
import sys

import sera


def test_tune_new_arm(tmp_path, source_dir):
    script = source_dir / "examples" / "python" / "tune_new_arm.py"
    png = tmp_path / "front.png"
    run = subprocess.run([sys.executable, str(script), "--population", "8", "--generations", "1",
                          "--run", str(tmp_path / "run"), "--out", str(png)], capture_output=True, text=True, timeout=600,
                         env=dict(os.environ, PYTHONPATH=os.path.dirname(sera.__file__)),
                         cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    assert "nsga2 on pid_tuning" in run.stdout
    assert f"run folder: {tmp_path / 'run'}" in run.stdout
    assert (tmp_path / "run" / "pareto.csv").exists()
    assert "gain sets; knee (row" in run.stdout
    assert "kd_eta3" in run.stdout
    if importlib.util.find_spec("matplotlib") is not None:
        assert png.stat().st_size > 0
    else:
        assert "no plot" in run.stdout
