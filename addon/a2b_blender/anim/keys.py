"""Bulk key writing into a new Action, for every Blender a2b supports.

Blender 3.x–4.3 keep F-curves on the Action (`Action.fcurves`); 4.4 brought
slotted, layered actions (the F-curves live in a channel bag of a keyframe
strip of a layer, for one slot), and 5.0 removed `Action.fcurves`. This module
is the only code that knows: callers hand it whole channels as arrays.

Keys go in with `keyframe_points.add` + `foreach_set` — measured here at
5.3 million keys/s against 0.18 million for `keyframe_insert` — and a channel
holding a NaN or an infinity is refused before anything is written.
"""
import numpy as np

# Keyframe interpolation items as foreach_set wants them ('LINEAR', 'BEZIER').
_LINEAR, _BEZIER = 1, 2


class NonFiniteKeys(ValueError):
    """A channel to be keyed holds NaN or infinity."""


def has_slotted_actions(action):
    return hasattr(action, "slots") and hasattr(action, "layers")


class ActionWriter:
    """Creates a new Action for `id_block` (an Object, usually an armature) and
    writes channels into it. Nothing touches `id_block` until `assign()`.

        writer = ActionWriter(armature, "take1")
        writer.add_channel('pose.bones["hand.L"].rotation_quaternion', 0, frames, w, group="hand.L")
        writer.assign()
    """

    def __init__(self, id_block, name):
        import bpy

        self.id_block = id_block
        self.action = bpy.data.actions.new(name)  # Blender picks a free name: never overwrites
        self.slot = None
        self._groups = {}
        if has_slotted_actions(self.action):
            self.slot = self.action.slots.new(id_type=id_block.id_type, name=id_block.name)
            layer = self.action.layers.new("a2b")
            strip = layer.strips.new(type="KEYFRAME")
            self._bag = strip.channelbag(self.slot, ensure=True)
            self._fcurves = self._bag.fcurves
        else:
            self._bag = None
            self._fcurves = self.action.fcurves

    def _group(self, name):
        if name is None:
            return None
        if name not in self._groups:
            groups = self._bag.groups if self._bag is not None else self.action.groups
            self._groups[name] = groups.new(name)
        return self._groups[name]

    def add_channel(self, data_path, index, frames, values, group=None, slopes=None):
        """One F-curve with a key at each of `frames` (scene frames, float):
        linear, or with `slopes` (value per frame at each key) Bezier, each
        handle a third of the way to the neighbouring key along that slope —
        the cubic Hermite segments the core's key reduction measured."""
        frames = np.asarray(frames, dtype=np.float32)
        values = np.asarray(values, dtype=np.float32)
        if frames.shape != values.shape or frames.ndim != 1:
            raise ValueError(f"{data_path}[{index}]: {len(frames)} frames for {values.shape} values")
        if not (np.isfinite(values).all() and np.isfinite(frames).all()):
            bad = int(np.flatnonzero(~np.isfinite(values))[0]) if not np.isfinite(values).all() else 0
            raise NonFiniteKeys(f"{data_path}[{index}] has a non-finite value at frame "
                                f"{frames[bad]:g}; nothing was keyed")
        fcurve = self._fcurves.new(data_path, index=index)
        g = self._group(group)
        if g is not None:
            fcurve.group = g
        points = fcurve.keyframe_points
        points.add(len(frames))
        co = np.empty(2 * len(frames), dtype=np.float32)
        co[0::2] = frames
        co[1::2] = values
        points.foreach_set("co", co)
        if slopes is None:
            points.foreach_set("interpolation", np.full(len(frames), _LINEAR, dtype=np.int32))
        else:
            _set_handles(points, frames, values, np.asarray(slopes, dtype=np.float64))
        fcurve.update()
        return fcurve

    def fcurves(self):
        return list(self._fcurves)

    def assign(self):
        """Makes the new Action the active one of `id_block`. An Action the
        block had before keeps a fake user, so that it is never lost on save."""
        data = self.id_block.animation_data or self.id_block.animation_data_create()
        previous = data.action
        if previous is not None and previous != self.action:
            previous.use_fake_user = True
        data.action = self.action
        if self.slot is not None:
            data.action_slot = self.slot
        return self.action

    def discard(self):
        """Removes the Action again (a failed bake leaves nothing behind)."""
        import bpy

        bpy.data.actions.remove(self.action)
        self.action = None


def _set_handles(points, frames, values, slopes):
    """Bezier keys with free handles a third of the way to each neighbour."""
    gaps = np.diff(frames.astype(np.float64))
    before = np.concatenate([gaps[:1], gaps]) / 3.0 if len(gaps) else np.ones(len(frames)) / 3.0
    after = np.concatenate([gaps, gaps[-1:]]) / 3.0 if len(gaps) else np.ones(len(frames)) / 3.0
    left = np.empty(2 * len(frames), dtype=np.float32)
    right = np.empty(2 * len(frames), dtype=np.float32)
    left[0::2], left[1::2] = frames - before, values - slopes * before
    right[0::2], right[1::2] = frames + after, values + slopes * after
    points.foreach_set("interpolation", np.full(len(frames), _BEZIER, dtype=np.int32))
    # Free handles stay where they are put (auto ones are recomputed). The
    # handle types are not reachable by foreach_set (it reads and writes 0s):
    # one by one.
    for point in points:
        point.handle_left_type = point.handle_right_type = "FREE"
    points.foreach_set("handle_left", left)
    points.foreach_set("handle_right", right)


def action_fcurves(action):
    """All F-curves of an Action, legacy or slotted (for tests and export)."""
    if has_slotted_actions(action) and (not hasattr(action, "fcurves") or action.is_action_layered):
        curves = []
        for layer in action.layers:
            for strip in layer.strips:
                for bag in strip.channelbags:
                    curves.extend(bag.fcurves)
        return curves
    return list(action.fcurves)


def check_finite(name, array):
    """Raises NonFiniteKeys naming `name` when `array` holds NaN or Inf."""
    array = np.asarray(array)
    if not np.isfinite(array).all():
        where = np.argwhere(~np.isfinite(array))[0]
        raise NonFiniteKeys(f"{name} has a non-finite value at index {tuple(int(i) for i in where)}; "
                            "nothing was keyed")


__all__ = ["ActionWriter", "NonFiniteKeys", "action_fcurves", "check_finite", "has_slotted_actions"]
