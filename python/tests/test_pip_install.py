# `pip install .` (pyproject.toml + setup.py) into a fresh virtual environment,
# reusing this build (SERA_CMAKE_BUILD_DIR), then `import sera` from outside the
# source and build trees: the installed module is the built one and works.
import os
import pathlib
import subprocess
import sys


def test_pip_install_into_a_venv(tmp_path, source_dir):
    build_dir = os.environ.get("SERA_BUILD_DIR")
    assert build_dir, "SERA_BUILD_DIR is not set (run through ctest)"
    venv = tmp_path / "venv"
    # --system-site-packages: Debian's NumPy (the module's one dependency);
    # no pip of its own (ensurepip takes seconds): Debian's pip installs into it.
    subprocess.run([sys.executable, "-m", "venv", "--system-site-packages", "--without-pip", str(venv)], check=True)
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["SERA_CMAKE_BUILD_DIR"] = build_dir
    pip = subprocess.run([sys.executable, "-m", "pip", "--python", str(venv / "bin" / "python"), "install", "--no-build-isolation", "--no-deps", "--no-index",
                          str(source_dir)], capture_output=True, text=True, env=env, cwd=tmp_path, timeout=600)
    assert pip.returncode == 0, pip.stdout + pip.stderr
    assert "Successfully installed sera-" in pip.stdout

    env.pop("SERA_CMAKE_BUILD_DIR")
    check = subprocess.run([str(venv / "bin" / "python"), "-c",
                            "import sera, importlib.metadata as m; "
                            "print(sera.__file__); print(sera.__version__, m.version('sera')); "
                            "print(sera.simulate(gains='set4')['metrics']['status'])"],
                           capture_output=True, text=True, env=env, cwd=tmp_path, timeout=600)
    assert check.returncode == 0, check.stderr
    where, versions, status = check.stdout.split("\n")[:3]
    assert pathlib.Path(where).is_relative_to(venv), where
    version, metadata_version = versions.split()
    assert version == metadata_version  # setup.py reads the CMake project's version
    assert status == "completed"
    built = sorted(pathlib.Path(build_dir, "python").glob("sera*.so"))
    assert len(built) == 1 and pathlib.Path(where).read_bytes() == built[0].read_bytes()
