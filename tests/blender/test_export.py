"""Exported clips re-import in a fresh Blender with the same bones and the same
hand and finger joints, frame for frame, and keep the take's name: FBX (Unity
preset) and GLB, from every Blender of the matrix; the GLB passes the Khronos
validator and names its clip after the take."""
import json
import sys
import textwrap

import pytest

from a2b_paths import ROOT
from blender_run import RUNNERS, run_in_blender

sys.path.insert(0, str(ROOT / "tests" / "python"))

FRAMES = [1, 50, 100, 150, 200]
HAND_BONES = ["hand.L", "hand.R", "f_index.03.L", "f_middle.02.R", "thumb.03.L", "f_pinky.01.R", "forearm.L"]


@pytest.fixture(scope="module")
def tiny_model(tmp_path_factory, a2b_module):
    from model_tools import write_random_model

    return str(write_random_model(tmp_path_factory.mktemp("export") / "tiny.safetensors", a2b_module, seed=9))


def heads(obj_expr):
    return textwrap.dedent(f"""
        def heads(arm, names, frames):
            out = {{}}
            for f in frames:
                bpy.context.scene.frame_set(f)
                graph = bpy.context.evaluated_depsgraph_get()
                ev = arm.evaluated_get(graph)
                out[f] = {{n: list(ev.matrix_world @ ev.pose.bones[n].head) for n in names if n in ev.pose.bones}}
            return out
        arm = {obj_expr}
    """)


def baked_and_ready_to_export(instrument, model, fmt, out):
    """Blender code: a performer added and baked from the bundled phrase, its
    export set to `fmt` at `out` (`scene` and `settings` are defined)."""
    return textwrap.dedent(f"""
        import a2b_blender
        a2b_blender.register()
        scene = bpy.context.scene
        settings = scene.a2b
        settings.instrument = {instrument!r}
        settings.model_path = {model!r}
        settings.audio_path = {str(ROOT / "examples" / "piano_phrase.flac")!r}
        bpy.ops.a2b.add_performer()
        bpy.ops.a2b.bake_performance()
        settings.export_format = {fmt!r}
        settings.export_path = {str(out)!r}
    """)


@pytest.mark.parametrize("runner", RUNNERS)
@pytest.mark.parametrize("fmt, ext", [("FBX_UNITY", "fbx"), ("GLB", "glb")])
def test_export_reimports_with_the_same_joints(runner, fmt, ext, tmp_path, tiny_model):
    out = tmp_path / f"clip.{ext}"
    baked = run_in_blender(baked_and_ready_to_export("violin", tiny_model, fmt, out) + textwrap.dedent("""
        bpy.ops.a2b.export_clip()
    """) + heads("settings.target") + textwrap.dedent(f"""
        result({{"bones": len(arm.data.bones), "heads": heads(arm, {HAND_BONES!r}, {FRAMES!r}),
                 "take": arm.animation_data.action.name}})
    """), tmp_path, runner=runner)
    assert out.exists()
    if ext == "glb":
        from test_bake import validate

        report = validate(out)
        assert report["errors"] == 0, report["messages"]
        data = out.read_bytes()
        document = json.loads(data[20:20 + int.from_bytes(data[12:16], "little")])
        assert [a["name"] for a in document["animations"]] == [baked["take"]]
    # The exported clip starts at time 0 (the bake's start frame, 1, is moved
    # to 0 for the export). The FBX importer puts time 0 at frame 1 (its
    # default animation offset), the glTF importer at frame 0. Debian's 3.4
    # glTF importer still uses numpy.bool, gone from Debian's numpy 1.24.
    time_zero = 1 if ext == "fbx" else 0
    importer = ("bpy.ops.import_scene.fbx(filepath=path)" if ext == "fbx" else
                "import numpy\nif not hasattr(numpy, 'bool'): numpy.bool = bool\nbpy.ops.import_scene.gltf(filepath=path)")
    back = run_in_blender(textwrap.dedent(f"""
        path = {str(out)!r}
        IMPORTER
        arms = [o for o in bpy.data.objects if o.type == "ARMATURE"]
        assert len(arms) == 1, [o.name for o in bpy.data.objects]
        scene = bpy.context.scene
        action = arms[0].animation_data.action if arms[0].animation_data else None
        from a2b_blender.anim.keys import action_fcurves
        first_key = min(fc.keyframe_points[0].co[0] for fc in action_fcurves(action)) if action else None
    """).replace("IMPORTER", importer) + heads("arms[0]") + textwrap.dedent(f"""
        result({{"bones": len(arm.data.bones), "heads": heads(arm, {HAND_BONES!r}, [f - 1 + {time_zero} for f in {FRAMES!r}]), "first_key": first_key,
                 "clip": action.name if action else None}})
    """), tmp_path, runner=runner)
    assert back["bones"] == baked["bones"]
    assert back["clip"] and baked["take"] in back["clip"], (back["clip"], baked["take"])
    worst, where = 0.0, None
    for frame in FRAMES:
        for name, head in baked["heads"][str(frame)].items():
            other = back["heads"][str(frame - 1 + time_zero)][name]
            d = max(abs(a - b) for a, b in zip(head, other))
            if d > worst:
                worst, where = d, (frame, name)
    assert worst <= 1e-3, f"joints differ by up to {worst:.2e} m at {where} after the {fmt} round trip"
    assert back["first_key"] == time_zero, "the exported clip must start at time 0"


