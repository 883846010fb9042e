"""a2b bake --reduce-keys: the CLI's GLB with editable curves. The reduced clip
is read back from the file and evaluated as glTF 2.0 defines its samplers
(LINEAR: slerp for rotations; CUBICSPLINE: Hermite with the tangents scaled
by the key interval, rotations normalised), at every frame of the dense bake
of the same recording, and must stay within the tolerance of it (plus 2e-3
degrees / 1e-6 m for the float32 the file holds) when keys go on ones, and
as far as the bake reports on twos; a dropped channel's node
holds its constant value. Every file passes the Khronos glTF-Validator; the
Bezier one also plays in three.js. The reduction itself is the core's
(motion/key_reduction, _a2b.reduce_keys), the one the add-on uses."""
import json
import pathlib
import re
import struct
import sys

import numpy as np
import pytest

sys.path.insert(0, str(pathlib.Path(__file__).parent))
import model_tools  # noqa: E402
from test_bake import EXAMPLE, three_report, validate  # noqa: E402

FLOAT32_DEGREES = 2e-3  # a float32 quaternion and tangents, against the double-precision reduction
FLOAT32_METRES = 1e-6


def read_glb(path):
    """(json, bin) of a GLB."""
    data = pathlib.Path(path).read_bytes()
    magic, _, _ = struct.unpack_from("<4sII", data, 0)
    assert magic == b"glTF"
    length, _ = struct.unpack_from("<II", data, 12)
    doc = json.loads(data[20:20 + length])
    blob_length, _ = struct.unpack_from("<II", data, 20 + length)
    return doc, data[28 + length:28 + length + blob_length]


def accessor(doc, blob, index):
    a = doc["accessors"][index]
    view = doc["bufferViews"][a["bufferView"]]
    width = {"SCALAR": 1, "VEC3": 3, "VEC4": 4}[a["type"]]
    start = view.get("byteOffset", 0) + a.get("byteOffset", 0)
    values = np.frombuffer(blob, np.float32, a["count"] * width, start).astype(np.float64)
    return values.reshape(a["count"], width) if width > 1 else values


def channels(path):
    """{(node name, path): (times, values or (in, value, out), interpolation)} and the document."""
    doc, blob = read_glb(path)
    (anim,) = doc["animations"]
    out = {}
    for c in anim["channels"]:
        s = anim["samplers"][c["sampler"]]
        times, values = accessor(doc, blob, s["input"]), accessor(doc, blob, s["output"])
        node = doc["nodes"][c["target"]["node"]]["name"]
        out[(node, c["target"]["path"])] = (times, values, s.get("interpolation", "LINEAR"))
    return out, doc


def slerp(a, b, s):
    d = float(np.dot(a, b))
    sign, angle = np.sign(d) or 1.0, np.arccos(min(1.0, abs(d)))
    if angle < 1e-9:
        return (1 - s) * a + s * sign * b
    return (np.sin((1 - s) * angle) * a + sign * np.sin(s * angle) * b) / np.sin(angle)


def evaluate(times, values, interpolation, t, rotation):
    """The sampler at time t, as the glTF 2.0 specification defines it."""
    k = int(np.clip(np.searchsorted(times, t, side="right") - 1, 0, len(times) - 2))
    dt = times[k + 1] - times[k]
    s = float(np.clip((t - times[k]) / dt, 0.0, 1.0))
    if interpolation == "CUBICSPLINE":
        n = values.shape[1]
        keys = values.reshape(len(times), 3, n)  # in-tangent, value, out-tangent
        p0, m0, p1, m1 = keys[k, 1], dt * keys[k, 2], keys[k + 1, 1], dt * keys[k + 1, 0]
        v = ((2 * s**3 - 3 * s**2 + 1) * p0 + (s**3 - 2 * s**2 + s) * m0 + (-2 * s**3 + 3 * s**2) * p1
             + (s**3 - s**2) * m1)
    elif rotation:
        v = slerp(values[k] / np.linalg.norm(values[k]), values[k + 1] / np.linalg.norm(values[k + 1]), s)
    else:
        v = (1 - s) * values[k] + s * values[k + 1]
    return v / np.linalg.norm(v) if rotation else v


