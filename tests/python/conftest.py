"""Fixtures of the Python module's tests (tests/CMakeLists.txt runs them with pytest).

The build under test is named by the environment, as ctest sets it: REGRASP_CLI (the regrasp
executable of the same build, whose outputs are the expectations), REGRASP_SOURCE_DIR (the
checkout, for scenes/) and PYTHONPATH (that build's python/ directory, so that the module
imported is the one built beside REGRASP_CLI).
"""
import os
import pathlib
import subprocess

import pytest


@pytest.fixture(scope="session")
def root():
    return pathlib.Path(os.environ.get("REGRASP_SOURCE_DIR", pathlib.Path(__file__).parents[2]))


@pytest.fixture(scope="session")
def cli(root):
    path = pathlib.Path(os.environ.get("REGRASP_CLI", root / "build" / "bin" / "regrasp"))
    assert path.is_file(), f"no regrasp executable at {path} (set REGRASP_CLI)"
    return path


@pytest.fixture(scope="session")
def run_cli(cli):
    """Runs `regrasp ARGS...`; returns the CompletedProcess (text)."""
    def run(*args):
        return subprocess.run([str(cli), *map(str, args)], capture_output=True, text=True,
                              timeout=600)
    return run
