"""Shared fixtures for the Python and Blender suites.

They test the staged build (build/ by default, or $A2B_BUILD): the `a2b` CLI
and the `_a2b` module staged in build/addon/a2b_blender/.
"""
import os
import pathlib
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parent.parent
BUILD = pathlib.Path(os.environ.get("A2B_BUILD", ROOT / "build")).resolve()
ADDON_STAGE = BUILD / "addon" / "a2b_blender"
CLI = BUILD / "a2b"
ARTIFACTS = ROOT / "tests" / "artifacts"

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
