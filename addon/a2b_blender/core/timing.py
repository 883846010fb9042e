"""Scene frames ↔ seconds, the convention every part agrees on (DESIGN.md,
"Time"): scene frame f is at (f − frame_start) / fps + offset seconds of the
recording, for any fps (fps / fps_base: 23.976, 29.97 … exactly), and the
96 Hz feature stream is sampled there. The grid itself is the core's, as
`a2b bake` uses it: how many frames a recording has (_a2b.frame_count) and
their seconds at the exact rate (_a2b.frame_seconds). No bpy here: tested with
plain pytest.
"""
FEATURE_RATE = 96.0


def scene_fps(fps, fps_base=1.0):
    """Blender's frame rate: render.fps / render.fps_base (30 / 1.001 = 29.97…)."""
    if fps <= 0 or fps_base <= 0:
        raise ValueError(f"scene frame rate {fps}/{fps_base} is not positive")
    return fps / fps_base


def frames_for(a2b, info, frame_start, fps):
    """The scene frames of a recording (`info`: a2b.audio_info's dict) in a
    scene at `fps`: frame_start .. frame_start + n − 1, n from the core's one
    frame grid (the frames k with k / fps < duration, as `a2b bake` counts them)."""
    count = a2b.frame_count(info["frames"], info["sample_rate"], fps)
    return list(range(frame_start, frame_start + count))
