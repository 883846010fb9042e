"""The violin and the bow in Blender are where the core's solve puts them:
the bake keys each animated prop's location and rotation from
_a2b.bake_poses' prop_locations / prop_rotations (armature space), so that
on a moved, turned and scaled armature every frame's prop transform, taken
into the armature's frame, is the solve's (to 1e-4 m and 0.01°: float32
keys), and the props in the CLI's GLB of the bundled example are the ones
Blender shows. Key reduction keeps them within its tolerance; Take Strips
put them in NLA takes, a re-bake mutes the earlier take; a failed bake
leaves the props as they were (test_bake_transaction.py); the add-on's GLB carries the props' keys.
The model is a seeded random one (tests/python/model_tools.py)."""
import subprocess
import sys
import textwrap

import numpy as np
import pytest

from a2b_paths import CLI, ROOT
from blender_run import RUNNERS, run_in_blender
from test_cli_and_blender import C, quat_matrix, read_glb

sys.path.insert(0, str(ROOT / "tests" / "python"))

EXAMPLE = ROOT / "examples" / "piano_phrase.flac"
METRES = 1e-4
DEGREES = 0.01
PROPS = ("violin", "bow")


@pytest.fixture(scope="module")
def tiny_model(tmp_path_factory, a2b_module):
    from model_tools import metadata, random_tensors, write_safetensors

    path = tmp_path_factory.mktemp("props") / "tiny violin.safetensors"
    write_safetensors(path, random_tensors(7, 16, 5), metadata(a2b_module, instrument="violin"))
    return str(path)


SETUP = """
import math
import numpy as np
from mathutils import Matrix
import a2b_blender
a2b_blender.register()
from a2b_blender.anim.keys import action_fcurves
from a2b_blender.core import native
from a2b_blender.core.paths import rig_file
scene = bpy.context.scene
scene.render.fps = 24
settings = scene.a2b
settings.instrument = "violin"
settings.model_path = {model!r}
settings.audio_path = {audio!r}
settings.start_frame = 1
bpy.ops.a2b.add_performer()
arm = settings.target
props = [bpy.data.objects["violinist " + p] for p in {props!r}]

def armature_space(frames):
    '''Per frame and prop: (location, rotation w x y z) in the armature's frame, as Blender evaluates them.'''
    out = []
    for f in frames:
        scene.frame_set(f)
        graph = bpy.context.evaluated_depsgraph_get()
        inverse = arm.evaluated_get(graph).matrix_world.inverted()
        row = []
        for obj in props:
            m = inverse @ obj.evaluated_get(graph).matrix_world
            row.append([list(m.translation), list(m.to_3x3().normalized().to_quaternion())])
        out.append(row)
    return out

def solve(frames):
    '''The core's prop transforms at the scene frames (frame 1 is the recording's time 0).'''
    times = native.load().frame_seconds(np.array(frames, float) - 1, 24.0).tolist()
    ref = native.load().bake_poses(rig_file("violin"), times, audio=settings.audio_path, model=settings.model_path)
    index = [ref["props"].index(p) for p in {props!r}]
    return ref["prop_locations"][:, index, :].tolist(), ref["prop_rotations"][:, index, :].tolist()
"""


def errors(baked, locations, rotations):
    """The largest location (m) and rotation (degrees) difference over frames and props."""
    baked_loc = np.array([[p[0] for p in row] for row in baked])
    baked_rot = np.array([[p[1] for p in row] for row in baked])
    metres = np.abs(baked_loc - np.array(locations)).max()
    return metres, np.degrees(turn_between(baked_rot, np.array(rotations))).max()


def turn_between(a, b):
    """Radians between (w, x, y, z) orientations: 2·atan2(|v|, |w|) of a⁻¹b
    (arccos of the dot product loses the small angles in float32 rounding)."""
    w = (a * b).sum(axis=-1)
    v = a[..., :1] * b[..., 1:] - b[..., :1] * a[..., 1:] - np.cross(a[..., 1:], b[..., 1:])
    return 2 * np.arctan2(np.linalg.norm(v, axis=-1), np.abs(w))


