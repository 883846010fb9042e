#!/usr/bin/python3
"""Writes rigs/pianist.json and rigs/violinist.json from one shared skeleton.

The rigs are data (rigs/README.md); this script is how they were made and how to
re-make them after an edit. One neutral skeleton (bone lengths of a 1.75 m adult,
Rigify human-metarig names, arms out along ±X, palms down) is posed into each
performer's playing posture by rotating whole sub-trees about bone heads, so both
rigs share every bone length exactly; the posed skeleton is the rest pose written
to the file. Props are then placed from that posture (the keyboard under the rest
fingertips, the violin from the chin to the left hand, the bow from the right hand
to the bridge).

Blender axes, metres: Z up, the performer faces -Y, +X is the performer's left.
Run: /usr/bin/python3 rigs/make_rigs.py
"""
import json
import math
import pathlib

import numpy as np

HERE = pathlib.Path(__file__).resolve().parent

# name, parent, head, tail (neutral skeleton, left side; the right side mirrors X)
CENTRE = [
    ("spine", None, (0, 0, 1.00), (0, 0, 1.10)),
    ("spine.001", "spine", (0, 0, 1.10), (0, 0, 1.22)),
    ("spine.002", "spine.001", (0, 0, 1.22), (0, 0, 1.34)),
    ("spine.003", "spine.002", (0, 0, 1.34), (0, 0.0, 1.46)),
    ("spine.004", "spine.003", (0, 0, 1.46), (0, -0.005, 1.52)),
    ("spine.005", "spine.004", (0, -0.005, 1.52), (0, -0.01, 1.57)),
    ("spine.006", "spine.005", (0, -0.01, 1.57), (0, -0.01, 1.79)),
]
SIDE = [
    ("shoulder", "spine.003", (0.02, -0.01, 1.43), (0.17, 0.0, 1.43)),
    ("upper_arm", "shoulder", (0.17, 0.0, 1.43), (0.46, 0.0, 1.43)),
    ("forearm", "upper_arm", (0.46, 0.0, 1.43), (0.72, 0.0, 1.43)),
    ("hand", "forearm", (0.72, 0.0, 1.43), (0.805, 0.0, 1.43)),
    ("thumb.01", "hand", (0.735, -0.025, 1.425), (0.770, -0.048, 1.420)),
    ("thumb.02", "thumb.01", (0.770, -0.048, 1.420), (0.798, -0.062, 1.418)),
    ("thumb.03", "thumb.02", (0.798, -0.062, 1.418), (0.824, -0.072, 1.417)),
    ("f_index.01", "hand", (0.810, -0.030, 1.430), (0.855, -0.034, 1.430)),
    ("f_index.02", "f_index.01", (0.855, -0.034, 1.430), (0.880, -0.036, 1.430)),
    ("f_index.03", "f_index.02", (0.880, -0.036, 1.430), (0.902, -0.037, 1.430)),
    ("f_middle.01", "hand", (0.815, -0.010, 1.430), (0.865, -0.010, 1.430)),
    ("f_middle.02", "f_middle.01", (0.865, -0.010, 1.430), (0.895, -0.010, 1.430)),
    ("f_middle.03", "f_middle.02", (0.895, -0.010, 1.430), (0.919, -0.010, 1.430)),
    ("f_ring.01", "hand", (0.810, 0.010, 1.430), (0.856, 0.012, 1.430)),
    ("f_ring.02", "f_ring.01", (0.856, 0.012, 1.430), (0.884, 0.013, 1.430)),
    ("f_ring.03", "f_ring.02", (0.884, 0.013, 1.430), (0.907, 0.014, 1.430)),
    ("f_pinky.01", "hand", (0.800, 0.030, 1.430), (0.836, 0.034, 1.430)),
    ("f_pinky.02", "f_pinky.01", (0.836, 0.034, 1.430), (0.857, 0.036, 1.430)),
    ("f_pinky.03", "f_pinky.02", (0.857, 0.036, 1.430), (0.876, 0.037, 1.430)),
    ("thigh", "spine", (0.10, 0.0, 1.00), (0.10, 0.0, 0.55)),
    ("shin", "thigh", (0.10, 0.0, 0.55), (0.10, 0.02, 0.10)),
    ("foot", "shin", (0.10, 0.02, 0.10), (0.10, -0.12, 0.03)),
]

