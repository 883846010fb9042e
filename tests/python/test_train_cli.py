"""a2b train end to end on a small synthetic dataset folder: the checkpoint,
the loss curve (CSV and PNG), the metadata, and the trained model against
torch.nn.LSTM + Linear (≤ 1e-5 in normalised units)."""
import json
import struct
import zlib

import numpy as np
import torch

from model_tools import read_safetensors, torch_network


def write_dataset(folder, a2b_module, seed=0, sequences=3, steps=1200):
    rng = np.random.default_rng(seed)
    folder.mkdir()
    mix = rng.normal(0, 30, (100, 4))
    entries = []
    for s in range(sequences):
        x = np.zeros((steps, 28), np.float32)
        for t in range(1, steps):
            x[t] = 0.8 * x[t - 1] + rng.standard_normal(28)
        ema = np.zeros((steps, 4))
        for t in range(steps):
            ema[t] = (ema[t - 1] if t else 0) + (x[t, :4] - (ema[t - 1] if t else 0)) / 8
        src = np.minimum(np.arange(steps) + 2, steps - 1)
        kp = (np.tile([960.0, 540.0], 50) + ema[src] @ mix.T).astype(np.float32).reshape(steps, 50, 2)
        np.save(folder / f"s{s}.features.npy", x)
        np.save(folder / f"s{s}.keypoints.npy", kp)
        entries.append({"name": f"s{s}", "features": f"s{s}.features.npy", "keypoints": f"s{s}.keypoints.npy",
                        "split": "test" if s == sequences - 1 else "train"})
    index = {"format": "a2b-dataset", "version": 1, "frame_rate": 96, "instrument": "piano",
             "features": a2b_module.feature_options(), "sequences": entries}
    (folder / "index.json").write_text(json.dumps(index))
    return folder


def png_size(path):
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    w, h = struct.unpack(">II", data[16:24])
    idat = data[data.index(b"IDAT") + 4 : data.index(b"IEND") - 8]
    raw = zlib.decompress(idat)  # a valid zlib stream
    assert len(raw) == h * (1 + 3 * w)
    return w, h


def test_train_writes_model_curve_and_matches_torch(a2b_module, cli, tmp_path):
    data = write_dataset(tmp_path / "data", a2b_module)
    model = tmp_path / "m.safetensors"
    r = cli("train", data, "-o", model, "--hidden", 24, "--batch", 10, "--epochs", 6, "--pca-k", 4,
            "--lr", 0.01, "--seed", 3)
    assert r.returncode == 0, r.stderr
    assert "epoch   1" in r.stderr and "px" in r.stderr and "ETA" in r.stderr
    csv = (tmp_path / "m.curve.csv").read_text().splitlines()
    assert csv[0] == "epoch,train_loss,val_loss,train_px,val_px,seconds" and len(csv) == 7
    assert png_size(tmp_path / "m.curve.png") == (800, 480)
    losses = [float(line.split(",")[2]) for line in csv[1:]]
    assert losses[-1] < losses[0]

    tensors, meta = read_safetensors(model)
    assert meta["format_version"] == "1" and meta["delay_steps"] == "2" and meta["pca_k"] == "4"
    assert meta["instrument"] == "piano" and meta["dataset_hash"].startswith("fnv1a64:")
    assert "test_error_px" in meta and "validation_error_px" in meta and meta["training_command"].startswith("a2b train")
    assert int(meta["epoch"]) == 1 + int(np.argmin(losses))
    assert tensors["norm.output_std"].shape == (1,)
    comps = tensors["pca.components"].astype(np.float64)
    np.testing.assert_allclose(comps @ comps.T, np.eye(4), atol=1e-5)

    features = np.load(data / "s2.features.npy")
    x = (features - tensors["norm.input_mean"]) / tensors["norm.input_std"]
    with torch.no_grad():
        want = torch_network(tensors)(torch.from_numpy(x.astype(np.float32))[None])[0].numpy()
    got = a2b_module.Model(str(model)).forward(features, sequential=True)
    assert np.abs(got - want).max() <= 1e-5

    info = cli("model", "info", model)
    assert info.returncode == 0 and "validation_error_px" in info.stdout


def test_train_bad_dataset(cli, tmp_path):
    (tmp_path / "d").mkdir()
    (tmp_path / "d" / "index.json").write_text('{"format": "something else"}')
    r = cli("train", tmp_path / "d", "-o", tmp_path / "m.safetensors")
    assert r.returncode == 1 and "not an a2b dataset index" in r.stderr
    assert not (tmp_path / "m.safetensors").exists()
