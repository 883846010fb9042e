import sys
import pathlib

import pytest

sys.path.insert(0, str(pathlib.Path(__file__).parent))

from blender_run import RUNNERS, run_in_blender  # noqa: E402


@pytest.fixture(params=RUNNERS)
def blender(request, tmp_path):
    """run(code) inside each supported Blender in turn."""
    def run(code, **kwargs):
        return run_in_blender(code, tmp_path, runner=request.param, **kwargs)

    run.name = request.param
    return run
