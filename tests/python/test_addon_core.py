"""The add-on's Blender-free helpers (addon/a2b_blender/core), with plain pytest."""
import importlib.util
import sys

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


def test_frame_seconds_are_exact_for_ntsc_rates():
    fps = timing.scene_fps(30, 1.001)
    # One hour of 29.97 fps: frame 107893 (= 1 + 3600 · 29.97…) is at 3600.0 s, not 3603.6.
    assert timing.frame_seconds(1 + 107892, 1, fps) == pytest.approx(3599.9966, abs=1e-3)
    assert timing.frame_seconds(1, 1, fps, offset=2.5) == 2.5


def test_frames_for_covers_the_recording(a2b_module):
    twenty_seconds = {"frames": 20 * 44100, "sample_rate": 44100}
    frames = timing.frames_for(a2b_module, twenty_seconds, 1, 24.0)
    assert frames[0] == 1 and len(frames) == 480
    assert timing.frame_seconds(frames[-1], 1, 24.0) < 20.0
    assert len(timing.frames_for(a2b_module, twenty_seconds, 10, timing.scene_fps(30, 1.001))) == 600  # ceil(20 · 29.97)
    one_more = {"frames": 20 * 44100 + 1, "sample_rate": 44100}  # frame 480 starts inside the recording
    assert len(timing.frames_for(a2b_module, one_more, 1, 24.0)) == 481
    with pytest.raises(ValueError, match="not positive"):
        timing.scene_fps(0)
