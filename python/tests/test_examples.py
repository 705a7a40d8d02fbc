# examples/python/ run as a user runs them, so that they cannot rot.
import importlib.util
import os
import subprocess
import sys

import sera


def test_tune_new_arm(tmp_path, source_dir):
    script = source_dir / "examples" / "python" / "tune_new_arm.py"
    png = tmp_path / "front.png"
    run = subprocess.run([sys.executable, str(script), "--population", "12", "--generations", "2",
                          "--out", str(png)], capture_output=True, text=True, timeout=600,
                         env=dict(os.environ, PYTHONPATH=os.path.dirname(sera.__file__)),
                         cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    assert "nsga2 on pid_tuning" in run.stdout
    assert "gain sets; knee G1" in run.stdout
    assert "kd_eta3" in run.stdout
    if importlib.util.find_spec("matplotlib") is not None:
        assert png.stat().st_size > 0
    else:
        assert "no plot" in run.stdout
