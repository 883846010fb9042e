"""The add-on's rest-pose retarget (addon/a2b_blender/core/retarget.py) with
plain pytest, against an FK written out with 3 × 3 matrices the way Blender
evaluates a pose (pose = parent pose · parent rest⁻¹ · rest · basis; a bone
that does not inherit rotation: rest · basis). The source is the real
pianist (rest orientations from _a2b.load_rig) in random poses; the target
is the same skeleton turned, scaled, with random rest orientations (other
axes and rolls), an extra unmapped bone with its own pose, a bone that does
not inherit rotation, and no spine.005 — so nothing in the target matches a2b
except where its bones are."""
import importlib.util

import numpy as np
import pytest

from a2b_paths import ROOT


def load_core(name):
    path = ROOT / "addon" / "a2b_blender" / "core" / f"{name}.py"
    spec = importlib.util.spec_from_file_location(f"a2b_core_{name}", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


rt = load_core("retarget")
RNG = np.random.default_rng(11)
FRAMES = 7


def matrix(q):
    w, x, y, z = q / np.linalg.norm(q)
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def random_turn(scale):
    axis = RNG.normal(size=3)
    angle = scale * RNG.uniform(-1, 1)
    return np.concatenate([[np.cos(angle / 2)], np.sin(angle / 2) * axis / np.linalg.norm(axis)])


def degrees_between(a, b):
    return np.degrees(np.arctan2(np.linalg.norm(np.cross(a, b)), a @ b))


def fk(order, parent, rest, basis):
    """Armature-space orientation of each bone (Blender's rule, matrices)."""
    pose = {}
    for name in order:
        p = parent[name]
        own = matrix(rest[name]) @ matrix(basis[name])
        pose[name] = own if p is None else pose[p] @ matrix(rest[p]).T @ own
    return pose


@pytest.fixture(scope="module")
def rigs(a2b_module):
    rig = a2b_module.load_rig(str(ROOT / "rigs" / "pianist.json"))
    source = rt.Rig(rig["bones"])
    G = rt.qmul(rt.swing([0, 0, 1], [0.3, -0.2, 1.0]), rt.swing([1, 0, 0], [0.6, 0.8, 0]))  # a2b axes → target's
    scale = 87.0  # centimetres, and a bigger performer
    names = {b["name"]: f"T_{b['name']}" for b in rig["bones"] if b["name"] != "spine.005"}
    bones = []
    for b in rig["bones"]:
        if b["name"] == "spine.005":
            continue
        parent = b["parent"] if b["parent"] != "spine.005" else "spine.004"
        if b["name"] == "shoulder.L":  # an unmapped bone in the chain, posed by the user
            bones.append({"name": "T_clavicle_helper.L", "parent": names["spine.003"], "rest": random_turn(3),
                          "head": scale * rt.qrotate(G, b["head"]), "tail": scale * rt.qrotate(G, b["tail"]),
                          "basis": random_turn(0.6)})
            parent_name = "T_clavicle_helper.L"
        else:
            parent_name = names[parent] if parent else None
        rest = random_turn(3)  # another rest orientation (axis and roll) for every bone
        head = scale * rt.qrotate(G, b["head"])
        length = scale * np.linalg.norm(np.subtract(b["tail"], b["head"]))
        bones.append({"name": names[b["name"]], "parent": parent_name, "rest": rest, "head": head,
                      "tail": head + length * rt.qrotate(rest, rt.AXIS_Y)})
    hinge = next(b for b in bones if b["name"] == "T_hand.R")
    hinge["parent"] = None  # does not inherit rotation (Blender's "Inherit Rotation" off)
    target = rt.Rig(bones)
    pairs = dict(names)
    return source, target, pairs, G, scale, rig


def test_every_mapped_bone_points_where_the_a2b_bone_points(rigs):
    source, target, pairs, G, scale, rig = rigs
    animated = rig["animated"]
    local = {name: np.stack([random_turn(1.2) for _ in range(FRAMES)]) for name in animated}
    up = rt.qrotate(G, [0.0, 0.0, 1.0])
    bases, placement = rt.retarget(source, target, pairs, local, up)
    assert set(bases) == set(pairs.values())
    Gm = matrix(G)
    worst, worst_palm = 0.0, 0.0
    for f in range(FRAMES):
        src_basis = {n: (local[n][f] if n in local else rt.IDENTITY) for n in source.order}
        src = fk(source.order, source.parent, source.rest, src_basis)
        tgt_basis = {n: (bases[n][f] if n in bases else target.basis[n]) for n in target.order}
        tgt = fk(target.order, target.parent, target.rest, tgt_basis)
        for a, t in pairs.items():
            want = Gm @ src[a][:, 1]
            have = tgt[t][:, 1]
            worst = max(worst, degrees_between(want, have))
        for side in ("L", "R"):  # the palms face where a2b's do
            h, i, p = f"hand.{side}", f"f_index.01.{side}", f"f_pinky.01.{side}"
            n_src = src[h] @ matrix(source.rest[h]).T @ source.palm_normal(h, i, p)
            n_tgt = tgt[pairs[h]] @ matrix(target.rest[pairs[h]]).T @ target.palm_normal(pairs[h], pairs[i], pairs[p])
            want, have = Gm @ n_src, n_tgt
            axis = tgt[pairs[h]][:, 1]
            want, have = rt.unit(want - (want @ axis) * axis), rt.unit(have - (have @ axis) * axis)
            worst_palm = max(worst_palm, degrees_between(want, have))
    print(f"worst bone direction error {worst:.3g}°, palm normal {worst_palm:.3g}°")
    assert worst < 1e-9, f"worst bone direction error {worst:.3g}°"
    assert worst_palm < 1e-9, f"worst palm normal error {worst_palm:.3g}°"

    # The hips sit where a2b's do, scaled by the legs (the target's are 87× as long).
    hips, location = placement
    assert hips == "T_spine"
    placed = target.head[hips] + matrix(target.rest[hips]) @ location
    np.testing.assert_allclose(placed, scale * rt.qrotate(G, source.head["spine"]), atol=1e-9)


def test_keys_do_not_flip_between_frames(rigs):
    source, target, pairs, G, _, rig = rigs
    turn = np.stack([rt.qmul(random_turn(0.05), [np.cos(a / 2), np.sin(a / 2), 0, 0])
                     for a in np.linspace(0, 6, 40)])
    local = {name: turn for name in rig["animated"]}
    bases, _ = rt.retarget(source, target, pairs, local, rt.qrotate(G, [0.0, 0.0, 1.0]))
    for name, q in bases.items():
        assert (np.einsum("fi,fi->f", q[1:], q[:-1]) > 0).all(), name


def test_a_rig_without_upper_arms_is_refused(rigs):
    source, target, pairs, G, _, rig = rigs
    partial = {a: t for a, t in pairs.items() if a != "upper_arm.R"}
    local = {name: np.tile(rt.IDENTITY, (2, 1)) for name in rig["animated"]}
    with pytest.raises(rt.RetargetError, match="upper_arm.R"):
        rt.retarget(source, target, partial, local, [0.0, 0.0, 1.0])


def test_helpers():
    for a, b in [([1, 0, 0], [0, 1, 0]), ([0, 0, 1], [0, 0, -1]), ([1, 2, 3], [1, 2, 3.0001])]:
        np.testing.assert_allclose(rt.qrotate(rt.swing(a, b), rt.unit(a)), rt.unit(b), atol=1e-12)
    for _ in range(20):
        q = random_turn(3.1)
        q *= np.sign(q[0])
        got = rt.from_matrix(matrix(q))
        np.testing.assert_allclose(got * np.sign(got[0]), q, atol=1e-12)
    # a2b's own axes give no turn.
    np.testing.assert_allclose(rt.body_frame([0, 0, 1], [1, 0, 0]), rt.IDENTITY, atol=1e-15)
