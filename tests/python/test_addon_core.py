"""The add-on's Blender-free helpers (addon/a2b_blender/core), with plain pytest."""
import importlib.util
import sys

import numpy as np
import pytest

from a2b_paths import ROOT


def load(name):
    path = ROOT / "addon" / "a2b_blender" / "core" / f"{name}.py"
    spec = importlib.util.spec_from_file_location(f"a2b_core_{name}", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


timing = load("timing")


@pytest.mark.parametrize("fps, base, expected", [(24, 1, 24.0), (30, 1.001, 29.97002997002997),
                                                  (24, 1.001, 23.976023976023978), (60, 1, 60.0)])
def test_scene_fps(fps, base, expected):
    assert timing.scene_fps(fps, base) == pytest.approx(expected, rel=1e-15)


def test_frame_seconds_are_exact_for_ntsc_rates(a2b_module):
    fps = timing.scene_fps(30, 1.001)
    # One hour of 29.97 fps: frame 107892 is at 3599.9964 s (not 3603.6), exactly 107892 · 1001 / 30000,
    # also when Blender's float32 fps_base makes fps 29.9700286.
    for rate in (fps, 30 / float(np.float32(1.001))):
        assert a2b_module.frame_seconds([0, 107892, 0.5], rate).tolist() == [0.0, 107892 * 1001 / 30000,
                                                                            0.5 * 1001 / 30000]


def test_frames_for_covers_the_recording(a2b_module):
    twenty_seconds = {"frames": 20 * 44100, "sample_rate": 44100}
    frames = timing.frames_for(a2b_module, twenty_seconds, 1, 24.0)
    assert frames[0] == 1 and len(frames) == 480
    assert a2b_module.frame_seconds([frames[-1] - 1], 24.0)[0] < 20.0
    assert len(timing.frames_for(a2b_module, twenty_seconds, 10, timing.scene_fps(30, 1.001))) == 600  # ceil(20 · 29.97)
    one_more = {"frames": 20 * 44100 + 1, "sample_rate": 44100}  # frame 480 starts inside the recording
    assert len(timing.frames_for(a2b_module, one_more, 1, 24.0)) == 481
    with pytest.raises(ValueError, match="not positive"):
        timing.scene_fps(0)


def test_headless_fps_is_the_clis(a2b_module):
    """headless.py --fps takes the rate as `a2b bake --fps` does (the core's rational)."""
    import types

    spec = importlib.util.spec_from_file_location("a2b_headless", ROOT / "addon" / "a2b_blender" / "headless.py")
    headless = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(headless)
    for fps, expected in [(24, (24, 1.0)), (29.97, (30, 1.001)), (23.976, (24, 1.001)), (25.5, (51, 2.0))]:
        scene = types.SimpleNamespace(render=types.SimpleNamespace(fps=0, fps_base=0))
        headless.set_fps(scene, fps, a2b_module)
        assert (scene.render.fps, scene.render.fps_base) == expected, fps
    with pytest.raises(SystemExit):
        headless.set_fps(scene, 12, a2b_module)  # outside [23.976, 120], as for the CLI
