"""Editable curves and playback, in every Blender of the matrix (issue 16):
the bake's key reduction (the core's, _a2b.reduce_keys) keeps every bone
within the tolerance of the dense bake at every frame, as Blender itself
evaluates the F-curves (Bezier handles and all); linear keys on twos sit on
every second frame only (and the readout says how far the frames between
stray: the random test model's motion jumps by up to ~150° from one frame to
the next, which no key on twos can follow); constant channels get no F-curve (the bone holds the
value); the readout and the report say keys before and after and the largest
deviation; the bake sets the scene to sync with the audio (option).

Tolerance: the option's 0.5°, plus 0.01° for float32 keys and handles (the
core measures in double precision)."""
import textwrap

from test_bake_addon import FPS, SETUP, inputs  # noqa: F401  (the fixture is used by name)

TOLERANCE_DEGREES = 0.5
ROUNDING_DEGREES = 0.01

READ = """
import math
import numpy as np

def curves_of(action):
    out = {}
    for fc in action_fcurves(action):
        bone = fc.data_path.split('"')[1]
        out.setdefault((bone, fc.data_path.rsplit(".", 1)[1]), {})[fc.array_index] = fc
    return out

def rotations(arm, action, frames, bones=None):
    '''{bone: [F, 4]} as Blender evaluates the action's F-curves, for `bones` (default: those the action
    keys); a component without an F-curve (dropped as constant): the bone's own value.'''
    out, curves = {}, curves_of(action)
    for bone in bones or sorted({b for b, prop in curves if prop == "rotation_quaternion"}):
        comps = curves.get((bone, "rotation_quaternion"), {})
        q = np.empty((len(frames), 4))
        for c in range(4):
            if c in comps:
                q[:, c] = [comps[c].evaluate(f) for f in frames]
            else:
                q[:, c] = arm.pose.bones[bone].rotation_quaternion[c]
        out[bone] = q
    return out

def worst_angle(a, b):
    worst = 0.0
    for bone in a:
        qa = a[bone] / np.linalg.norm(a[bone], axis=1, keepdims=True)
        qb = b[bone] / np.linalg.norm(b[bone], axis=1, keepdims=True)
        cos = np.clip(np.abs(np.sum(qa * qb, axis=1)), 0.0, 1.0)
        worst = max(worst, float(np.degrees(2 * np.arccos(cos)).max()))
    return worst

def keys_of(action):
    return sum(len(fc.keyframe_points) for fc in action_fcurves(action))
"""


def test_key_reduction_sync_and_readout(blender, inputs):  # noqa: F811
    info = blender(SETUP.format(fps=FPS, **inputs) + READ + textwrap.dedent("""
        scene.sync_mode = "NONE"
        bpy.ops.a2b.add_performer()
        arm = settings.target
        settings.sync_audio = False
        dense_outcome = call(bpy.ops.a2b.bake_performance)
        sync_off = scene.sync_mode
        dense = arm.animation_data.action
        frames = list(range(scene.frame_start, scene.frame_end + 1))
        baked = rotations(arm, dense, frames)
        settings.sync_audio = True
        settings.reduce_keys = True
        settings.reduce_tolerance = TOLERANCE
        outcome = call(bpy.ops.a2b.bake_performance)
        reduced = arm.animation_data.action
        readout = settings.last_bake
        bezier = worst_angle(baked, rotations(arm, reduced, frames, list(baked)))
        interpolations = sorted({k.interpolation for fc in action_fcurves(reduced) for k in fc.keyframe_points})
        settings.key_interpolation = "LINEAR"
        settings.key_step = "TWOS"
        twos_outcome = call(bpy.ops.a2b.bake_performance)
        twos = arm.animation_data.action
        twos_frames = sorted({int(k.co[0]) for fc in action_fcurves(twos) for k in fc.keyframe_points})
        linear = worst_angle(baked, rotations(arm, twos, frames, list(baked)))
        result({"outcomes": [dense_outcome, outcome, twos_outcome], "sync": [sync_off, scene.sync_mode],
                "bezier": bezier, "linear_twos": linear, "readout": readout, "twos_readout": settings.last_bake,
                "keys": [keys_of(dense), keys_of(reduced), keys_of(twos)],
                "curves": [len(action_fcurves(a)) for a in (dense, reduced, twos)],
                "interpolations": interpolations, "twos_frames": twos_frames, "range": [frames[0], frames[-1]]})
    """.replace("TOLERANCE", repr(TOLERANCE_DEGREES))))
    print(f"\n{blender.name}: keys {info['keys']}, F-curves {info['curves']}; Bezier worst {info['bezier']:.3f}°, "
          f"linear on twos worst {info['linear_twos']:.3f}°\n  {info['readout']}\n  {info['twos_readout']}")
    assert all(o[0] == ["FINISHED"] for o in info["outcomes"]), info["outcomes"]
    assert info["sync"] == ["NONE", "AUDIO_SYNC"]
    assert info["bezier"] <= TOLERANCE_DEGREES + ROUNDING_DEGREES, info["bezier"]
    # The test model is a seeded random one: its motion is jittery, so the reduction keeps a third of
    # the keys at 0.5° (a trained model's smooth motion keeps far fewer, bench/blender_bake.py).
    assert info["keys"][1] < info["keys"][0] / 2, info["keys"]
    assert info["curves"][1] < info["curves"][0], "constant channels keep their F-curves"
    assert info["interpolations"] == ["BEZIER"]
    first, last = info["range"]
    assert all((f - first) % 2 == 0 or f == last for f in info["twos_frames"]), info["twos_frames"]
    # The readout: take, frames, fps, keys, bones, and for a reduction the keys before and the deviation.
    reported = float(info["readout"].split("within ")[1].split("°")[0])
    assert abs(reported - info["bezier"]) < ROUNDING_DEGREES + 0.005, (reported, info["bezier"])
    assert f"from {info['keys'][0]}" in info["readout"] and f"{info['keys'][1]} keys on" in info["readout"]
    assert "frames at 24 fps" in info["readout"] and "bones" in info["readout"]
    reported_twos = float(info["twos_readout"].split("within ")[1].split("°")[0])
    assert abs(reported_twos - info["linear_twos"]) < ROUNDING_DEGREES + 0.005, (reported_twos, info["linear_twos"])
