"""The props' keys. Each animated prop of a2b's performer (the violin and the
bow: children of the armature, marked ANIMATED by scene/performer.py) gets
an Action of its own per take, keyed with the core's solve: bake_poses'
prop_locations and prop_rotations, which are in the armature's frame — the
prop's parent frame, so a moved, turned or scaled armature carries them and
the props sit where the CLI's GLB puts them. The keys go the bones' way:
the same key reduction (locations to Reduction.tolerance_distance), an NLA
track per take with Take Strips, and on a failed bake everything is put back
as it was. A user's own rig (a bone map) has no a2b props: nothing is keyed."""
from ..anim import curves
from ..anim.keys import ActionWriter, check_finite
from . import takes
from .assigned import AssignedAction

ANIMATED = "a2b_prop_animated"  # custom property of a prop object the bake keys


def animated_props(armature, names):
    """{index in `names` (the core's props): prop object} for the armature's
    animated prop children."""
    index = {name: i for i, name in enumerate(names)}
    return {index[obj["a2b_prop"]]: obj for obj in armature.children
            if obj.get(ANIMATED) and obj.get("a2b_prop") in index}


def object_path(_, name):
    """The data path of an object's own transform channel."""
    return name


class _Before:
    """A prop object's Action and transform as they were before the bake."""

    def __init__(self, obj):
        self.assigned = AssignedAction(obj)
        self.rotation_mode = obj.rotation_mode
        self.basis = obj.matrix_basis.copy()

    def restore(self, obj):
        self.assigned.restore(obj)
        obj.rotation_mode = self.rotation_mode
        obj.matrix_basis = self.basis


class PropKeys:
    """The props' part of a bake: write() makes the Actions (nothing in the
    scene changes), assign() makes them the props' own (and their NLA takes),
    restore() undoes both."""

    def __init__(self, request, result):
        self.props = {} if request.bone_map is not None else animated_props(request.armature, result["props"])
        for obj in request.scene.objects:  # a performer added by an a2b before the props were keyed
            if "a2b_prop" in obj and "a2b carried" in obj.constraints:
                request.warnings.append(f"'{obj.name}' is held by an earlier a2b's constraints and is not keyed: "
                                        "add the performer again for the solved violin and bow")
        self.result = result
        self.writers, self.before, self.tracks, self.muted = {}, {}, [], []
        self.written = curves.Written()

    def write(self, request):
        """Writes each prop's Action, named "<take> <prop>"; returns what was written (all props together)."""
        for index, obj in self.props.items():
            location = self.result["prop_locations"][:, index, :]
            rotation = self.result["prop_rotations"][:, index, :]
            check_finite(f"the {obj['a2b_prop']}'s solve", location)
            check_finite(f"the {obj['a2b_prop']}'s solve", rotation)
            writer = self.writers[obj] = ActionWriter(obj, f"{request.clip} {obj['a2b_prop']}")
            w = curves.write_channels(writer, {obj.name: {"location": location, "rotation_quaternion": rotation}},
                                      request.frames, request.a2b, request.reduction, path_of=object_path)
            self._add(w)
        return self.written

    def _add(self, w):
        total = self.written
        total.keys_before += w.keys_before
        total.keys_after += w.keys_after
        total.curves += w.curves
        total.bones += w.bones
        total.degrees, total.distance = max(total.degrees, w.degrees), max(total.distance, w.distance)
        total.constants.update(w.constants)

    def assign(self, request, span):
        """Makes each new Action its prop's own (and, with Take Strips, an NLA take of it)."""
        for obj, writer in self.writers.items():
            self.before[obj] = _Before(obj)
            obj.rotation_mode = "QUATERNION"
            writer.assign()
            if request.take_strips:
                track, muted = takes.push_take(obj, writer.action, request.start, span)
                self.tracks.append((obj, track))
                self.muted += muted
        for (name, channel), components in self.written.constants.items():
            values = getattr(request.scene.objects[name], channel)
            for c, value in components.items():
                values[c] = value

    def restore(self):
        """Puts the props back as they were and removes the new Actions."""
        for track in self.muted:
            track.mute = False
        for obj, track in self.tracks:
            obj.animation_data.nla_tracks.remove(track)
        for obj, before in self.before.items():
            before.restore(obj)
        for writer in self.writers.values():
            if writer.action is not None:
                writer.discard()


def prop_actions(armature):
    """The active Actions of the armature's animated props (for the export)."""
    return [obj.animation_data.action for obj in armature.children
            if obj.get(ANIMATED) and obj.animation_data is not None and obj.animation_data.action is not None]
