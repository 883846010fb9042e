"""a2b bake end to end with real glTF clients: every GLB written here passes
the Khronos glTF-Validator with 0 errors, and three.js (GLTFLoader) in headless
Chromium loads it, plays its clip and reports the expected duration and bone
count; a mid-clip screenshot is kept in tests/artifacts/. Models are tiny
seeded ones (tests/python/model_tools.py), never shipped ones."""
import base64
import json
import pathlib
import shutil
import subprocess
import sys
import tempfile
import time

import numpy as np
import pytest

sys.path.insert(0, str(pathlib.Path(__file__).parent))
import model_tools  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[2]
WEB = ROOT / "tests" / "web"
EXAMPLE = ROOT / "examples" / "piano_phrase.flac"


def sanitize(name):  # three.js PropertyBinding.sanitizeNodeName
    return "".join(c for c in name.replace(" ", "_") if c not in "[].:/")


def rig_bones(performer):
    return [b["name"] for b in json.load(open(ROOT / "rigs" / f"{performer}.json"))["bones"]]


def validate(path):
    out = subprocess.run(["node", str(WEB / "validate.mjs"), str(path)], capture_output=True, text=True, check=True)
    return json.loads(out.stdout.splitlines()[0])


def three_report(glb, screenshot=None):
    chromium = shutil.which("chromium")
    if not chromium or not (WEB / "node_modules" / "three").exists():
        pytest.fail("chromium and tests/web/node_modules are needed (scripts/dev test installs them)")
    # Chromium may still be writing its profile when killed: cleanup errors are not the test's.
    with tempfile.TemporaryDirectory(ignore_cleanup_errors=True) as tmp:
        tmp = pathlib.Path(tmp)
        report, port_file = tmp / "report.json", tmp / "port"
        server = subprocess.Popen(["node", str(WEB / "serve.mjs"), str(glb), str(report), str(port_file)])
        try:
            for _ in range(200):
                if port_file.exists() and port_file.read_text():
                    break
                time.sleep(0.05)
            port = port_file.read_text()
            browser = subprocess.Popen([chromium, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
                                        "--no-first-run", "--disable-background-networking", "--disable-component-update",
                                        "--disable-sync", "--enable-unsafe-swiftshader", f"--user-data-dir={tmp / 'profile'}",
                                        f"http://127.0.0.1:{port}/index.html?glb=/model"],
                                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            try:
                server.wait(timeout=60)
            finally:
                browser.kill()
                browser.wait()
        finally:
            if server.poll() is None:
                server.kill()
        r = json.loads(report.read_text())
    if screenshot and r.get("png"):
        screenshot.write_bytes(base64.b64decode(r["png"].split(",", 1)[1]))
    return r


@pytest.fixture(scope="module")
def tiny_model(a2b_module, tmp_path_factory):
    path = tmp_path_factory.mktemp("model") / "tiny.safetensors"
    model_tools.write_random_model(path, a2b_module, seed=3, hidden=16, k=5)
    return path


@pytest.mark.parametrize("instrument,performer,fps", [("piano", "pianist", 24), ("violin", "violinist", 29.97)])
def test_bake_glb_passes_validator_and_three(cli, a2b_module, tiny_model, artifacts, tmp_path, instrument, performer,
                                            fps):
    out = tmp_path / f"{performer}.glb"
    kout = tmp_path / "k.npy"
    model = tmp_path / f"{instrument}.safetensors"  # bake refuses a model of another instrument
    model_tools.write_safetensors(model, model_tools.random_tensors(3, 16, 5),
                                  model_tools.metadata(a2b_module, instrument=instrument))
    r = cli("bake", EXAMPLE, "--instrument", instrument, "--model", model, "-o", out, "--fps", fps,
            "--keypoints-out", kout)
    assert r.returncode == 0, r.stderr
    k = np.load(kout)
    assert k.shape[1:] == (50, 2) and np.isfinite(k).all()
    v = validate(out)
    assert v["errors"] == 0, v["messages"]
    rate = 30000 / 1001 if fps == 29.97 else fps
    frames = (k.shape[0] - 1) * rate / 96
    expected = int(np.floor(frames + 1e-9)) / rate
    rep = three_report(out, artifacts / f"bake_{performer}_midclip.png")
    assert rep["ok"], rep
    assert rep["clip"] == EXAMPLE.stem
    assert abs(rep["duration"] - expected) < 1e-4, (rep["duration"], expected)
    bones = rig_bones(performer)
    assert rep["bones"] == len(bones)
    assert sorted(rep["names"]) == sorted(sanitize(b) for b in bones)
    print(f"{performer}: validator {v['errors']} errors {v['warnings']} warnings; three.js duration "
          f"{rep['duration']:.4f} s (expected {expected:.4f}), {rep['bones']} bones, {rep['tracks']} tracks, "
          f"screenshot {'kept' if rep.get('png') else 'NOT RENDERED (no WebGL)'}")


def test_bake_refuses_without_model(tmp_path):
    """Without --model, bake looks for models/piano.safetensors beside the
    working folder and above the program; a copy of the program run from an
    empty folder finds none and must say so."""
    import os
    import shutil
    import subprocess

    from a2b_paths import CLI

    program = tmp_path / "bin" / "a2b"
    program.parent.mkdir()
    shutil.copy2(CLI, program)
    env = {k: v for k, v in os.environ.items() if k != "A2B_ROOT"}
    r = subprocess.run([str(program), "bake", str(EXAMPLE), "--instrument", "piano", "--rig",
                        str(ROOT / "rigs" / "pianist.json"), "-o", str(tmp_path / "x.glb")],
                       capture_output=True, text=True, cwd=tmp_path, env=env)
    assert r.returncode == 1
    assert "--model" in r.stderr and "piano.safetensors" in r.stderr
    assert not (tmp_path / "x.glb").exists()


def test_bake_refuses_non_finite_keypoints(cli, tmp_path):
    k = np.full((1008, 50, 2), 500.0, np.float32)
    k[10, 3, 0] = np.inf
    np.save(tmp_path / "bad.npy", k)
    r = cli("bake", EXAMPLE, "--instrument", "piano", "--keypoints", tmp_path / "bad.npy", "-o", tmp_path / "x.glb")
    assert r.returncode == 1 and "infinite" in r.stderr, r.stderr
    assert list(tmp_path.glob("*x.glb*")) == []


def test_bake_bad_options(cli, tiny_model, tmp_path):
    r = cli("bake", EXAMPLE, "--instrument", "cello", "--model", tiny_model)
    assert r.returncode == 1 and "cello" in r.stderr
    r = cli("bake", EXAMPLE, "--instrument", "piano", "--model", tiny_model, "--fps", "12", "-o", tmp_path / "a.glb")
    assert r.returncode == 1 and "--fps" in r.stderr
    r = cli("bake", EXAMPLE, "--instrument", "piano", "--model", tiny_model, "-o", tmp_path / "a.fbx")
    assert r.returncode == 1 and ".glb" in r.stderr
