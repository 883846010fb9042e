"""Rest-pose retarget: a2b poses onto another rig (Mixamo, Rigify …), so that
in every frame each mapped bone of the target points where the a2b bone
points, whatever the target's rest pose (a T-pose), bone rolls, axes and
proportions. No bpy here: scene/bake.py reads the target out of Blender, and
tests/python/test_retarget.py checks the math with plain pytest.

Rotations are unit quaternions (w, x, y, z) in numpy arrays [..., 4]; a
per-frame one is [F, 4], a constant one [4], and they broadcast together.
For a bone b: R_b is its a2b rest orientation (a2b armature space), T_b the
target's (target armature space), Q_b a pose basis (Blender's
rotation_quaternion, in the bone's rest frame), y = (0, 1, 0) the bone axis.

1. Body frame. a2b's armature axes are the performer's (+X left, +Z up,
   facing −Y). The target's up is the world's +Z seen from its armature (a
   character stands on the floor), its left runs from the right upper arm's
   head to the left one's. C turns a2b armature space into the target's.
2. Rest alignment S_b: the turn that poses the target's rest like a2b's.
   Parents first, a bone takes its parent's alignment, then the shortest turn
   that makes it point where the a2b bone points at rest:
   S_b = swing(S_p T_b y → C R_b y) · S_p. A hand is turned fully — its
   direction and its palm's normal (head → index knuckle × head → little-finger
   knuckle) both as a2b's — so that the fingers inherit the right twist.
3. Each frame, the a2b bone's turn from its rest, D_b = W_b R_b⁻¹ (W_b its
   orientation; by FK D_b = D_p · R_b Q_b R_b⁻¹), becomes the target bone's
   turn from its rest: E_b = C D_b C⁻¹ S_b. The target bone's axis is then
   E_b T_b y = C D_b R_b y: the a2b bone's direction, in the target's space.
4. The target's pose basis: Q_b = T_b⁻¹ E_p⁻¹ E_b T_b, E_p the turn of the
   target bone it inherits its rotation from (an undriven one keeps its
   basis: E = E_p T Q T⁻¹; a bone that does not inherit rotation has E_p = 1).
5. The target's hips (the bone a2b's root drives) are placed where a2b's
   are, scaled by the ratio of the legs' lengths, so that a seated pianist
   sits at the bench's height for the target's size. a2b's root never moves,
   so this location is one constant, given in the hips' rest frame and valid
   while the hips' parent (if any) is at rest. The target's armature origin
   is taken to be on the floor, as a2b's and Mixamo's are.
"""
import numpy as np

IDENTITY = np.array([1.0, 0.0, 0.0, 0.0])
AXIS_Y = np.array([0.0, 1.0, 0.0])
LEGS = ("thigh.L", "shin.L", "thigh.R", "shin.R")


class RetargetError(ValueError):
    """The target rig lacks what the retarget needs, in one sentence."""


def qmul(a, b):
    aw, ax, ay, az = np.moveaxis(np.asarray(a, dtype=np.float64), -1, 0)
    bw, bx, by, bz = np.moveaxis(np.asarray(b, dtype=np.float64), -1, 0)
    return np.stack([aw * bw - ax * bx - ay * by - az * bz,
                     aw * bx + ax * bw + ay * bz - az * by,
                     aw * by - ax * bz + ay * bw + az * bx,
                     aw * bz + ax * by - ay * bx + az * bw], axis=-1)


def qconj(q):
    return np.asarray(q, dtype=np.float64) * np.array([1.0, -1.0, -1.0, -1.0])


def qrotate(q, v):
    """v turned by q (q v q*)."""
    v = np.asarray(v, dtype=np.float64)
    p = np.concatenate([np.zeros(v.shape[:-1] + (1,)), v], axis=-1)
    return qmul(qmul(q, p), qconj(q))[..., 1:]


def unit(v):
    v = np.asarray(v, dtype=np.float64)
    return v / np.linalg.norm(v)


