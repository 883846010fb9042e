"""Baking onto a Mixamo character through the bone map, in real Blender (3.4,
bpy 4.5, bpy 5.0). No Mixamo character can be downloaded here, so
mixamo_like.py builds one as a Mixamo FBX arrives: `mixamorig:` and
`mixamorig1:` names, a T-pose in a Y-up armature space under an object turned
90° about X and scaled 0.01, bone rolls unlike a2b's, other proportions.

The same recording is baked onto the a2b performer and onto the characters;
at five frames every mapped bone of a character must point (head → tail,
depsgraph-evaluated, world space) where the performer's bone points — turned
with the character when the character is turned about Z.

Tolerance 0.05°: the retarget makes the directions equal by construction
(core/retarget.py, checked to 1e-7° in tests/python/test_retarget.py); what
is left is float32 — the keys, and Blender's float matrices along chains of
up to eight bones (~1e-5 rad) — so 0.05° leaves room for rounding and nothing
else: a roll, rest-pose or parent-chain mistake costs degrees."""
import pathlib
import textwrap

from test_bake_addon import FPS, SETUP, inputs  # noqa: F401  (the fixture is used by name)

HERE = pathlib.Path(__file__).parent
FRAMES = (1, 97, 193, 301, 479)
TOLERANCE_DEGREES = 0.05

GROUPS = {
    "spine": ("spine", "spine.001", "spine.002", "spine.003", "spine.004"),
    "head": ("spine.006",),
    "arms": ("shoulder", "upper_arm", "forearm"),
    "hands": ("hand",),
    "fingers": ("thumb", "f_index", "f_middle", "f_ring", "f_pinky"),
    "legs": ("thigh", "shin", "foot"),
}

MEASURE = """
import sys, math
sys.path.insert(0, {here!r})
import mixamo_like
from mathutils import Matrix, Vector
from a2b_blender.core import native, paths
mixamo = native.load().load_bone_map(paths.bone_map_file("mixamo"))
GROUPS = {groups!r}

def group_of(bone):
    if bone in GROUPS["spine"] or bone in GROUPS["head"]:
        return "spine" if bone in GROUPS["spine"] else "head"
    stem = bone.split(".")[0]
    return next(g for g, stems in GROUPS.items() if stem in stems)

def direction(obj, bone, graph):
    ev = obj.evaluated_get(graph)
    pb = ev.pose.bones[bone]
    return (ev.matrix_world @ pb.tail - ev.matrix_world @ pb.head).normalized()

def degrees(a, b):
    # In double precision: Vector.angle works in float and reads anything below ~0.02° as 0.
    a, b = [float(c) for c in a], [float(c) for c in b]
    cross = (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])
    return math.degrees(math.atan2(math.sqrt(sum(c * c for c in cross)), sum(x * y for x, y in zip(a, b))))

def bake_onto(armature, bone_map):
    settings.target = armature
    settings.bone_map = bone_map
    return call(bpy.ops.a2b.bake_performance)
"""


