# Shared fixtures of the sera module's tests. ctest sets PYTHONPATH to the
# build's python/ folder, SERA_BINARY to the `sera` executable and
# SERA_SOURCE_DIR to the source root (see python/CMakeLists.txt).
import json
import os
import pathlib
import subprocess

import pytest


@pytest.fixture(scope="session")
def source_dir():
    return pathlib.Path(os.environ.get("SERA_SOURCE_DIR", pathlib.Path(__file__).parents[2]))


@pytest.fixture(scope="session")
def run_cli():
    """Runs `sera ARGS...`; returns the completed process (stdout, stderr, returncode)."""
    binary = os.environ.get("SERA_BINARY")
    if not binary:
        pytest.fail("SERA_BINARY is not set (run through ctest)")

    def run(*args):
        return subprocess.run([binary, *map(str, args)], capture_output=True, text=True, timeout=600)

    return run


@pytest.fixture
def read_json():
    def read(path):
        with open(path, encoding="utf-8") as f:
            return json.load(f)

    return read
