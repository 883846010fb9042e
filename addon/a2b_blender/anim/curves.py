"""Channels into F-curves, a key on every frame or thinned by the core's key
reduction (_a2b.reduce_keys: one implementation for the add-on and the CLI's
glTF): each bone's rotation (or location) is reduced as one group to the
tolerance, keyed Bezier or linear, on ones or twos, and a component that
never moves gets no F-curve (its value is set on the bone instead)."""
from dataclasses import dataclass, field

import numpy as np

from ..core.retarget import continuous


@dataclass
class Reduction:
    """The key-reduction options of a bake (Scene.a2b's Curves settings)."""
    tolerance_degrees: float = 0.5
    tolerance_distance: float = 1e-4
    bezier: bool = True
    step: int = 1
    drop_constant: bool = True


@dataclass
class Written:
    """What write_channels made: keys before (one per frame and component) and after, F-curves,
    the largest deviation (degrees for rotations, scene units for locations), the values of the
    components that got no F-curve ({(bone, property): {component: value}})."""
    keys_before: int = 0
    keys_after: int = 0
    curves: int = 0
    bones: int = 0
    degrees: float = 0.0
    distance: float = 0.0
    constants: dict = field(default_factory=dict)


def bone_path(bone, name):
    return f'pose.bones["{bone}"].{name}'


def write_channels(writer, channels, frames, a2b=None, reduction=None, path_of=bone_path):
    """Writes {bone: {property: values [F, n]}} at scene `frames` through the
    ActionWriter; thinned when `reduction` is given (then `a2b` is the core).
    `path_of(bone, property)` is the data path (an object's own transform for a prop)."""
    frames = np.asarray(frames, dtype=np.float32)
    out = Written()
    out.bones = len(channels)
    for bone, properties in channels.items():
        for name, values in properties.items():
            path = path_of(bone, name)
            if name == "rotation_quaternion":  # q and −q are one turn, but keys interpolate between values
                values = continuous(np.asarray(values, dtype=np.float64)).astype(np.float32)
            out.keys_before += values.size
            if reduction is None:
                for c in range(values.shape[1]):
                    writer.add_channel(path, c, frames, values[:, c], group=bone)
                out.keys_after += values.size
                out.curves += values.shape[1]
                continue
            kind = "rotation" if name == "rotation_quaternion" else "location"
            r = a2b.reduce_keys(np.asarray(values, dtype=np.float64), kind, reduction.tolerance_degrees,
                                reduction.tolerance_distance, reduction.bezier, reduction.step,
                                reduction.drop_constant)
            if kind == "rotation":
                out.degrees = max(out.degrees, r["max_deviation"])
            else:
                out.distance = max(out.distance, r["max_deviation"])
            keys = r["keys"]
            for c in range(values.shape[1]):
                if r["constant"][c]:
                    out.constants.setdefault((bone, name), {})[c] = float(values[0, c])
                    continue
                writer.add_channel(path, c, frames[keys], values[keys, c], group=bone,
                                   slopes=r["slopes"][:, c] if reduction.bezier else None)
                out.keys_after += len(keys)
                out.curves += 1
    return out


def set_constants(armature, constants):
    """Puts the values of the components that got no F-curve on the pose bones."""
    for (bone, name), components in constants.items():
        prop = getattr(armature.pose.bones[bone], name)
        for c, value in components.items():
            prop[c] = value