# Mannequin: (bone, radius at head, radius at tail) capsules; the head is an ellipsoid.
RADII = {
    "spine": (0.13, 0.12), "spine.001": (0.12, 0.12), "spine.002": (0.125, 0.13), "spine.003": (0.13, 0.10),
    "spine.004": (0.05, 0.045), "spine.005": (0.045, 0.045), "shoulder": (0.05, 0.055), "upper_arm": (0.05, 0.04),
    "forearm": (0.04, 0.03), "hand": (0.028, 0.022), "thigh": (0.075, 0.05), "shin": (0.05, 0.04),
    "foot": (0.04, 0.03),
}
FINGER_RADIUS = {"thumb": 0.011, "f_index": 0.009, "f_middle": 0.0095, "f_ring": 0.009, "f_pinky": 0.008}

# OpenPose keypoints (DESIGN.md): body 0-7, right hand 8-28, left hand 29-49.
HAND_ORDER = ["thumb", "f_index", "f_middle", "f_ring", "f_pinky"]


def skeleton():
    bones = []
    for name, parent, h, t in CENTRE:
        bones.append({"name": name, "parent": parent, "head": np.array(h, float), "tail": np.array(t, float)})
    for side, sx in (("L", 1.0), ("R", -1.0)):
        for name, parent, h, t in SIDE:
            p = parent if parent.startswith("spine") else f"{parent}.{side}"
            m = np.array([sx, 1, 1])
            bones.append({"name": f"{name}.{side}", "parent": p, "head": np.array(h) * m, "tail": np.array(t) * m})
    return bones


def rot(axis, deg):
    axis = np.asarray(axis, float)
    axis = axis / np.linalg.norm(axis)
    a = math.radians(deg)
    K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + math.sin(a) * K + (1 - math.cos(a)) * K @ K


def frame(y, n):
    y = y / np.linalg.norm(y)
    n = n - y * (n @ y)
    n = n / np.linalg.norm(n)
    return np.column_stack([y, n, np.cross(y, n)])


class Poser:
    """Rotates sub-trees of the skeleton about bone heads; tracks a palm normal per bone."""

    def __init__(self, bones):
        self.bones = {b["name"]: b for b in bones}
        self.order = [b["name"] for b in bones]
        for b in bones:
            vertical = b["name"].startswith(("spine", "thigh", "shin", "foot"))
            b["normal"] = np.array([0, -1.0, 0]) if vertical else np.array([0.0, 0.0, -1.0])

    def subtree(self, name):
        out = [name]
        for n in self.order:
            if self.bones[n]["parent"] in out:
                out.append(n)
        return out

    def rotate(self, name, R):
        pivot = self.bones[name]["head"].copy()
        for n in self.subtree(name):
            b = self.bones[n]
            b["head"] = pivot + R @ (b["head"] - pivot)
            b["tail"] = pivot + R @ (b["tail"] - pivot)
            b["normal"] = R @ b["normal"]

    def orient(self, name, direction, normal_hint):
        b = self.bones[name]
        cur = frame(b["tail"] - b["head"], b["normal"])
        tgt = frame(np.asarray(direction, float), np.asarray(normal_hint, float))
        self.rotate(name, tgt @ cur.T)

    def translate_all(self, d):
        for b in self.bones.values():
            b["head"] = b["head"] + d
            b["tail"] = b["tail"] + d


def curl(p, side, finger, degs):
    """Curls a finger's three bones by degrees about their hinge (toward the palm)."""
    for i, d in enumerate(degs):
        b = p.bones[f"{finger}.0{i + 1}.{side}"]
        y = b["tail"] - b["head"]
        axis = np.cross(y, b["normal"])
        p.rotate(b["name"], rot(axis, d))


