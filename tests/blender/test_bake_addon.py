"""The add-on's bake in real Blender (Debian's 3.4 with legacy actions, the
bpy modules 4.5 and 5.0 with slotted ones): one new Action per bake with an
F-curve per channel and a key on every frame, the frame range and the sound
strip set, the user's action untouched (the violin and bow: test_props.py);
bad input cancels with one sentence and leaves the scene as it was. The model is a seeded random one (tests/python/model_tools.py), never
a shipped model."""
import subprocess
import sys
import textwrap

import pytest

from a2b_paths import ROOT

sys.path.insert(0, str(ROOT / "tests" / "python"))

FPS = 24
SECONDS = 20.0


@pytest.fixture(scope="module")
def inputs(tmp_path_factory, a2b_module):
    from model_tools import write_random_model

    folder = tmp_path_factory.mktemp("bake_inputs")
    model = write_random_model(folder / "tiny.safetensors", a2b_module, seed=3, hidden=16, k=5)
    audio = folder / "take twenty.flac"
    example = ROOT / "examples" / "piano_phrase.flac"
    subprocess.run(["sox", str(example), str(example), str(audio), "trim", "0", str(SECONDS)], check=True)
    garbage = folder / "garbage.wav"
    garbage.write_bytes(b"RIFF not really a wave file" * 40)
    empty = folder / "empty.wav"
    empty.write_bytes(b"")
    return {"model": str(model), "audio": str(audio), "garbage": str(garbage), "empty": str(empty)}


SETUP = """
import a2b_blender
a2b_blender.register()
from a2b_blender.anim.keys import action_fcurves
scene = bpy.context.scene
scene.render.fps = {fps}
settings = scene.a2b
settings.instrument = "violin"
settings.model_path = {model!r}
settings.audio_path = {audio!r}
settings.start_frame = 1

def fingerprint():
    from a2b_blender.scene.sound import strips as all_strips
    strips = all_strips(scene)
    return {{
        "objects": sorted(o.name for o in bpy.data.objects),
        "actions": sorted((a.name, len(action_fcurves(a))) for a in bpy.data.actions),
        "strips": sorted(s.name for s in strips) if strips else [],
        "range": [scene.frame_start, scene.frame_end],
    }}

def call(op):
    try:
        return [sorted(op()), None]
    except RuntimeError as error:
        return [["CANCELLED"], str(error)]
"""


def test_bake_writes_a_new_action_per_bake(blender, inputs):
    info = blender(SETUP.format(fps=FPS, **inputs) + textwrap.dedent("""
        bpy.ops.a2b.add_performer()
        arm = settings.target
        # The user's own action, keyed by hand, and an NLA track.
        arm.animation_data_create()
        pose = arm.pose.bones["hand.L"]
        pose.rotation_quaternion = (0.9, 0.1, 0.0, 0.0)
        pose.keyframe_insert("rotation_quaternion", frame=5)
        mine = arm.animation_data.action
        mine_keys = [[tuple(k.co) for k in fc.keyframe_points] for fc in action_fcurves(mine)]
        track = arm.animation_data.nla_tracks.new()
        track.name = "user track"
        first = call(bpy.ops.a2b.bake_performance)
        action1 = arm.animation_data.action
        curves = action_fcurves(action1)
        from a2b_blender.scene.sound import strips as all_strips
        strips = all_strips(scene)
        second = call(bpy.ops.a2b.bake_performance)
        action2 = arm.animation_data.action
        result({
            "first": first, "second": second,
            "names": [action1.name, action2.name],
            "curves": len(curves), "animated": len({fc.data_path for fc in curves}),
            "keys": sorted({len(fc.keyframe_points) for fc in curves}),
            "first_frame": curves[0].keyframe_points[0].co[0], "last_frame": curves[0].keyframe_points[-1].co[0],
            "range": [scene.frame_start, scene.frame_end],
            "strips": [(s.name, s.frame_start, s.type) for s in strips],
            "action1_intact": len(action_fcurves(bpy.data.actions[action1.name])) == len(curves),
            "mine_same": mine_keys == [[tuple(k.co) for k in fc.keyframe_points] for fc in action_fcurves(mine)],
            "tracks": [t.name for t in arm.animation_data.nla_tracks],
        })
    """))
    frames = int(SECONDS * FPS)
    assert info["first"][0] == ["FINISHED"] and info["second"][0] == ["FINISHED"], info
    assert info["names"] == ["take twenty", "take twenty.001"]
    assert info["animated"] == 45 and info["curves"] == 45 * 4
    assert info["keys"] == [frames]
    assert info["first_frame"] == 1 and info["last_frame"] == frames
    assert info["range"] == [1, frames]
    assert info["strips"][0] == ["take twenty", 1, "SOUND"] or info["strips"][0] == ("take twenty", 1, "SOUND")
    assert info["action1_intact"] and info["mine_same"]
    assert info["tracks"] == ["user track"]


