"""What keying a user's rig does, measured in Blender before the bake: a rig
made for animators (Rigify) moves its deform bones by constraints from
controls, so a key on a deform bone moves nothing, and a control can sit
under helper bones whose constraints decide what turns it.

probe() turns each bone the bake would key, one at a time, by a test turn
and evaluates the rig, to learn:
- which bones do not turn when keyed (a constraint overrides their pose):
  the bake refuses them by name;
- which keyed bone each keyed bone turns with (its parent for the retarget,
  through any helper bones and constraints in between), and each bone's
  rest frame as evaluated (the frame its key turns in);
- for a control, whether the deform bone it is meant to move (Rigify's
  "DEF-" bone of the same name) turns with it, and that bone's axis, which
  the retarget points where the a2b bone points.
Rigify's IK/FK switches are set to FK first (switch_to_fk), so that the FK
controls move the arms and legs. The rig's pose is put back afterwards."""
import math

from mathutils import Quaternion

from ..core import retarget

# The test turn: 25° about an axis off every bone's own axes.
TEST_TURN = Quaternion((0.36, 0.48, 0.8), math.radians(25.0))
# A bone "turns with" another when its orientation follows within this (the
# test turn is 25°: a constraint that takes half of it is 12° off).
FOLLOW_DEGREES = 0.5
# Rigify's switches (custom properties of its property bones), set for the
# bake so that each control turns what it carries fully: every limb's IK/FK
# switch to FK (1), the neck and head following the chest and neck (1; the
# default 0.5 of "neck_follow" turns the neck by half of what the chest does,
# which no key on the neck can undo).
SWITCHES = {"IK_FK": 1.0, "neck_follow": 1.0, "head_follow": 1.0}
DEFORM_PREFIX = "DEF-"


def _angle(a, b):
    """Degrees between two orientations (3 × 3 rotation parts, scale removed)."""
    qa, qb = a.to_quaternion(), b.to_quaternion()
    return math.degrees(qa.rotation_difference(qb).angle)


def _axis_angle(a, b):
    """Degrees between two directions."""
    return math.degrees(a.angle(b, 0.0))


def _orientations(armature, names, depsgraph):
    evaluated = armature.evaluated_get(depsgraph)
    return {n: evaluated.pose.bones[n].matrix.to_3x3().normalized() for n in names}


def switches(armature):
    """{(pose bone, property): value} of the rig's SWITCHES."""
    return {(pb.name, key): float(pb[key]) for pb in armature.pose.bones for key in SWITCHES if key in pb.keys()}


def switch_to_fk(armature):
    """Sets the rig's SWITCHES; returns {(pose bone, property): previous value} to put back."""
    previous = switches(armature)
    for bone, key in previous:
        armature.pose.bones[bone][key] = SWITCHES[key]
    armature.update_tag()  # the switches drive constraint influences: re-evaluate them
    return previous


def restore_switches(armature, previous):
    for (bone, key), value in previous.items():
        armature.pose.bones[bone][key] = value
    armature.update_tag()


def follower_of(armature, a2b_bone, target):
    """The bone an animator sees move when `target` is keyed: the deform bone
    named after the a2b bone when the rig has one and `target` is a control
    (Rigify: upper_arm_fk.L moves DEF-upper_arm.L), else `target` itself."""
    deform = DEFORM_PREFIX + a2b_bone
    return deform if deform != target and deform in armature.pose.bones else target


class Probe:
    """What probe() measured: `overridden` (bones a key does not turn),
    `loose` ({bone: bone it half-follows}), `unfollowed` ({control: deform
    bone that does not turn with it}), and the retarget's view of the keyed
    bones (rig())."""

    def __init__(self):
        self.overridden, self.loose, self.unfollowed = [], {}, {}
        self.parent, self.rest, self.head, self.tail, self.axis = {}, {}, {}, {}, {}
        self.order = []

    def rig(self):
        """retarget.Rig of the keyed bones, parents first."""
        return retarget.Rig([{"name": n, "parent": self.parent[n], "rest": self.rest[n], "head": self.head[n],
                              "tail": self.tail[n], "axis": self.axis[n]} for n in self.order])


