"""Model files: every kind of bad file is refused with one sentence naming the
file and the problem, through _a2b and through the CLI (exit 1, no output);
a2b predict writes .npy and OpenPose JSON; a2b model info prints metadata."""
import json
import struct

import numpy as np
import pytest

from audio_tools import tone, write_wav16
from model_tools import metadata, random_tensors, write_random_model, write_safetensors


@pytest.fixture()
def wav(tmp_path):
    return write_wav16(tmp_path / "tone.wav", tone(44100, 1.0, 440.0), 44100)


def _bad(kind, path, a2b_module):
    t = random_tensors(seed=0, hidden=8, k=3)
    meta = metadata(a2b_module)
    if kind == "truncated":
        write_safetensors(path, t, meta)
        data = path.read_bytes()
        path.write_bytes(data[: len(data) - 100])
        return "truncated"
    if kind == "not safetensors":
        path.write_bytes(b"RIFF\x00\x00\x00\x00WAVEfmt " + bytes(64))
        return "not a safetensors file"
    if kind == "garbage header":
        path.write_bytes(struct.pack("<Q", 10) + b"not json!!" + bytes(16))
        return "not a safetensors file"
    if kind == "shapes disagree":
        t["fc.weight"] = np.zeros((3, 9), np.float32)
        write_safetensors(path, t, meta)
        return "tensor 'fc.weight' has shape [3, 9], expected [3, 8]"
    if kind == "missing tensor":
        del t["pca.components"]
        write_safetensors(path, t, meta)
        return "tensor 'pca.components' is missing"
    if kind == "nan weight":
        t["lstm.weight_hh_l0"][5, 2] = np.nan
        write_safetensors(path, t, meta)
        return "tensor 'lstm.weight_hh_l0' has a non-finite value"
    if kind == "unknown version":
        meta["format_version"] = "7"
        write_safetensors(path, t, meta)
        return "model format version '7'"
    if kind == "features differ":
        f = json.loads(meta["features"])
        f["fft_size"] = 1024
        meta["features"] = json.dumps(f)
        write_safetensors(path, t, meta)
        return "fft_size = 1024 but this a2b computes fft_size = 2048"
    if kind == "zero std":
        t["norm.input_std"][3] = 0
        write_safetensors(path, t, meta)
        return "'norm.input_std' has a scale that is not positive"
    raise AssertionError(kind)


KINDS = ["truncated", "not safetensors", "garbage header", "shapes disagree", "missing tensor", "nan weight",
         "unknown version", "features differ", "zero std"]


@pytest.mark.parametrize("kind", KINDS)
def test_bad_model_python(a2b_module, tmp_path, kind):
    path = tmp_path / "bad.safetensors"
    expected = _bad(kind, path, a2b_module)
    with pytest.raises(a2b_module.InvalidInput) as e:
        a2b_module.Model(str(path))
    msg = str(e.value)
    assert msg.startswith(str(path)) and expected in msg, msg
    assert "\n" not in msg


@pytest.mark.parametrize("kind", KINDS)
def test_bad_model_cli(a2b_module, cli, tmp_path, wav, kind):
    path = tmp_path / "bad.safetensors"
    expected = _bad(kind, path, a2b_module)
    out = tmp_path / "out.npy"
    r = cli("predict", wav, "--model", path, "-o", out)
    assert r.returncode == 1, r.stderr
    assert r.stderr.startswith("a2b: error: " + str(path)) and expected in r.stderr, r.stderr
    assert not out.exists()
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".out")], "temporary file left behind"
    r = cli("model", "info", path)
    assert r.returncode == 1 and expected in r.stderr


def test_predict_npy_matches_python(a2b_module, cli, tmp_path, wav):
    model = write_random_model(tmp_path / "m.safetensors", a2b_module, seed=1, hidden=16, k=4)
    out = tmp_path / "k.npy"
    r = cli("predict", wav, "--model", model, "-o", out)
    assert r.returncode == 0, r.stderr
    k = np.load(out)
    samples, rate = a2b_module.load_audio(str(wav))
    want = a2b_module.Model(str(model)).predict(a2b_module.mfcc(samples, rate, normalize=False))
    assert k.shape == want.shape == (96, 50, 2) and k.dtype == np.float32
    assert np.array_equal(k, want)


def test_predict_openpose(a2b_module, cli, tmp_path, wav):
    model = write_random_model(tmp_path / "m.safetensors", a2b_module, seed=1, hidden=16, k=4)
    out = tmp_path / "pose"
    r = cli("predict", wav, "--model", model, "--format", "openpose", "-o", out)
    assert r.returncode == 0, r.stderr
    files = sorted(out.glob("*.json"))
    samples, rate = a2b_module.load_audio(str(wav))
    k = a2b_module.Model(str(model)).predict(a2b_module.mfcc(samples, rate, normalize=False))
    assert len(files) == (len(k) + 3) // 4 == 24  # frames k/24 s inside the 1 s recording
    assert files[0].name == "tone_000000000000_keypoints.json"
    frame = json.loads(files[5].read_text())
    assert frame["version"] == 1.3
    person = frame["people"][0]
    body = np.array(person["pose_keypoints_2d"]).reshape(25, 3)
    right = np.array(person["hand_right_keypoints_2d"]).reshape(21, 3)
    left = np.array(person["hand_left_keypoints_2d"]).reshape(21, 3)
    pose = k[20]  # frame 5 is 96 Hz step 20
    np.testing.assert_allclose(body[:8, :2], pose[:8], atol=1e-3)
    assert (body[:8, 2] == 1).all() and (body[8:] == 0).all()
    np.testing.assert_allclose(right[:, :2], pose[8:29], atol=1e-3)
    np.testing.assert_allclose(left[:, :2], pose[29:50], atol=1e-3)
    assert (right[:, 2] == 1).all() and (left[:, 2] == 1).all()


def test_non_finite_prediction_is_refused(a2b_module, cli, tmp_path, wav):
    # Finite weights whose decoded keypoints overflow float32: the prediction is
    # not finite, so predict refuses and writes nothing.
    t = random_tensors(seed=2, hidden=8, k=3)
    t["norm.output_std"][:] = 3e38
    t["fc.bias"][:] = 10
    path = write_safetensors(tmp_path / "inf.safetensors", t, metadata(a2b_module))
    with pytest.raises(a2b_module.Error, match="not finite"):
        a2b_module.Model(str(path)).predict(np.zeros((10, 28), np.float32))
    out = tmp_path / "k.npy"
    r = cli("predict", wav, "--model", path, "-o", out)
    assert r.returncode == 1 and "not finite" in r.stderr and not out.exists()


def test_model_info(a2b_module, cli, tmp_path):
    model = write_random_model(tmp_path / "m.safetensors", a2b_module, seed=1, hidden=16, k=4, delay=2)
    r = cli("model", "info", model)
    assert r.returncode == 0, r.stderr
    assert "LSTM 28 -> 16 -> Linear 4" in r.stdout
    assert "delay_steps       2" in r.stdout and "instrument        piano" in r.stdout


def test_bad_features_shape(a2b_module, tmp_path):
    model = a2b_module.Model(str(write_random_model(tmp_path / "m.safetensors", a2b_module)))
    with pytest.raises(a2b_module.InvalidInput, match=r"\[T, 28\]"):
        model.predict(np.zeros((10, 27), np.float32))
    with pytest.raises(a2b_module.InvalidInput, match="not finite"):
        model.predict(np.full((10, 28), np.nan, np.float32))