def test_baked_props_follow_the_solve_on_a_moved_scaled_armature(blender, tiny_model):
    info = blender(SETUP.format(model=tiny_model, audio=str(EXAMPLE), props=PROPS) + textwrap.dedent("""
        arm.location = (1.5, -2.0, 0.3)
        arm.rotation_euler = (0.0, 0.0, math.radians(35.0))
        arm.scale = (1.7, 1.7, 1.7)
        before = [o.matrix_basis.copy() for o in props]
        outcome = sorted(bpy.ops.a2b.bake_performance())
        frames = list(range(scene.frame_start, scene.frame_end + 1))
        locations, rotations = solve(frames)
        baked = armature_space(frames)
        names = [o.animation_data.action.name for o in props]
        constraints = sum(len(o.constraints) for o in props)
        # Key reduction: within its tolerance (0.5°, 0.1 mm), far fewer keys.
        settings.reduce_keys = True
        reduced_outcome = sorted(bpy.ops.a2b.bake_performance())
        reduced = armature_space(frames)
        keys = sum(len(fc.keyframe_points) for o in props for fc in action_fcurves(o.animation_data.action))
        result({"outcome": outcome, "reduced_outcome": reduced_outcome, "frames": len(frames), "baked": baked,
                "reduced": reduced, "locations": locations, "rotations": rotations, "names": names,
                "constraints": constraints, "keys": keys, "readout": settings.last_bake})
    """))
    assert info["outcome"] == ["FINISHED"] and info["reduced_outcome"] == ["FINISHED"]
    assert info["names"] == ["piano_phrase violin", "piano_phrase bow"]
    assert info["constraints"] == 0
    metres, degrees = errors(info["baked"], info["locations"], info["rotations"])
    print(f"{blender.name}: {info['frames']} frames, props within {metres:.1e} m and {degrees:.1e}°")
    assert metres <= METRES and degrees <= DEGREES, (metres, degrees)
    moved = np.ptp(np.array(info["locations"]), axis=0).max()
    assert moved > 0.01, "the solve does not move the props: the comparison would prove nothing"
    metres, degrees = errors(info["reduced"], info["locations"], info["rotations"])
    print(f"  reduced: {info['keys']} keys (from {info['frames'] * 14}), within {metres:.1e} m and {degrees:.2f}°;"
          f" {info['readout']}")
    assert metres <= 1e-4 + 1e-6 and degrees <= 0.5 + DEGREES, (metres, degrees)
    assert info["keys"] < info["frames"] * 14 and "props" in info["readout"]


def test_prop_takes_and_a_rebake(blender, tiny_model):
    """Take Strips: each prop gets an NLA track per take, and a re-bake mutes
    the earlier one (a failed bake and undo: test_bake_transaction.py, whose
    scene state holds the props' animation)."""
    info = blender(SETUP.format(model=tiny_model, audio=str(EXAMPLE), props=PROPS) + textwrap.dedent("""
        settings.take_strips = True
        bpy.ops.a2b.bake_performance()
        bpy.ops.a2b.bake_performance()
        result({"tracks": [[(t.name, t.mute) for t in o.animation_data.nla_tracks] for o in props],
                "actions": [o.animation_data.action.name for o in props]})
    """))
    assert info["actions"] == ["piano_phrase violin.001", "piano_phrase bow.001"]
    assert info["tracks"][0] == [["piano_phrase violin", True], ["piano_phrase violin.001", False]], info["tracks"]
    assert info["tracks"][1] == [["piano_phrase bow", True], ["piano_phrase bow.001", False]], info["tracks"]