def test_mixamo_bones_point_where_the_a2b_bones_point(blender, inputs):  # noqa: F811
    info = blender(SETUP.format(fps=FPS, **inputs) + MEASURE.format(here=str(HERE), groups=GROUPS)
                   + textwrap.dedent("""
        from a2b_blender.anim.keys import action_fcurves
        out = {}
        for instrument in ("piano", "violin"):
            settings.instrument = instrument
            settings.bone_map = "a2b"
            bpy.ops.a2b.add_performer()
            performer = settings.target
            outcomes = [bake_onto(performer, "a2b")]
            characters = [(mixamo_like.build(bpy.context, f"{instrument} dancer", "mixamorig:",
                                             location=(2.0, 0.0, 0.0)), 0.0),
                          (mixamo_like.build(bpy.context, f"{instrument} dancer 1", "mixamorig1:", turn_degrees=30,
                                             location=(-2.0, 1.0, 0.0)), 30.0)]
            for character, _ in characters:
                outcomes.append(bake_onto(character, "mixamo"))
            errors, hips, motion, first = {}, [], {}, {}
            for frame in FRAMES:
                scene.frame_set(frame)
                graph = bpy.context.evaluated_depsgraph_get()
                for character, turn in characters:
                    prefix = character.pose.bones[0].name.split(":")[0] + ":"
                    spin = Matrix.Rotation(math.radians(turn), 3, "Z")
                    for a2b_bone, target in mixamo.bones.items():
                        if target is None:
                            continue
                        source = direction(performer, a2b_bone, graph)
                        want = spin @ source
                        have = direction(character, prefix + target, graph)
                        group = group_of(a2b_bone)
                        errors[group] = max(errors.get(group, 0.0), degrees(want, have))
                        # How far the performer's bone moves from its direction at the first frame.
                        first.setdefault(a2b_bone, source)
                        motion[group] = max(motion.get(group, 0.0), degrees(first[a2b_bone], source))
                    # The hips: where the performer's are, scaled by the legs' length, turned with the character.
                    legs = ("thigh.L", "shin.L", "thigh.R", "shin.R")
                    ratio = (sum(character.data.bones[prefix + mixamo.bones[b]].length for b in legs) * 0.01
                             / sum(performer.data.bones[b].length for b in legs))
                    ev = character.evaluated_get(graph)
                    placed = ev.matrix_world @ ev.pose.bones[prefix + "Hips"].head
                    expected = character.location + spin @ (ratio * performer.data.bones["spine"].head_local)
                    hips.append((placed - expected).length)
            action = characters[0][0].animation_data.action
            curves = action_fcurves(action)
            out[instrument] = {
                "outcomes": outcomes, "errors": errors, "motion": motion, "hips": max(hips), "action": action.name,
                "curves": len(curves), "keys": sorted({len(fc.keyframe_points) for fc in curves}),
                "location": sorted({fc.data_path for fc in curves if fc.data_path.endswith(".location")}),
            }
        result(out)
    """.replace("FRAMES", repr(FRAMES))))
    print(f"\n{blender.name}: worst direction error per group, degrees")
    for instrument, r in info.items():
        print(f"  {instrument}: " + ", ".join(f"{g} {e:.2e}" for g, e in sorted(r["errors"].items()))
              + f"; hips {r['hips'] * 1000:.4f} mm; the performer moves up to "
              + ", ".join(f"{g} {m:.1f}°" for g, m in sorted(r["motion"].items())))
    for instrument, r in info.items():
        assert all(o[0] == ["FINISHED"] for o in r["outcomes"]), (instrument, r["outcomes"])
        assert set(r["errors"]) == set(GROUPS), r["errors"]
        worst = max(r["errors"].values())
        assert worst < TOLERANCE_DEGREES, (instrument, r["errors"])
        assert r["hips"] < 1e-4, (instrument, r["hips"])
        # The check means something: the arms, hands and fingers do move between the frames, by
        # far more than the tolerance (the pianist's arms move about 3° over these frames since
        # the IK holds a hand whose fresh solve jumps; 2° is forty times the tolerance).
        assert min(r["motion"][g] for g in ("arms", "hands", "fingers")) > 2, r["motion"]
        # 50 mapped bones (spine.005 has no Mixamo bone) × 4 rotation channels + the hips' location.
        assert r["curves"] == 50 * 4 + 3 and r["keys"] == [480]
        assert r["location"] == ['pose.bones["mixamorig:Hips"].location']
        assert r["action"].startswith("take twenty")


def test_a_mixamo_rig_without_finger_bones_is_refused(blender, inputs):  # noqa: F811
    info = blender(SETUP.format(fps=FPS, **inputs) + MEASURE.format(here=str(HERE), groups=GROUPS)
                   + textwrap.dedent("""
        gone = [f"{side}Hand{finger}1" for side in ("Left", "Right") for finger in ("Index", "Ring")]
        character = mixamo_like.build(bpy.context, "no fingers", "mixamorig:", drop=gone)
        before = fingerprint()
        refused = bake_onto(character, "mixamo")
        same = before == fingerprint()
        settings.bake_fingers = False  # what the message asks for: the rest still bakes
        unticked = bake_onto(character, "mixamo")
        result({"refused": refused, "same": same, "unticked": unticked})
    """))
    status, message = info["refused"]
    assert status == ["CANCELLED"] and info["same"]
    assert "armature 'no fingers' lacks bones the bake needs: LeftHandIndex1, LeftHandIndex2" in message, message
    assert len(message.strip().splitlines()) == 1
    assert info["unticked"][0] == ["FINISHED"], info["unticked"]
