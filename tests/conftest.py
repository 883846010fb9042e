"""Shared fixtures for the Python and Blender suites.

They test the staged build (build/ by default, or $A2B_BUILD): the `a2b` CLI
and the `_a2b` module staged in build/addon/a2b_blender/.
"""
import pathlib
import subprocess
import sys

import pytest

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))

from a2b_paths import ADDON_STAGE, ARTIFACTS, BUILD, CLI, ROOT  # noqa: E402,F401

sys.path.insert(0, str(ADDON_STAGE))


@pytest.fixture(scope="session")
def a2b_module():
    import _a2b

    return _a2b


@pytest.fixture(scope="session")
def cli():
    """Runs the a2b CLI; returns the CompletedProcess (text mode)."""
    assert CLI.exists(), f"{CLI} is missing: build first (scripts/dev test)"

    def run(*args, check=False):
        return subprocess.run([str(CLI), *map(str, args)], capture_output=True, text=True, check=check)

    return run


@pytest.fixture(scope="session")
def artifacts():
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    return ARTIFACTS