def glb_props(path, meshes_in_gltf_axes):
    """{prop node name: (translations [F, 3], rotations w x y z [F, 4])} in Blender's axes. The CLI
    keeps a prop's mesh in Blender's axes and turns the node by the basis change (R_gltf = C·R,
    native/export/conversion.h); Blender's exporter turns the mesh too (R_gltf = C·R·Cᵀ)."""
    gltf, accessor = read_glb(path)
    nodes = gltf["nodes"]
    out = {}
    for animation in gltf["animations"]:
        for ch in animation["channels"]:
            node = nodes[ch["target"]["node"]]
            if "mesh" not in node or ch["target"]["path"] not in ("translation", "rotation"):
                continue
            values = accessor(animation["samplers"][ch["sampler"]]["output"]).astype(float)
            out.setdefault(node["name"], {})[ch["target"]["path"]] = values
    poses = {}
    for name, channels in out.items():
        locations = channels["translation"] @ C  # v_blender = Cᵀ v_gltf, row vectors
        rotations = []
        for x, y, z, w in channels["rotation"]:
            R = C.T @ quat_matrix(x, y, z, w) @ (C if meshes_in_gltf_axes else np.eye(3))
            rotations.append(_quaternion(R))
        poses[name] = (locations, np.array(rotations))
    return poses


def _quaternion(R):
    """(w, x, y, z) of a rotation matrix, from its largest component (the
    others by the off-diagonal sums, which keep small angles exact)."""
    t = np.array([1 + R[0, 0] + R[1, 1] + R[2, 2], 1 + R[0, 0] - R[1, 1] - R[2, 2],
                  1 - R[0, 0] + R[1, 1] - R[2, 2], 1 - R[0, 0] - R[1, 1] + R[2, 2]])
    k = int(np.argmax(t))
    s = 2 * np.sqrt(t[k])
    pairs = {0: (R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]),
             1: (R[2, 1] - R[1, 2], R[0, 1] + R[1, 0], R[0, 2] + R[2, 0]),
             2: (R[0, 2] - R[2, 0], R[0, 1] + R[1, 0], R[1, 2] + R[2, 1]),
             3: (R[1, 0] - R[0, 1], R[0, 2] + R[2, 0], R[1, 2] + R[2, 1])}[k]
    q = np.empty(4)
    q[k] = s / 4
    q[[i for i in range(4) if i != k]] = np.array(pairs) / s
    return q