def from_matrix(m):
    """The quaternion of a 3 × 3 rotation matrix (Shepperd's method)."""
    m = np.asarray(m, dtype=np.float64)
    trace = m[0, 0] + m[1, 1] + m[2, 2]
    if trace > 0:
        s = 2.0 * np.sqrt(1.0 + trace)
        q = [0.25 * s, (m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s]
    elif m[0, 0] > m[1, 1] and m[0, 0] > m[2, 2]:
        s = 2.0 * np.sqrt(1.0 + m[0, 0] - m[1, 1] - m[2, 2])
        q = [(m[2, 1] - m[1, 2]) / s, 0.25 * s, (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s]
    elif m[1, 1] > m[2, 2]:
        s = 2.0 * np.sqrt(1.0 + m[1, 1] - m[0, 0] - m[2, 2])
        q = [(m[0, 2] - m[2, 0]) / s, (m[0, 1] + m[1, 0]) / s, 0.25 * s, (m[1, 2] + m[2, 1]) / s]
    else:
        s = 2.0 * np.sqrt(1.0 + m[2, 2] - m[0, 0] - m[1, 1])
        q = [(m[1, 0] - m[0, 1]) / s, (m[0, 2] + m[2, 0]) / s, (m[1, 2] + m[2, 1]) / s, 0.25 * s]
    return unit(q)


def swing(a, b):
    """The shortest turn taking direction a to direction b."""
    a, b = unit(a), unit(b)
    d = float(a @ b)
    if d < -1.0 + 1e-12:  # opposite: any axis across a will do
        across = np.cross(a, [1.0, 0.0, 0.0] if abs(a[0]) < 0.9 else [0.0, 1.0, 0.0])
        return np.concatenate([[0.0], unit(across)])
    return unit(np.concatenate([[1.0 + d], np.cross(a, b)]))


def frame_of(direction, normal):
    """Columns: the unit direction, the normal made square to it, and their cross product."""
    d = unit(direction)
    n = unit(normal - (normal @ d) * d)
    return np.column_stack([d, n, np.cross(d, n)])


def body_frame(up, left):
    """C: a2b's armature axes (+X left, +Y back, +Z up) onto the target's."""
    z = unit(up)
    x = unit(left - (left @ z) * z)
    return from_matrix(np.column_stack([x, np.cross(z, x), z]))


def continuous(q):
    """Each frame's quaternion on the same side as the previous one's (q and −q
    are the same turn, but keys interpolate between the values)."""
    if q.ndim == 1:
        return q
    flips = np.cumsum(np.einsum("fi,fi->f", q[1:], q[:-1]) < 0) % 2
    return q * np.concatenate([[1.0], 1.0 - 2.0 * flips])[:, None]


class Rig:
    """Bones as the retarget needs them, parents before children: name →
    (parent it inherits rotation from or None, rest quaternion, head, tail,
    pose basis of an undriven bone, and optionally `axis`: the direction that
    must point where the a2b bone points when it is not the bone's own Y axis —
    for a control, the axis of the deform bone it moves, scene/controls.py)."""

    def __init__(self, bones):
        self.order = [b["name"] for b in bones]
        self.parent = {b["name"]: b.get("parent") for b in bones}
        self.rest = {b["name"]: unit(b["rest"]) for b in bones}
        self.head = {b["name"]: np.asarray(b["head"], dtype=np.float64) for b in bones}
        self.tail = {b["name"]: np.asarray(b["tail"], dtype=np.float64) for b in bones}
        self.basis = {b["name"]: unit(b.get("basis", IDENTITY)) for b in bones}
        self.aim = {b["name"]: unit(b["axis"]) for b in bones if b.get("axis") is not None}

    def root(self):
        return next(name for name in self.order if self.parent[name] is None)

    def axis(self, name):
        return self.aim[name] if name in self.aim else qrotate(self.rest[name], AXIS_Y)

    def length(self, name):
        return float(np.linalg.norm(self.tail[name] - self.head[name]))

    def palm_normal(self, hand, index, pinky):
        return np.cross(self.head[index] - self.head[hand], self.head[pinky] - self.head[hand])


def source_turns(source, local):
    """D_b for every a2b bone: its turn from rest in a2b armature space, [F, 4]
    (bones absent from `local` are unposed)."""
    turns = {}
    for name in source.order:
        parent = source.parent[name]
        if name in local:
            rest = source.rest[name]
            own = qmul(qmul(rest, np.asarray(local[name], dtype=np.float64)), qconj(rest))
            turns[name] = own if parent is None else qmul(turns[parent], own)
        else:
            turns[name] = IDENTITY if parent is None else turns[parent]
    return turns


def _hand_bones(pairs):
    """{a2b hand: (index knuckle bone, little-finger knuckle bone)} where the target has all three."""
    hands = {}
    for side in ("L", "R"):
        bones = (f"hand.{side}", f"f_index.01.{side}", f"f_pinky.01.{side}")
        if all(b in pairs for b in bones):
            hands[bones[0]] = bones[1:]
    return hands


def rest_alignment(source, target, pairs, C):
    """S for every target bone (see 2.); `pairs` is a2b bone → target bone."""
    driver = {t: a for a, t in pairs.items()}
    hands = _hand_bones(pairs)
    align = {}
    for name in target.order:
        parent = target.parent[name]
        inherited = align[parent] if parent is not None else IDENTITY
        a = driver.get(name)
        if a is None:
            align[name] = inherited
        elif a in hands:
            index, pinky = hands[a]
            want = frame_of(qrotate(C, source.axis(a)), qrotate(C, source.palm_normal(a, index, pinky)))
            have = frame_of(target.axis(name), target.palm_normal(name, pairs[index], pairs[pinky]))
            align[name] = from_matrix(want @ have.T)
        else:
            turned = qrotate(inherited, target.axis(name))
            align[name] = qmul(swing(turned, qrotate(C, source.axis(a))), inherited)
    return align


def size_ratio(source, target, pairs):
    """Target length per a2b length: the legs (thighs and shins) where the
    target has them, otherwise root head → head bone head; None when neither."""
    legs = [b for b in LEGS if b in pairs]
    if legs:
        return sum(target.length(pairs[b]) for b in legs) / sum(source.length(b) for b in legs)
    root = source.root()
    if root in pairs and "spine.006" in pairs:
        span_s = np.linalg.norm(source.head["spine.006"] - source.head[root])
        span_t = np.linalg.norm(target.head[pairs["spine.006"]] - target.head[pairs[root]])
        return float(span_t / span_s)
    return None


def retarget(source, target, pairs, local, up):
    """Pose bases for the target's bones driven by `pairs` (a2b bone → target
    bone), from a2b's pose bases `local` (a2b bone → [F, 4], at least one), and
    the hips' location. `up` is the world's up in the target's armature space.
    Returns ({target bone: [F, 4]}, (target hips bone, location [3]) or None)."""
    for side in ("L", "R"):
        if f"upper_arm.{side}" not in pairs:
            raise RetargetError(f"the target has no bone for upper_arm.{side}: the retarget needs both upper "
                                "arms to tell the rig's left from its right")
    left = target.head[pairs["upper_arm.L"]] - target.head[pairs["upper_arm.R"]]
    frames = len(next(iter(local.values())))
    C = body_frame(up, left)
    C_inv = qconj(C)
    D = source_turns(source, local)
    S = rest_alignment(source, target, pairs, C)
    driver = {t: a for a, t in pairs.items()}

    needed = set()  # driven bones and the bones they inherit rotation from
    for name in driver:
        while name is not None and name not in needed:
            needed.add(name)
            name = target.parent[name]

    turns, bases = {}, {}
    for name in target.order:
        if name not in needed:
            continue
        parent = target.parent[name]
        E_p = turns[parent] if parent is not None else IDENTITY
        T = target.rest[name]
        a = driver.get(name)
        if a is None:
            turns[name] = qmul(E_p, qmul(qmul(T, target.basis[name]), qconj(T)))
            continue
        E = qmul(qmul(C, D[a]), qmul(C_inv, S[name]))
        turns[name] = E
        Q = qmul(qmul(qconj(T), qmul(qconj(E_p), E)), T)
        Q = Q / np.linalg.norm(Q, axis=-1, keepdims=True)
        bases[name] = continuous(np.broadcast_to(Q, (frames, 4)).copy())

    placement = None
    root = source.root()
    ratio = size_ratio(source, target, pairs)
    if root in pairs and ratio is not None:
        hips = pairs[root]
        wanted = ratio * qrotate(C, source.head[root])
        placement = (hips, qrotate(qconj(target.rest[hips]), wanted - target.head[hips]))
    return bases, placement


__all__ = ["Rig", "RetargetError", "body_frame", "from_matrix", "qmul", "qconj", "qrotate", "retarget",
           "rest_alignment", "size_ratio", "source_turns", "swing"]