def pianist_pose(p):
    p.translate_all(np.array([0, 0.12, -0.44]))  # seated: hips 0.56 m over the floor
    p.rotate("spine.001", rot([1, 0, 0], 12))  # lean toward the keys
    for side, s in (("L", 1), ("R", -1)):
        p.orient(f"thigh.{side}", [s * 0.05, -1, -0.08], [0, 0, -1])
        p.orient(f"shin.{side}", [0, -0.1, -1], [0, -1, 0])
        p.orient(f"foot.{side}", [0, -1, -0.2], [0, 0, -1])
        p.orient(f"upper_arm.{side}", [s * 0.12, -0.42, -0.9], [s * 0.3, 0.2, -1])
        p.orient(f"forearm.{side}", [-s * 0.08, -1, 0.04], [0, 0, -1])
        p.orient(f"hand.{side}", [-s * 0.05, -1, -0.12], [0, 0, -1])
        for f in ("f_index", "f_middle", "f_ring", "f_pinky"):
            curl(p, side, f, [25, 30, 20])
        curl(p, side, "thumb", [10, 15, 10])


def violinist_pose(p):
    p.translate_all(np.array([0, 0.0, 0.0]))
    p.rotate("spine.004", rot([0, 1, 0], 8))  # head tilted onto the chin rest (to the left)
    p.rotate("spine.004", rot([1, 0, 0], 10))
    p.orient("thigh.L", [0.04, 0, -1], [0, -1, 0])
    p.orient("thigh.R", [-0.04, 0, -1], [0, -1, 0])
    p.orient("foot.L", [0.3, -1, -0.2], [0, 0, -1])
    p.orient("foot.R", [-0.3, -1, -0.2], [0, 0, -1])
    # Left arm: elbow forward and under the violin, the hand up at the neck.
    p.orient("upper_arm.L", [0.35, -0.85, -0.3], [-1, 0, 0])
    p.orient("forearm.L", [-0.05, -0.75, 0.62], [-1, 0.3, 0])
    p.orient("hand.L", [-0.2, -0.5, 0.8], [-0.8, 0.6, 0])
    for f, c in (("f_index", [50, 50, 30]), ("f_middle", [45, 50, 30]), ("f_ring", [40, 45, 30]), ("f_pinky", [35, 40, 25])):
        curl(p, "L", f, c)
    curl(p, "L", "thumb", [10, 20, 10])
    # Right arm: the bow hand in front, at the height of the bridge.
    p.orient("upper_arm.R", [-0.55, -0.45, -0.7], [0.3, -0.3, -1])
    p.orient("forearm.R", [0.45, -0.85, 0.3], [0, 0, -1])
    p.orient("hand.R", [0.55, -0.7, -0.25], [0, 0, -1])
    for f in ("f_index", "f_middle", "f_ring", "f_pinky"):
        curl(p, "R", f, [40, 35, 20])
    curl(p, "R", "thumb", [20, 25, 15])


def r(v, n=5):
    return [round(float(x), n) for x in v]


def keypoints():
    k = [
        {"name": "nose", "bone": "spine.006", "point": "nose"},
        {"name": "neck", "bone": "spine.004", "at": "head"},
        {"name": "right_shoulder", "bone": "upper_arm.R", "at": "head"},
        {"name": "right_elbow", "bone": "forearm.R", "at": "head"},
        {"name": "right_wrist", "bone": "hand.R", "at": "head"},
        {"name": "left_shoulder", "bone": "upper_arm.L", "at": "head"},
        {"name": "left_elbow", "bone": "forearm.L", "at": "head"},
        {"name": "left_wrist", "bone": "hand.L", "at": "head"},
    ]
    for side, word in (("R", "right"), ("L", "left")):
        k.append({"name": f"{word}_hand_wrist", "bone": f"hand.{side}", "at": "head"})
        for f in HAND_ORDER:
            for j in (1, 2, 3):
                k.append({"name": f"{word}_{f}_{j}", "bone": f"{f}.0{j}.{side}", "at": "head"})
            k.append({"name": f"{word}_{f}_tip", "bone": f"{f}.03.{side}", "at": "tail"})
    assert len(k) == 50
    return k


