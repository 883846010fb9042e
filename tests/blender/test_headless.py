"""headless.py does the whole job without the UI — performer, bake, .blend,
FBX, GLB, a Workbench render — in Debian's `blender -b` and under a Python
with the bpy module; the GLB passes the Khronos validator, the render shows
the performer (not background only) and is kept as an artefact; a failure
exits non-zero with one line and writes no .blend."""
import json
import os
import subprocess
import sys

import numpy as np
import pytest

from a2b_paths import ADDON_STAGE, ARTIFACTS, ROOT
from blender_run import BLENDER, RUNNERS, VENVS, BPY_VERSIONS

sys.path.insert(0, str(ROOT / "tests" / "python"))

HEADLESS = ADDON_STAGE / "headless.py"


def headless_command(runner, *args):
    if runner == "blender-3.4":
        return [BLENDER, "-b", "--factory-startup", "--python-exit-code", "1", "-P", str(HEADLESS), "--", *map(str, args)]
    python = VENVS / f"bpy-{BPY_VERSIONS[runner]}" / "bin" / "python"
    return [str(python), str(HEADLESS), "--", *map(str, args)]


@pytest.fixture(scope="module")
def tiny_model(tmp_path_factory, a2b_module):
    from model_tools import write_random_model

    return write_random_model(tmp_path_factory.mktemp("headless") / "tiny.safetensors", a2b_module, seed=5)


def read_png(path):
    """Pixels of a PNG as [h, w, channels] uint8 (Blender's own writer: 8-bit, no interlace)."""
    import zlib

    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    pos, chunks = 8, {}
    idat = b""
    while pos < len(data):
        length = int.from_bytes(data[pos:pos + 4], "big")
        kind = data[pos + 4:pos + 8]
        body = data[pos + 8:pos + 8 + length]
        if kind == b"IHDR":
            chunks["w"], chunks["h"] = int.from_bytes(body[0:4], "big"), int.from_bytes(body[4:8], "big")
            chunks["depth"], chunks["type"] = body[8], body[9]
        elif kind == b"IDAT":
            idat += body
        pos += 12 + length
    channels = {2: 3, 6: 4, 0: 1, 4: 2}[chunks["type"]]
    assert chunks["depth"] == 8
    raw = zlib.decompress(idat)
    w, h, stride = chunks["w"], chunks["h"], chunks["w"] * channels
    out = np.zeros((h, stride), np.int32)
    prev = np.zeros(stride, np.int32)
    for y in range(h):
        f, line = raw[y * (stride + 1)], np.frombuffer(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)], np.uint8).astype(np.int32)
        if f == 0:
            cur = line
        elif f == 2:
            cur = (line + prev) & 255
        else:  # Sub, Average, Paeth: byte by byte
            cur = np.zeros(stride, np.int32)
            for x in range(stride):
                a = cur[x - channels] if x >= channels else 0
                b, c = prev[x], (prev[x - channels] if x >= channels else 0)
                if f == 1:
                    pred = a
                elif f == 3:
                    pred = (a + b) // 2
                else:
                    p = a + b - c
                    pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                    pred = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
                cur[x] = (line[x] + pred) & 255
        out[y] = cur
        prev = cur
    return out.reshape(h, w, channels).astype(np.uint8)


@pytest.mark.parametrize("runner", RUNNERS)
def test_headless_does_the_whole_job(runner, tmp_path, tiny_model):
    from test_bake import validate

    out = tmp_path / "scene.blend"
    fbx, glb, png = tmp_path / "clip.fbx", tmp_path / "clip.glb", tmp_path / "frame.png"
    proc = subprocess.run(headless_command(runner, "--audio", ROOT / "examples" / "piano_phrase.flac",
                                           "--instrument", "violin", "--model", tiny_model, "--out", out,
                                           "--fbx", fbx, "--glb", glb, "--render", png),
                          capture_output=True, text=True, timeout=900, cwd=tmp_path)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    for path in (out, fbx, glb, png):
        assert path.exists() and path.stat().st_size > 0, path
    assert not list(tmp_path.glob("*a2b-tmp*")) and not list(tmp_path.glob(".*a2b-tmp*"))
    report = validate(glb)
    assert report["errors"] == 0, report["messages"]
    assert report["animations"] == 1
    pixels = read_png(png)[..., :3].astype(np.int32)
    background = np.median(pixels.reshape(-1, 3), axis=0)
    differs = (np.abs(pixels - background).sum(axis=2) > 30).mean()
    assert differs > 0.02, f"only {differs:.1%} of the render differs from the background"
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    (ARTIFACTS / f"headless_violinist_{runner}.png").write_bytes(png.read_bytes())


@pytest.mark.parametrize("runner", ["blender-3.4"])
def test_headless_failure_is_one_line_and_writes_nothing(runner, tmp_path, tiny_model):
    garbage = tmp_path / "noise.wav"
    garbage.write_bytes(b"\x00garbage" * 100)
    out = tmp_path / "scene.blend"
    proc = subprocess.run(headless_command(runner, "--audio", garbage, "--instrument", "piano", "--model", tiny_model,
                                           "--out", out), capture_output=True, text=True, timeout=600, cwd=tmp_path)
    assert proc.returncode != 0
    errors = [line for line in proc.stderr.splitlines() if line.startswith("a2b: error:")]
    assert len(errors) == 1 and "not an audio file a2b can read" in errors[0], proc.stderr[-2000:]
    assert not out.exists()


def test_installed_headless_runs_without_the_name_collision_warning(tmp_path, tiny_model):
    """The headless.py of the add-on installed from the zip (Debian's Blender:
    a legacy add-on in the user's scripts folder) bakes without Blender's
    "found module but without '__addon_enabled__' field" warning."""
    from test_packaging import addon_zip

    user = tmp_path / "user"
    env = {**os.environ, "BLENDER_USER_RESOURCES": str(user), "BLENDER_USER_SCRIPTS": str(user / "scripts")}
    install = subprocess.run([BLENDER, "-b", "--factory-startup", "--python-exit-code", "1", "--python-expr",
                              f"import bpy; bpy.ops.preferences.addon_install(filepath={str(addon_zip())!r})"],
                             capture_output=True, text=True, timeout=600, env=env)
    assert install.returncode == 0, install.stdout[-2000:] + install.stderr[-2000:]
    installed = user / "scripts" / "addons" / "a2b_blender" / "headless.py"
    assert installed.exists()
    out = tmp_path / "scene.blend"
    proc = subprocess.run([BLENDER, "-b", "--factory-startup", "--python-exit-code", "1", "-P", str(installed), "--",
                           "--audio", str(ROOT / "examples" / "piano_phrase.flac"), "--instrument", "piano",
                           "--model", str(tiny_model), "--out", str(out)],
                          capture_output=True, text=True, timeout=900, env=env, cwd=tmp_path)
    output = proc.stdout + proc.stderr
    assert proc.returncode == 0, output[-3000:]
    assert out.exists()
    assert "__addon_enabled__" not in output and "name collision" not in output, output[-3000:]
