"""A Mixamo-like character's armature, made inside Blender for the retarget
tests (no Mixamo character can be downloaded here). It is built the way a
Mixamo FBX arrives in Blender: Mixamo's bone names behind a prefix
(`mixamorig:`, `mixamorig1:` …) and its hierarchy with the end bones
(HeadTop_End, LeftHandIndex4, LeftToe_End …), a T-pose in centimetres in a
Y-up armature space (facing +Z) under an object turned 90° about X and scaled
0.01, bone rolls unlike a2b's, and other proportions than a2b's performer
(a taller torso, longer arms, bigger hands, shorter legs).

    import mixamo_like
    arm = mixamo_like.build(bpy.context, "dancer", prefix="mixamorig1:", turn_degrees=30)
"""
import math

import bpy

# Armature space, centimetres: +X the character's left, +Y up, +Z its front.
# name: (parent, head, tail); the right side mirrors the left.
SPINE = {
    "Hips": (None, (0, 100, 0), (0, 110, 0.5)),
    "Spine": ("Hips", (0, 110, 0.5), (0, 123, 1.5)),
    "Spine1": ("Spine", (0, 123, 1.5), (0, 136, 1)),
    "Spine2": ("Spine1", (0, 136, 1), (0, 150, 0)),
    "Neck": ("Spine2", (0, 150, 0), (0, 160, 1.5)),
    "Head": ("Neck", (0, 160, 1.5), (0, 178, 2.5)),
    "HeadTop_End": ("Head", (0, 178, 2.5), (0, 190, 2.5)),
}
LEFT = {
    "LeftShoulder": ("Spine2", (4, 146, -1), (18, 148, -1.5)),
    "LeftArm": ("LeftShoulder", (18, 148, -1.5), (49, 148, -2.5)),
    "LeftForeArm": ("LeftArm", (49, 148, -2.5), (78, 148, -2)),
    "LeftHand": ("LeftForeArm", (78, 148, -2), (88, 148, -1.5)),
    "LeftUpLeg": ("Hips", (9, 96, 0), (9.5, 54, 0.5)),
    "LeftLeg": ("LeftUpLeg", (9.5, 54, 0.5), (10, 9, -1.5)),
    "LeftFoot": ("LeftLeg", (10, 9, -1.5), (10, 2, 11)),
    "LeftToeBase": ("LeftFoot", (10, 2, 11), (10, 0.5, 17)),
    "LeftToe_End": ("LeftToeBase", (10, 0.5, 17), (10, 0.5, 23)),
}
# Fingers: knuckle head and one direction per finger (straight, in the palm's
# plane; the thumb turned forward and down), segment lengths, and four bones
# (the fourth is Mixamo's end bone).
FINGERS = {
    "Thumb": ((81, 147, 3), (0.6, -0.35, 0.72), (4.2, 3.4, 3.0, 2.6)),
    "Index": ((90, 148.6, 2.6), (1, 0.02, 0.08), (4.6, 3.0, 2.4, 2.0)),
    "Middle": ((90.5, 148.8, 0.2), (1, 0.02, 0.0), (5.0, 3.4, 2.6, 2.1)),
    "Ring": ((90, 148.6, -2.2), (1, 0.02, -0.08), (4.6, 3.2, 2.5, 2.0)),
    "Pinky": ((88.6, 148.2, -4.4), (1, 0.0, -0.16), (3.8, 2.5, 2.1, 1.8)),
}


def _left_bones():
    bones = dict(SPINE)
    bones.update(LEFT)
    for finger, (head, direction, lengths) in FINGERS.items():
        norm = math.sqrt(sum(c * c for c in direction))
        step = [c / norm for c in direction]
        parent, at = "LeftHand", head
        for i, length in enumerate(lengths, start=1):
            name = f"LeftHand{finger}{i}"
            tail = tuple(a + length * s for a, s in zip(at, step))
            bones[name] = (parent, at, tail)
            parent, at = name, tail
    return bones


def bone_table():
    """name → (parent, head, tail) for the whole character, both sides."""
    table = {}
    for name, (parent, head, tail) in _left_bones().items():
        table[name] = (parent, head, tail)
        if name.startswith("Left"):
            mirror = lambda p: (-p[0], p[1], p[2])  # noqa: E731
            right_parent = parent.replace("Left", "Right") if parent.startswith("Left") else parent
            table[name.replace("Left", "Right", 1)] = (right_parent, mirror(head), mirror(tail))
    return table


def build(context, name, prefix="mixamorig:", turn_degrees=0.0, location=(0.0, 0.0, 0.0), drop=()):
    """The armature object, linked to the scene; `drop` leaves bones out
    (names without the prefix; their children go with them)."""
    data = bpy.data.armatures.new(name)
    obj = bpy.data.objects.new(name, data)
    context.scene.collection.objects.link(obj)
    obj.rotation_euler = (math.pi / 2, 0.0, math.radians(turn_degrees))  # X first, then Z in world
    obj.scale = (0.01, 0.01, 0.01)
    obj.location = location
    context.view_layer.objects.active = obj
    bpy.ops.object.mode_set(mode="EDIT")
    table = bone_table()
    gone = set(drop)
    edit = {}
    for i, (bone, (parent, head, tail)) in enumerate(table.items()):
        if bone in gone or (parent is not None and parent in gone):
            gone.add(bone)
            continue
        eb = data.edit_bones.new(prefix + bone)
        eb.head, eb.tail = head, tail
        eb.roll = math.fmod(1.7 * i + 0.4, 2 * math.pi) - math.pi  # rolls all over the circle
        edit[bone] = eb
    for bone, eb in edit.items():
        parent = table[bone][0]
        if parent is not None:
            eb.parent = edit[parent]
    bpy.ops.object.mode_set(mode="OBJECT")
    context.view_layer.update()
    return obj