@pytest.mark.parametrize("runner", RUNNERS)
def test_cli_glb_blender_and_the_addons_glb_agree_on_the_props(runner, tiny_model, tmp_path):
    """The bundled example at 24 fps: the CLI's GLB prop nodes, the props as
    Blender evaluates them, and the add-on's exported GLB, frame by frame."""
    glb = tmp_path / "cli.glb"
    r = subprocess.run([CLI, "bake", str(EXAMPLE), "--instrument", "violin", "--model", tiny_model, "--fps", "24",
                        "-o", str(glb)], capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 0, r.stderr
    cli = glb_props(glb, meshes_in_gltf_axes=False)
    exported = tmp_path / "addon.glb"
    info = run_in_blender(SETUP.format(model=tiny_model, audio=str(EXAMPLE), props=PROPS) + textwrap.dedent(f"""
        bpy.ops.a2b.bake_performance()
        frames = list(range(scene.frame_start, scene.frame_end + 1))
        baked = armature_space(frames)
        settings.export_format = "GLB"
        settings.export_path = {str(exported)!r}
        outcome = sorted(bpy.ops.a2b.export_clip())
        result({{"baked": baked, "outcome": outcome}})
    """), tmp_path, runner=runner)
    assert info["outcome"] == ["FINISHED"]
    addon = glb_props(exported, meshes_in_gltf_axes=True)
    for i, prop in enumerate(PROPS):
        cli_loc, cli_rot = cli[prop]
        assert len(cli_loc) == len(info["baked"]), (len(cli_loc), len(info["baked"]))
        baked = [[row[i]] for row in info["baked"]]
        metres, degrees = errors(baked, cli_loc[:, None, :], cli_rot[:, None, :])
        add_loc, add_rot = addon[f"violinist {prop}"]
        exported_metres, exported_degrees = errors([[[list(l), list(q)]] for l, q in zip(add_loc, add_rot)],
                                                   cli_loc[:, None, :], cli_rot[:, None, :])
        print(f"{runner} {prop}: Blender vs the CLI's GLB within {metres:.1e} m, {degrees:.1e}°; "
              f"the add-on's GLB within {exported_metres:.1e} m, {exported_degrees:.1e}°")
        assert metres <= METRES and degrees <= DEGREES, (prop, metres, degrees)
        assert exported_metres <= METRES and exported_degrees <= DEGREES, (prop, exported_metres, exported_degrees)


@pytest.mark.parametrize("runner", RUNNERS)
def test_the_fbx_export_carries_the_props(runner, tiny_model, tmp_path):
    """FBX for Unity: each prop's Model has translation and rotation curves
    with a key per frame that move as the solve does. (Blender's FBX importer
    does not read back the animation of a mesh under an armature, in 3.4 nor
    5.0, so the file itself is read, with the importer's own parser.)"""
    out = tmp_path / "clip.fbx"
    info = run_in_blender(SETUP.format(model=tiny_model, audio=str(EXAMPLE), props=PROPS) + textwrap.dedent(f"""
        bpy.ops.a2b.bake_performance()
        settings.export_format = "FBX_UNITY"
        settings.export_path = {str(out)!r}
        outcome = sorted(bpy.ops.a2b.export_clip())
        from io_scene_fbx import parse_fbx
        root, _ = parse_fbx.parse({str(out)!r})
        section = lambda name: next(e for e in root.elems if e.id == name)
        objects = {{o.props[0]: o for o in section(b"Objects").elems}}
        label = lambda o: o.props[1].split(b"\\x00")[0].decode()
        links = [(c.props[1], c.props[2]) for c in section(b"Connections").elems]
        curves = {{}}  # prop → {{"T"/"R": [per axis: (keys, spread of values)]}}
        for node, model in links:
            if objects.get(node) is None or objects[node].id != b"AnimationCurveNode" or objects.get(model) is None \
                    or label(objects[model]) not in {["violinist " + p for p in PROPS]!r}:
                continue
            for curve, parent in links:
                if parent == node and objects.get(curve) is not None and objects[curve].id == b"AnimationCurve":
                    values = next(e for e in objects[curve].elems if e.id == b"KeyValueFloat").props[0]
                    curves.setdefault(label(objects[model]), {{}}).setdefault(label(objects[node]), []).append(
                        [len(values), float(max(values) - min(values))])
        result({{"outcome": outcome, "frames": scene.frame_end - scene.frame_start + 1, "curves": curves}})
    """), tmp_path, runner=runner)
    assert info["outcome"] == ["FINISHED"]
    for prop in PROPS:
        channels = info["curves"][f"violinist {prop}"]
        for kind in ("T", "R"):
            assert len(channels[kind]) == 3, channels
            assert {keys for keys, _ in channels[kind]} == {info["frames"]}, (prop, kind, channels[kind])
            assert max(spread for _, spread in channels[kind]) > 0.01, (prop, kind, "does not move")


def test_props_of_an_earlier_a2b_are_warned_about_by_name(blender, tiny_model):
    """A violinist added by an a2b that held the props by constraints: the
    bake keys the bones, and says by name which prop it did not key."""
    info = blender(SETUP.format(model=tiny_model, audio=str(EXAMPLE), props=PROPS) + textwrap.dedent("""
        violin = props[0]
        del violin["a2b_prop_animated"]
        violin.constraints.new("CHILD_OF").name = "a2b carried"
        from a2b_blender.scene import bake
        real, seen = bake.apply, []
        def spy(request, result):
            action = real(request, result)
            seen.extend(request.warnings)
            return action
        bake.apply = spy
        outcome = sorted(bpy.ops.a2b.bake_performance())
        result({"outcome": outcome, "warnings": seen, "violin": violin.animation_data is not None,
                "bow": props[1].animation_data.action.name})
    """))
    assert info["outcome"] == ["FINISHED"]
    assert [w for w in info["warnings"] if "violinist violin" in w and "not keyed" in w], info["warnings"]
    assert not info["violin"] and info["bow"] == "piano_phrase bow"
