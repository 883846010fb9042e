"""One recording, two doors, one answer: `a2b bake` (the CLI's GLB) and the
add-on's bake in Blender give the same number of frames and the same poses
(within float rounding), because both run native/pipeline with one frame grid
(DESIGN.md, "Time") and one camera-alignment policy. Compared per frame and
bone: the pose rotation Blender keyed (rotation_quaternion, the bone's turn
from its rest in its rest frame) against the GLB node's rotation with the
rig's rest taken off (to float rounding: both are float32 of one double), and
each joint's position in world space, Blender axes (to 2·10⁻⁵ m: Blender
builds its rest frames from head, tail and roll in float32). At 29.97 fps, so that the NTSC grid is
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
ROTATION_TOLERANCE = 1e-6  # two float32 roundings of one quaternion
JOINT_TOLERANCE = 2e-5     # metres, through Blender's float32 rest frames


@pytest.fixture(scope="module")
def tiny_model(tmp_path_factory, a2b_module):
    from model_tools import write_random_model

    return str(write_random_model(tmp_path_factory.mktemp("cli_blender") / "tiny.safetensors", a2b_module, seed=5))


def quat_multiply(a, b):
    """Hamilton product of (w, x, y, z) quaternions."""
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return np.array([aw * bw - ax * bx - ay * by - az * bz, aw * bx + ax * bw + ay * bz - az * by,
                     aw * by - ax * bz + ay * bw + az * bx, aw * bz + ax * by - ay * bx + az * bw])


def conjugate(q):
    return np.array([q[0], -q[1], -q[2], -q[3]])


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


def glb_poses(path, rig):
    """Per frame {bone: (head in Blender's world axes, pose rotation w, x, y, z)}, and the frame count.
    A node's rotation is local_rest · pose (native/export/gltf.cpp), with the
    Blender → glTF basis turn in front for a root."""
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
        q = rotations[i][frame] if i in rotations else n.get("rotation", [0, 0, 0, 1])
        R, t = quat_matrix(*q), np.array(n.get("translation", [0, 0, 0]), float)
        if i in parent:
            PR, Pt = world(parent[i], frame)
            return PR @ R, PR @ t + Pt
        return R, t
    bones = [i for i, n in enumerate(nodes) if i in rotations and "mesh" not in n]
    rest = {b["name"]: np.array(b["rest"]) for b in rig["bones"]}  # armature space, w, x, y, z
    parent_of = {b["name"]: b["parent"] for b in rig["bones"]}
    basis = np.array([np.cos(-np.pi / 4), np.sin(-np.pi / 4), 0, 0])  # −90° about X

    def pose_rotation(name, node_xyzw):
        q = np.array([node_xyzw[3], *node_xyzw[:3]], float)
        p = parent_of[name]
        local_rest = rest[name] if p is None else quat_multiply(conjugate(rest[p]), rest[name])
        if p is None:
            q = quat_multiply(conjugate(basis), q)
        return quat_multiply(conjugate(local_rest), q)
    out = []
    for frame in range(frames):
        pose = {}
        for i in bones:
            _, t = world(i, frame)
            name = nodes[i]["name"]
            pose[name] = (C.T @ t, pose_rotation(name, rotations[i][frame]))
        out.append(pose)
    return out, frames


def test_cli_glb_and_blender_bake_agree(tiny_model, a2b_module, tmp_path):
    glb = tmp_path / "phrase.glb"
    r = subprocess.run([CLI, "bake", str(EXAMPLE), "--instrument", "piano", "--model", tiny_model,
                        "--fps", "29.97", "-o", str(glb)], capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 0, r.stderr
    cli_poses, cli_frames = glb_poses(glb, a2b_module.load_rig(str(ROOT / "rigs" / "pianist.json")))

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
                pose[pb.name] = [list(world.translation), list(pb.rotation_quaternion)]
            poses.append(pose)
        result({{"keys": sorted(keys), "frames": len(frames), "poses": poses}})
    """), tmp_path)
    assert baked["keys"] == [cli_frames], f"Blender keyed {baked['keys']} frames, the CLI's GLB has {cli_frames}"
    assert baked["frames"] == cli_frames
    worst_joint = worst_rotation = 0.0
    where = {}
    for frame, (mine, theirs) in enumerate(zip(cli_poses, baked["poses"])):
        for bone, (head, q) in mine.items():
            other_head, other_q = (np.array(v) for v in theirs[bone])
            dj = np.abs(head - other_head).max()
            dq = min(np.abs(q - other_q).max(), np.abs(q + other_q).max())  # q and −q are one rotation
            if dj > worst_joint:
                worst_joint, where["joint"] = dj, (frame, bone)
            if dq > worst_rotation:
                worst_rotation, where["rotation"] = dq, (frame, bone)
    print(f"{cli_frames} frames, {len(cli_poses[0])} animated bones: pose rotations within {worst_rotation:.1e}, "
          f"joints within {worst_joint:.1e} m")
    assert worst_rotation <= ROTATION_TOLERANCE, (worst_rotation, where)
    assert worst_joint <= JOINT_TOLERANCE, (worst_joint, where)
