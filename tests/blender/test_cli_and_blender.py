"""One recording, two doors, one answer: `a2b bake` (the CLI's GLB) and the
add-on's bake in Blender give the same number of frames and the same poses
(within float rounding), because both run native/pipeline with one frame grid
(DESIGN.md, "Time") and one camera-alignment policy. Compared per frame and
bone in world space, Blender axes: each joint's position and each bone's turn
from its rest (world rotation · rest world rotation⁻¹, which does not depend
on how a bone's local axes are chosen). At 29.97 fps, so that the NTSC grid is
the one held; Debian's Blender 3.4."""
import json
import struct
import subprocess
import sys
import textwrap

import numpy as np
import pytest

from a2b_paths import CLI, ROOT
from blender_run import run_in_blender

sys.path.insert(0, str(ROOT / "tests" / "python"))

EXAMPLE = ROOT / "examples" / "piano_phrase.flac"
# Blender (x, y, z) → glTF (x, z, −y) (native/export/conversion.h): v_gltf = C · v_blender.
C = np.array([[1.0, 0, 0], [0, 0, 1], [0, -1, 0]])
# float32 keys on both sides and a chain of up to ~12 bones.
TOLERANCE = 2e-5


@pytest.fixture(scope="module")
def tiny_model(tmp_path_factory, a2b_module):
    from model_tools import write_random_model

    return str(write_random_model(tmp_path_factory.mktemp("cli_blender") / "tiny.safetensors", a2b_module, seed=5))


def quat_matrix(x, y, z, w):
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def read_glb(path):
    """(gltf JSON, accessor → numpy array) of a GLB."""
    data = path.read_bytes()
    json_length = struct.unpack_from("<I", data, 12)[0]
    gltf = json.loads(data[20:20 + json_length])
    binary = data[20 + json_length + 8:]
    sizes = {"SCALAR": 1, "VEC3": 3, "VEC4": 4, "MAT4": 16}

    def accessor(i):
        a = gltf["accessors"][i]
        view = gltf["bufferViews"][a["bufferView"]]
        start = view.get("byteOffset", 0) + a.get("byteOffset", 0)
        n = a["count"] * sizes[a["type"]]
        return np.frombuffer(binary, np.float32, n, start).reshape(a["count"], sizes[a["type"]])
    return gltf, accessor


def glb_world_poses(path):
    """Per frame {bone: (head, turn from rest)} in Blender's world axes, and the frame count."""
    gltf, accessor = read_glb(path)
    nodes = gltf["nodes"]
    parent = {c: i for i, n in enumerate(nodes) for c in n.get("children", [])}
    animation = gltf["animations"][0]
    rotations = {}
    for ch in animation["channels"]:
        if ch["target"]["path"] == "rotation":
            sampler = animation["samplers"][ch["sampler"]]
            rotations[ch["target"]["node"]] = accessor(sampler["output"])
    frames = len(accessor(animation["samplers"][0]["input"]))

    def world(i, frame):
        n = nodes[i]
        q = rotations[i][frame] if frame is not None and i in rotations else n.get("rotation", [0, 0, 0, 1])
        R, t = quat_matrix(*q), np.array(n.get("translation", [0, 0, 0]), float)
        if i in parent:
            PR, Pt = world(parent[i], frame)
            return PR @ R, PR @ t + Pt
        return R, t
    bones = [i for i, n in enumerate(nodes) if i in rotations and "mesh" not in n]
    out = []
    for frame in range(frames):
        pose = {}
        for i in bones:
            R, t = world(i, frame)
            R0, _ = world(i, None)
            pose[nodes[i]["name"]] = (C.T @ t, C.T @ (R @ R0.T) @ C)
        out.append(pose)
    return out, frames


def test_cli_glb_and_blender_bake_agree(tiny_model, tmp_path):
    glb = tmp_path / "phrase.glb"
    r = subprocess.run([CLI, "bake", str(EXAMPLE), "--instrument", "piano", "--model", tiny_model,
                        "--fps", "29.97", "-o", str(glb)], capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 0, r.stderr
    cli_poses, cli_frames = glb_world_poses(glb)

    baked = run_in_blender(textwrap.dedent(f"""
        import a2b_blender
        a2b_blender.register()
        from a2b_blender.anim.keys import action_fcurves
        scene = bpy.context.scene
        scene.render.fps, scene.render.fps_base = 30, 1.001
        settings = scene.a2b
        settings.instrument = "piano"
        settings.model_path = {tiny_model!r}
        settings.audio_path = {str(EXAMPLE)!r}
        settings.start_frame = 1
        bpy.ops.a2b.add_performer()
        assert bpy.ops.a2b.bake_performance() == {{"FINISHED"}}
        arm = settings.target
        keys = {{len(fc.keyframe_points) for fc in action_fcurves(arm.animation_data.action)}}
        frames = list(range(scene.frame_start, scene.frame_end + 1))
        poses = []
        for f in frames:
            scene.frame_set(f)
            ev = arm.evaluated_get(bpy.context.evaluated_depsgraph_get())
            pose = {{}}
            for pb in ev.pose.bones:
                world = ev.matrix_world @ pb.matrix
                rest = ev.matrix_world @ pb.bone.matrix_local
                turn = world.to_3x3() @ rest.to_3x3().inverted()
                pose[pb.name] = [list(world.translation), [list(row) for row in turn]]
            poses.append(pose)
        result({{"keys": sorted(keys), "frames": len(frames), "poses": poses}})
    """), tmp_path)
    assert baked["keys"] == [cli_frames], f"Blender keyed {baked['keys']} frames, the CLI's GLB has {cli_frames}"
    assert baked["frames"] == cli_frames
    worst_head = worst_turn = 0.0
    where = None
    for frame, (mine, theirs) in enumerate(zip(cli_poses, baked["poses"])):
        for bone, (head, turn) in mine.items():
            other_head, other_turn = (np.array(v) for v in theirs[bone])
            dh, dt = np.abs(head - other_head).max(), np.abs(turn - other_turn).max()
            if max(dh, dt) > max(worst_head, worst_turn):
                where = (frame, bone)
            worst_head, worst_turn = max(worst_head, dh), max(worst_turn, dt)
    print(f"{cli_frames} frames, {len(cli_poses[0])} bones: joints within {worst_head:.1e} m, "
          f"turns within {worst_turn:.1e}")
    assert worst_head <= TOLERANCE and worst_turn <= TOLERANCE, (worst_head, worst_turn, where)