LIMITS = {  # degrees: swing (away from the rest direction) and twist (about the bone)
    "spine.001": [20, 15], "spine.002": [20, 15], "spine.003": [20, 15],
    "spine.004": [35, 40], "spine.005": [35, 40], "spine.006": [35, 40],
    "shoulder": [30, 10], "upper_arm": [150, 100], "forearm": [160, 10], "hand": [90, 100],
    "thumb.01": [70, 40], "thumb.02": [80, 20], "thumb.03": [90, 20],
    "f_index.01": [100, 20], "f_index.02": [110, 10], "f_index.03": [100, 10],
    "f_middle.01": [100, 20], "f_middle.02": [110, 10], "f_middle.03": [100, 10],
    "f_ring.01": [100, 20], "f_ring.02": [110, 10], "f_ring.03": [100, 10],
    "f_pinky.01": [100, 20], "f_pinky.02": [110, 10], "f_pinky.03": [100, 10],
}
# Finger hinges (degrees): the flexion range [min, max] of each joint, measured
# from the parent bone's direction about the bone's hinge, positive toward the
# palm (so negative = bent backwards), and the largest sideways spread out of the
# hinge's plane. Anatomical ranges: knuckle (MCP) -25..100 with +-25 spread,
# middle joint (PIP) -10..115, end joint (DIP) -15..95 (a little play each).
FLEX = {".01": ([-25, 100], 25), ".02": ([-10, 115], 10), ".03": ([-15, 95], 10)}
# The pianist's little finger spreads further at its knuckle (40°): stretched
# with the thumb it spans a chord wider than an octave (the little finger's
# abduction is the hand's largest).
PIANIST_PINKY_SPREAD = 40


def key_layout(n_keys=88, lowest_midi=21, white_width=0.0235):
    """x of each key's centre from the lowest key's left edge; True for black keys."""
    black_pc = {1, 3, 6, 8, 10}
    out, whites = [], 0
    for m in range(lowest_midi, lowest_midi + n_keys):
        if m % 12 in black_pc:
            out.append((whites * white_width, True))
        else:
            out.append(((whites + 0.5) * white_width, False))
            whites += 1
    return out, whites


def write(name, instrument, poser, props, keyboard, hands, extra_points):
    bones = []
    mesh = []
    for n in poser.order:
        b = poser.bones[n]
        bones.append({"name": n, "parent": b["parent"], "head": r(b["head"]), "tail": r(b["tail"]), "roll": 0.0})
        base = n.rsplit(".", 1)[0] if n.endswith((".L", ".R")) else n
        finger = base.split(".")[0]
        if n == "spine.006":
            c = b["head"] + 0.45 * (b["tail"] - b["head"])
            mesh.append({"bone": n, "shape": "ellipsoid", "center": r(c), "radii": [0.08, 0.095, 0.115]})
        elif finger in FINGER_RADIUS:
            rr = FINGER_RADIUS[finger]
            mesh.append({"bone": n, "shape": "capsule", "radius": [rr, rr * 0.85]})
        else:
            mesh.append({"bone": n, "shape": "capsule", "radius": list(RADII[base])})
    head = poser.bones["spine.006"]
    points = {"nose": {"bone": "spine.006", "point": r(head["head"] + np.array([0, -0.105, 0.07]))}}
    points.update(extra_points)
    rig = {
        "format": "a2b-rig",
        "format_version": 1,
        "name": name,
        "instrument": instrument,
        "units": "metres",
        "axes": "Blender: Z up, the performer faces -Y, +X is the performer's left",
        "generated_by": "/usr/bin/python3 rigs/make_rigs.py",
        "bones": bones,
        "keypoints": keypoints(),
        "points": points,
        "hands": hands,
        "limits": expand_limits(PIANIST_PINKY_SPREAD if instrument == "piano" else None),
        "mesh": mesh,
        "props": props,
    }
    if keyboard:
        rig["keyboard"] = keyboard
    (HERE / f"{name}.json").write_text(json.dumps(rig, indent=1) + "\n")