def turn_degrees(a, b):
    return np.degrees(2 * np.arccos(min(1.0, abs(float(np.dot(a / np.linalg.norm(a), b / np.linalg.norm(b)))))))


def deviation(dense_path, reduced_path):
    """Largest turn (degrees) and distance (m) of the reduced clip from the dense one over its frames, and
    the reduced file's channels."""
    dense, _ = channels(dense_path)
    reduced, doc = channels(reduced_path)
    nodes = {n["name"]: n for n in doc["nodes"]}
    worst = {"rotation": 0.0, "translation": 0.0}
    for (node, path), (times, values, interpolation) in dense.items():
        assert interpolation == "LINEAR" and len(times) == len(values)
        rotation = path == "rotation"
        for f, t in enumerate(times):
            if (node, path) in reduced:
                got = evaluate(*reduced[(node, path)], t, rotation)
            else:  # dropped: the node's static pose holds the value
                got = np.array(nodes[node][path], np.float64)
            e = turn_degrees(values[f], got) if rotation else float(np.linalg.norm(values[f] - got))
            worst[path] = max(worst[path], e)
    return worst, reduced


@pytest.fixture(scope="module")
def violin_model(a2b_module, tmp_path_factory):
    path = tmp_path_factory.mktemp("model") / "violin.safetensors"
    model_tools.write_safetensors(path, model_tools.random_tensors(5, 16, 5),
                                  model_tools.metadata(a2b_module, instrument="violin"))
    return path


@pytest.fixture(scope="module")
def dense(cli, violin_model, tmp_path_factory):
    out = tmp_path_factory.mktemp("dense") / "dense.glb"
    r = cli("bake", EXAMPLE, "--instrument", "violin", "--model", violin_model, "-o", out)
    assert r.returncode == 0, r.stderr
    return out


def reported(stderr):
    m = re.search(r"keys (\d+) -> (\d+), channels (\d+) -> (\d+), largest deviation ([\d.]+) degrees and ([\d.e+-]+) m",
                  stderr)
    assert m, stderr
    return [float(x) for x in m.groups()]


@pytest.mark.parametrize("tolerance,interpolation,on", [(0.5, "bezier", "ones"), (0.5, "linear", "ones"),
                                                         (2.0, "bezier", "twos"), (0.1, "linear", "twos")])
def test_reduced_clip_stays_within_the_tolerance(cli, violin_model, dense, tmp_path, tolerance, interpolation, on):
    out = tmp_path / "reduced.glb"
    r = cli("bake", EXAMPLE, "--instrument", "violin", "--model", violin_model, "-o", out,
            "--reduce-keys", tolerance, "--interpolation", interpolation, "--keys-on", on)
    assert r.returncode == 0, r.stderr
    v = validate(out)
    assert v["errors"] == 0 and v["warnings"] == 0, v["messages"]
    worst, reduced = deviation(dense, out)
    before, after, channels_before, channels_after, degrees, metres = reported(r.stderr)
    print(f"{tolerance} degrees, {interpolation}, on {on}: keys {before:.0f} -> {after:.0f}, channels "
          f"{channels_before:.0f} -> {channels_after:.0f}; measured from the file {worst['rotation']:.4f} degrees, "
          f"{worst['translation']:.2e} m (reported {degrees} degrees, {metres} m)")
    if on == "ones":
        assert worst["rotation"] <= tolerance + FLOAT32_DEGREES, worst
        assert worst["translation"] <= 1e-4 + FLOAT32_METRES, worst
        assert worst["rotation"] > tolerance / 4, "the reduction used little of its tolerance: is it reducing?"
    # On twos an odd frame holds no key: what the bake reports is what the file does (this random model's
    # IK turns a bone by up to 160 degrees between frames, which no key on twos can follow).
    assert abs(degrees - worst["rotation"]) <= FLOAT32_DEGREES
    assert abs(metres - worst["translation"]) <= max(FLOAT32_METRES, 5e-3 * metres)  # printed to 3 digits
    # What the report counts is what the file holds (keys per component).
    dense_channels, _ = channels(dense)
    assert channels_before == len(dense_channels) and channels_after == len(reduced)
    assert before == sum(values.size for _, values, _ in dense_channels.values())
    assert after == sum(times.size * values.shape[1] for times, values, _ in reduced.values())
    assert after < 0.8 * before  # a random tiny model jitters: the real models reduce far more (README)
    kind = "CUBICSPLINE" if interpolation == "bezier" else "LINEAR"
    frames = len(next(iter(dense_channels.values()))[0])
    for times, _, got in reduced.values():
        assert got == kind
        keyed = np.rint(times * 24).astype(int)
        assert keyed[0] == 0 and keyed[-1] == frames - 1  # the clip keeps its length
        if on == "twos":
            assert all(k % 2 == 0 for k in keyed[:-1]), keyed