@pytest.mark.parametrize("case, words", [
    ("missing", "no such file"),
    ("empty", "file is empty"),
    ("garbage", "not an audio file a2b can read"),
    ("no_model", "no such model file"),
    ("bones", "lacks bones the bake needs"),
])
def test_bad_input_cancels_and_changes_nothing(blender, inputs, case, words):
    audio = {"missing": inputs["audio"] + ".nope", "empty": inputs["empty"], "garbage": inputs["garbage"]}.get(
        case, inputs["audio"])
    info = blender(SETUP.format(fps=FPS, model=inputs["model"], audio=audio) + textwrap.dedent(f"""
        bpy.ops.a2b.add_performer()
        if {case!r} == "no_model":
            settings.model_path = "/nonexistent/model.safetensors"
        if {case!r} == "bones":
            data = bpy.data.armatures.new("stick")
            stick = bpy.data.objects.new("stick", data)
            scene.collection.objects.link(stick)
            bpy.context.view_layer.objects.active = stick
            bpy.ops.object.mode_set(mode="EDIT")
            bone = data.edit_bones.new("spine")
            bone.tail = (0, 0, 1)
            bpy.ops.object.mode_set(mode="OBJECT")
            settings.target = stick
        before = fingerprint()
        outcome = call(bpy.ops.a2b.bake_performance)
        result({{"outcome": outcome, "same": before == fingerprint()}})
    """))
    status, message = info["outcome"]
    assert status == ["CANCELLED"]
    assert message is not None and words in message, message
    assert len(message.strip().splitlines()) == 1
    assert info["same"]


def test_bake_from_a_trimmed_sound_strip_at_29_97_fps(blender, inputs):
    """The strip's start and trims and an NTSC rate are respected: keys cover
    exactly the strip's visible frames, and frame f is posed for recording
    time (f − strip start) / 29.97 s (checked against _a2b.bake_poses)."""
    info = blender(SETUP.format(fps=30, **inputs) + textwrap.dedent("""
        import numpy as np
        scene.render.fps_base = 1.001
        bpy.ops.a2b.add_performer()
        from a2b_blender.scene import sound
        strip = sound.add_sound_strip(scene, "take", settings.audio_path, 100)
        strip.frame_offset_start = 30          # trims the first 30 frames (1.001 s)
        strip.frame_offset_end = 60
        scene.sequence_editor.active_strip = strip
        settings.source = "STRIP"
        before = len(sound.strips(scene))
        outcome = call(bpy.ops.a2b.bake_performance)
        arm = settings.target
        curves = action_fcurves(arm.animation_data.action)
        fc = next(c for c in curves if c.data_path == 'pose.bones["hand.L"].rotation_quaternion' and c.array_index == 0)
        frames = [k.co[0] for k in fc.keyframe_points]
        values = [k.co[1] for k in fc.keyframe_points]
        from a2b_blender.core import native
        from a2b_blender.core.paths import rig_file
        fps = 30 / 1.001
        times = [(f - 100) / fps for f in frames]
        ref = native.load().bake_poses(rig_file("violin"), times, audio=settings.audio_path, model=settings.model_path)
        index = ref["bones"].index("hand.L")
        result({"outcome": outcome, "first": frames[0], "last": frames[-1],
                "strip": [strip.frame_final_start, strip.frame_final_end], "strips_added": len(sound.strips(scene)) - before,
                "worst": float(np.abs(np.array(values) - ref["rotations"][:, index, 0]).max()),
                "range": [scene.frame_start, scene.frame_end]})
    """))
    assert info["outcome"][0] == ["FINISHED"], info
    assert info["strip"] == [130, 100 + int(round(20 * 30 / 1.001)) - 60] or info["strip"][0] == 130
    assert info["first"] == 130 and info["last"] == info["strip"][1] - 1
    assert info["range"] == [130, info["strip"][1] - 1]
    assert info["strips_added"] == 0  # the strip is the source: no second sound
    assert info["worst"] < 1e-5


def test_nla_tweak_mode_and_linked_rigs_are_refused(blender, inputs, tmp_path):
    library = tmp_path / "library.blend"
    info = blender(SETUP.format(fps=FPS, **inputs) + textwrap.dedent(f"""
        bpy.ops.a2b.add_performer()
        arm = settings.target
        # NLA tweak mode: a strip being edited.
        action = bpy.data.actions.new("user take")
        arm.animation_data_create()
        track = arm.animation_data.nla_tracks.new()
        track.strips.new("user take", 1, action)
        track.strips[0].select = True
        arm.animation_data.use_tweak_mode = True
        before = fingerprint()
        tweak = call(bpy.ops.a2b.bake_performance)
        same_tweak = before == fingerprint()
        arm.animation_data.use_tweak_mode = False
        # A linked armature (not a library override).
        bpy.data.libraries.write({str(library)!r}, {{arm.data, arm}})
        with bpy.data.libraries.load({str(library)!r}, link=True) as (data_from, data_to):
            data_to.objects = [name for name in data_from.objects if name == arm.name]
        linked = data_to.objects[0]
        scene.collection.objects.link(linked)
        settings.target = linked
        before = fingerprint()
        link = call(bpy.ops.a2b.bake_performance)
        result({{"tweak": tweak, "same_tweak": same_tweak, "link": link, "same_link": before == fingerprint()}})
    """))
    assert info["tweak"][0] == ["CANCELLED"] and "NLA tweak mode" in info["tweak"][1]
    assert info["link"][0] == ["CANCELLED"] and "is linked from" in info["link"][1]
    assert info["same_tweak"] and info["same_link"]