def expand_limits(pinky_spread=None):
    out = {}
    for k, v in LIMITS.items():
        if k.startswith("spine"):
            out[k] = {"swing": v[0], "twist": v[1]}
        else:
            for s in "LR":
                out[f"{k}.{s}"] = {"swing": v[0], "twist": v[1]}
                if k.startswith("f_"):
                    flex, spread = FLEX[k[-3:]]
                    if k == "f_pinky.01" and pinky_spread is not None:
                        spread = pinky_spread
                    out[f"{k}.{s}"].update({"flex": flex, "spread": spread})
    return out


def box(center, size, material):
    return {"shape": "box", "center": r(center), "size": r(size), "material": material}


def pianist():
    p = Poser(skeleton())
    pianist_pose(p)
    tips = [p.bones[f"f_middle.03.{s}"]["tail"] for s in "LR"]
    key_mid_y = float(np.mean([t[1] for t in tips]))
    top_z = float(np.mean([t[2] for t in tips])) - 0.005
    layout, whites = key_layout()
    white_len, black_len = 0.150, 0.095
    width = whites * 0.0235
    # Centre the keyboard between E4 and F4 at x = 0 (the performer's midline).
    # The bass is on the performer's left, +X (they face -Y): A0's outer edge at
    # +X, the keys rising in pitch along -X (keyboard.direction = -1).
    e4 = [x for (x, blk), m in zip(layout, range(21, 109)) if m == 64][0]
    left = -(e4 + 0.0235 / 2)  # the -X end (C8's outer edge)
    front = key_mid_y + white_len / 2  # the front edge faces the player (+Y)
    keyboard = {
        "keys": 88, "lowest_midi": 21, "white_width": 0.0235, "white_length": white_len,
        "white_height": 0.022, "black_width": 0.0137, "black_length": black_len, "black_height": 0.012,
        "origin": r([-left, front, top_z]), "direction": -1,
        "comment": "origin: the front-top corner of the lowest key (A0) on its outer side, at the performer's left (+X); "
                   "the keys rise in pitch along -X (direction -1), their fronts face the player",
        "wrist_height": round(float(np.mean([p.bones[f"hand.{s}"]["head"][2] for s in "LR"])) - top_z, 5),
    }
    bench_z = 0.50
    props = [
        {"name": "piano", "parent": None, "animated": False, "origin": [0, 0, 0], "shapes": [
            box([left + width / 2, front - 0.40, top_z - 0.20], [width + 0.12, 0.55, 0.36], "piano_black"),
            box([left + width / 2, front - 0.38, top_z + 0.25], [width + 0.12, 0.30, 0.55], "piano_black"),
            box([left - 0.03, front - white_len / 2, top_z - 0.02], [0.06, white_len + 0.02, 0.06], "piano_black"),
            box([left + width + 0.03, front - white_len / 2, top_z - 0.02], [0.06, white_len + 0.02, 0.06], "piano_black"),
            {"shape": "keys", "material": "key_white", "black_material": "key_black"},
        ], "points": {}},
        {"name": "bench", "parent": None, "animated": False, "origin": [0, 0, 0], "shapes": [
            box([0, 0.16, bench_z - 0.03], [0.80, 0.36, 0.06], "bench"),
            box([0, 0.16, (bench_z - 0.06) / 2], [0.70, 0.30, bench_z - 0.06], "bench"),
        ], "points": {"seat": r([0, 0.16, bench_z])}},
    ]
    hands = {"L": {"palm_hint": [0, 0, -1]}, "R": {"palm_hint": [0, 0, -1]}}
    write("pianist", "piano", p, props, keyboard, hands, {})


