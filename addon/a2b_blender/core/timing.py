"""Scene frames ↔ seconds, the convention every part agrees on (DESIGN.md,
"Time"): scene frame f is at (f − frame_start) / fps + offset seconds of the
recording, for any fps (fps / fps_base: 23.976, 29.97 … exactly), and the
96 Hz feature stream is sampled there. No bpy here: tested with plain pytest.
"""
import math

FEATURE_RATE = 96.0


def scene_fps(fps, fps_base=1.0):
    """Blender's frame rate: render.fps / render.fps_base (30 / 1.001 = 29.97…)."""
    if fps <= 0 or fps_base <= 0:
        raise ValueError(f"scene frame rate {fps}/{fps_base} is not positive")
    return fps / fps_base


def frame_seconds(frame, frame_start, fps, offset=0.0):
    """Seconds into the recording of scene `frame`."""
    return (frame - frame_start) / fps + offset


def frames_for(duration, frame_start, fps, offset=0.0):
    """The scene frames whose time lies in [0, duration) of the recording:
    frame_start .. frame_start + n − 1, n = ceil((duration − offset) · fps)."""
    count = max(0, math.ceil((duration - offset) * fps - 1e-9))
    return list(range(frame_start, frame_start + count))