@pytest.mark.parametrize("fmt, ext", [("FBX_UNITY", "fbx"), ("GLB", "glb"), ("GLTF", "gltf")])
def test_an_export_failing_midway_keeps_the_previous_file(fmt, ext, tmp_path, tiny_model):
    """The exporter dies after writing part of its file (a full disk): the
    operator reports the error and cancels, the file already under the final
    name is untouched, no temporary is left, and the clip is back at its start
    frame (the export moves it to frame 0 while it writes)."""
    out = tmp_path / f"clip.{ext}"
    out.write_bytes(b"the previous export")
    if ext == "gltf":
        (tmp_path / "clip.bin").write_bytes(b"the previous buffer")
    got = run_in_blender(baked_and_ready_to_export("piano", tiny_model, fmt, out) + textwrap.dedent(f"""
        import os
        from a2b_blender.scene import export

        def dies_midway(fmt, filepath):
            with open(filepath, "wb") as f:
                f.write(b"half a file")
            if filepath.endswith(".gltf"):
                with open(filepath[:-5] + ".bin", "wb") as f:
                    f.write(b"half a buffer")
            raise OSError(28, "No space left on device")

        export._write = dies_midway
        try:
            status = bpy.ops.a2b.export_clip()
        except RuntimeError as error:  # bpy.ops raises on an operator's error report
            status = {{"CANCELLED"}}
            message = str(error)
        from a2b_blender.anim.keys import action_fcurves
        action = settings.target.animation_data.action
        first_key = min(fc.keyframe_points[0].co[0] for fc in action_fcurves(action))
        result({{"status": sorted(status), "message": message, "first_key": first_key,
                 "frame_start": scene.frame_start, "files": sorted(os.listdir({str(tmp_path)!r}))}})
    """), tmp_path)
    assert got["status"] == ["CANCELLED"]
    assert "No space left on device" in got["message"] and "Traceback" not in got["message"], got["message"]
    assert out.read_bytes() == b"the previous export"
    if ext == "gltf":
        assert (tmp_path / "clip.bin").read_bytes() == b"the previous buffer"
    assert not [name for name in got["files"] if "a2b-tmp" in name], got["files"]
    assert got["first_key"] == 1 and got["frame_start"] == 1


def test_an_export_onto_a_folder_is_refused_before_anything_is_written(tmp_path, tiny_model):
    out = tmp_path / "clip.gltf"
    out.mkdir()
    (tmp_path / "clip.bin").write_bytes(b"the previous buffer")
    got = run_in_blender(baked_and_ready_to_export("piano", tiny_model, "GLTF", out) + textwrap.dedent(f"""
        import os
        try:
            bpy.ops.a2b.export_clip()
            message = None
        except RuntimeError as error:
            message = str(error)
        result({{"message": message, "files": sorted(os.listdir({str(tmp_path)!r}))}})
    """), tmp_path)
    assert got["message"] and "is a folder; choose a file name" in got["message"], got["message"]
    assert "Traceback" not in got["message"]
    assert (tmp_path / "clip.bin").read_bytes() == b"the previous buffer"
    assert not [name for name in got["files"] if "a2b-tmp" in name], got["files"]