def violinist():
    p = Poser(skeleton())
    violinist_pose(p)
    head = p.bones["spine.006"]
    hb = head["head"]
    # The chin rest's socket under the left jaw: on the head's surface, 5 cm
    # under and in front of the head bone's base (the rig's point "jaw", where
    # the IK puts the violin, ik/violin.h).
    jaw = hb + np.array([0.035, -0.05, 0.0155])
    # Left-hand grip: between the thumb's base and the index knuckle.
    hl = p.bones["hand.L"]
    grip_l = 0.5 * (p.bones["thumb.02.L"]["head"] + p.bones["f_index.01.L"]["head"])
    hr = p.bones["hand.R"]
    grip_r = 0.5 * (p.bones["thumb.03.R"]["head"] + p.bones["f_middle.02.R"]["head"])
    # Violin local frame: origin at the chin-rest socket, +Y along the axis to the scroll,
    # +Z out of the top plate. Dimensions of a 4/4 violin.
    violin_shapes = [
        {"shape": "ellipsoid", "center": [0, 0.095, -0.02], "radii": [0.085, 0.09, 0.022], "material": "violin"},
        {"shape": "ellipsoid", "center": [0, 0.255, -0.02], "radii": [0.075, 0.08, 0.022], "material": "violin"},
        box([0, 0.175, -0.02], [0.10, 0.08, 0.04], "violin"),
        box([0, 0.445, 0.0], [0.026, 0.27, 0.02], "violin_dark"),
        {"shape": "ellipsoid", "center": [0, 0.59, 0.0], "radii": [0.015, 0.025, 0.02], "material": "violin_dark"},
        box([0, 0.07, 0.008], [0.06, 0.05, 0.012], "violin_dark"),
        box([0, 0.19, 0.012], [0.045, 0.004, 0.03], "bow_hair"),
    ]
    bridge = [0, 0.19, 0.03]
    # The strings G, D, A, E (G on the bass side, -X) from the bridge to the nut:
    # 11.3 mm apart on the bridge's arc (its tangent turns 7.3 deg per string,
    # the bow's tilt from one string to the next), 5.3 mm apart at the nut;
    # a 0.325 m string length.
    strings = {}
    arc = 0.0113 / (2 * math.sin(math.radians(3.65)))
    for k, name in enumerate("GDAE"):
        phi = math.radians((k - 1.5) * 7.3)
        strings[f"{name}_bridge"] = r([arc * math.sin(phi), 0.19, 0.03 - arc * (1 - math.cos(phi))])
        strings[f"{name}_nut"] = r([(k - 1.5) * 0.0053, 0.515, 0.012])
    # Bow local frame: origin at the frog in the right hand, +Y to the tip.
    bow_shapes = [
        {"shape": "cylinder", "from": [0, -0.02, 0], "to": [0, 0.73, 0], "radius": 0.005, "material": "bow"},
        box([0, 0.01, -0.012], [0.012, 0.045, 0.022], "violin_dark"),
        {"shape": "cylinder", "from": [0, 0.0, -0.018], "to": [0, 0.72, -0.012], "radius": 0.0025, "material": "bow_hair"},
    ]
    props = [
        {"name": "violin", "animated": True, "attach": {"bone": "spine.006", "point": r(jaw)},
         "aim": {"bone": "hand.L", "point": r(grip_l)}, "axis": [0, 1, 0], "up": [0, 0, 1],
         "up_hint": {"bone": "spine.006", "vector": [-0.55, 0.0, 0.83]},
         "shapes": violin_shapes, "points": {"bridge": bridge, "chin_rest": [0, 0, 0], **strings}},
        {"name": "bow", "animated": True, "attach": {"bone": "hand.R", "point": r(grip_r)},
         "aim": {"prop": "violin", "point": "bridge"}, "axis": [0, 1, 0], "up": [0, 0, 1],
         "up_hint": {"bone": "hand.R", "vector": [0, 0, 1]},
         "shapes": bow_shapes, "points": {"frog": [0, 0, 0], "tip": [0, 0.73, 0]}},
    ]
    hands = {"L": {"palm_hint": [-0.7, 0.7, 0]}, "R": {"palm_hint": [0, 0, -1]}}
    extra = {"violin_grip": {"bone": "hand.L", "point": r(grip_l)}, "bow_grip": {"bone": "hand.R", "point": r(grip_r)},
             "jaw": {"bone": "spine.006", "point": r(jaw)}}
    write("violinist", "violin", p, props, None, hands, extra)


if __name__ == "__main__":
    pianist()
    violinist()
    print("wrote", HERE / "pianist.json", HERE / "violinist.json")