def _saved_pose(armature, names):
    saved = {}
    for n in names:
        pb = armature.pose.bones[n]
        saved[n] = (pb.rotation_mode, tuple(pb.rotation_quaternion), tuple(pb.rotation_euler),
                    tuple(pb.rotation_axis_angle))
    return saved


def _restore_pose(armature, saved):
    for n, (mode, quaternion, euler, axis_angle) in saved.items():
        pb = armature.pose.bones[n]
        pb.rotation_mode = mode
        pb.rotation_quaternion, pb.rotation_euler, pb.rotation_axis_angle = quaternion, euler, axis_angle


def probe(context, armature, followers):
    """Measures the rig for keying the bones of `followers` ({keyed bone: the
    bone it must move}); the pose is as it was afterwards."""
    keyed = list(followers)
    watched = sorted(set(keyed) | set(followers.values()))
    saved = _saved_pose(armature, keyed)
    result = Probe()
    try:
        for n in keyed:
            pb = armature.pose.bones[n]
            pb.rotation_mode = "QUATERNION"
            pb.rotation_quaternion = (1.0, 0.0, 0.0, 0.0)
        context.view_layer.update()
        graph = context.evaluated_depsgraph_get()
        rest = _orientations(armature, watched, graph)
        evaluated = armature.evaluated_get(graph)
        for n in keyed:
            m = evaluated.pose.bones[n].matrix
            result.head[n] = tuple(m.translation)
            result.tail[n] = tuple(m.translation + m.to_3x3().normalized().col[1] * evaluated.pose.bones[n].length)
        followed_by = {n: set() for n in keyed}  # n → the keyed bones that turn with n
        for n in keyed:
            armature.pose.bones[n].rotation_quaternion = TEST_TURN
            context.view_layer.update()
            turned = _orientations(armature, watched, context.evaluated_depsgraph_get())
            armature.pose.bones[n].rotation_quaternion = (1.0, 0.0, 0.0, 0.0)
            if _angle(turned[n], rest[n] @ TEST_TURN.to_matrix()) > FOLLOW_DEGREES:
                result.overridden.append(n)
                continue
            world_turn = turned[n] @ rest[n].inverted()
            for other in keyed:
                if other == n or _angle(turned[other], rest[other]) < FOLLOW_DEGREES:
                    continue
                if _angle(turned[other], world_turn @ rest[other]) < FOLLOW_DEGREES:
                    followed_by[n].add(other)
                else:
                    result.loose.setdefault(other, n)
            # The deform bone must point where the control turns it; its twist
            # may lag (Rigify spreads an upper arm's twist over its segments).
            follower = followers[n]
            if follower != n and _axis_angle(turned[follower].col[1], world_turn @ rest[follower].col[1]) > FOLLOW_DEGREES:
                result.unfollowed[n] = follower
        context.view_layer.update()
        for n in keyed:
            # The parent: of the keyed bones n turns with, the nearest (the one fewest bones turn with).
            carriers = [p for p in keyed if n in followed_by[p]]
            result.parent[n] = min(carriers, key=lambda p: len(followed_by[p])) if carriers else None
            result.rest[n] = tuple(rest[n].to_quaternion())
            result.axis[n] = tuple(rest[followers[n]].col[1])
        result.order = _parents_first(keyed, result.parent)
    finally:
        _restore_pose(armature, saved)
        context.view_layer.update()
    return result


def _parents_first(names, parent):
    """`names` with every parent before its children (a cycle, which
    constraints can make, is cut)."""
    order, placed = [], set()
    for n in names:
        chain = []
        while n is not None and n not in placed and n not in chain:
            chain.append(n)
            n = parent[n]
        if n in chain:  # the chain's last bone has its first (n) as parent: cut there
            parent[chain[-1]] = None
        for bone in reversed(chain):
            placed.add(bone)
            order.append(bone)
    return order


def shown(names, limit=6):
    names = list(names)
    return ", ".join(names[:limit]) + (f" and {len(names) - limit} more" if len(names) > limit else "")


__all__ = ["Probe", "switches", "follower_of", "probe", "restore_switches", "shown", "switch_to_fk"]