def test_constant_channels_are_dropped_or_kept(cli, violin_model, dense, tmp_path):
    """The violinist's bow and violin hold still in some channels of this take: dropping them is the
    default, --keep-constant keeps every channel."""
    dropped, kept = tmp_path / "dropped.glb", tmp_path / "kept.glb"
    for out, extra in ((dropped, []), (kept, ["--keep-constant"])):
        r = cli("bake", EXAMPLE, "--instrument", "violin", "--model", violin_model, "-o", out, "--reduce-keys", 0.5,
                *extra)
        assert r.returncode == 0, r.stderr
    dense_channels, _ = channels(dense)
    constant = sorted(k for k, (_, values, _) in dense_channels.items() if np.ptp(values, axis=0).max() <= 1e-6)
    assert constant, "no constant channel in the dense bake: the test needs one"
    assert sorted(set(dense_channels) - set(channels(dropped)[0])) == constant
    assert set(channels(kept)[0]) == set(dense_channels)
    assert deviation(dense, dropped)[0]["rotation"] <= 0.5 + FLOAT32_DEGREES


def test_bezier_clip_plays_in_three(cli, violin_model, dense, tmp_path, artifacts):
    out = tmp_path / "violinist_bezier.glb"
    r = cli("bake", EXAMPLE, "--instrument", "violin", "--model", violin_model, "-o", out, "--reduce-keys", 1)
    assert r.returncode == 0, r.stderr
    rep = three_report(out, artifacts / "bake_violinist_bezier_midclip.png")
    dense_rep = three_report(dense)
    assert rep["ok"], rep
    assert rep["clip"] == EXAMPLE.stem and abs(rep["duration"] - dense_rep["duration"]) < 1e-6


@pytest.mark.parametrize("args,message", [
    (["--reduce-keys", "91"], "option --reduce-keys: 91 is outside [0, 90]"),
    (["--reduce-keys", "x"], "option --reduce-keys: 'x' is not a number"),
    (["--interpolation", "linear"], "option --interpolation shapes reduced keys; add --reduce-keys DEGREES"),
    (["--keep-constant"], "option --keep-constant shapes reduced keys; add --reduce-keys DEGREES"),
    (["--reduce-keys", "1", "--interpolation", "step"], "option --interpolation: 'step' is not one of bezier, linear"),
    (["--reduce-keys", "1", "--keys-on", "threes"], "option --keys-on: 'threes' is not one of ones, twos"),
])
def test_key_options_are_refused_in_one_sentence(cli, violin_model, tmp_path, args, message):
    r = cli("bake", EXAMPLE, "--instrument", "violin", "--model", violin_model, "-o", tmp_path / "x.glb", *args)
    assert r.returncode == 1 and r.stderr.strip() == f"a2b: error: {message}", r.stderr
    assert list(tmp_path.iterdir()) == []
