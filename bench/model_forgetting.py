"""How fast the LSTM state forgets: the basis for the chunk warm-up
(native/model/model.h, kDefaultWarmupSteps). For a warm-up of W steps, a run
started from a zero state W steps early is compared with the true sequential
run; printed is the largest keypoint difference in pixels over many starts.
Models: PyTorch-initialised weights (LSTM 200, k 15) and a model trained by
`a2b train` on a synthetic dataset (LSTM 200), each causal and bidirectional
(whose backward direction warms up from the future side: the run is started
W steps before and ended W steps after the compared span).
Run: A2B_BUILD=build-model /usr/bin/python3 bench/model_forgetting.py"""
import json
import os
import pathlib
import subprocess
import sys
import tempfile

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]
BUILD = pathlib.Path(os.environ.get("A2B_BUILD", ROOT / "build")).resolve()
sys.path.insert(0, str(BUILD / "addon" / "a2b_blender"))
sys.path.insert(0, str(ROOT / "tests" / "python"))
import _a2b  # noqa: E402
from model_tools import random_features, write_random_model  # noqa: E402

WARMUPS = [0, 8, 16, 32, 48, 64, 96, 128, 192, 256, 384]


def measure(model, features, starts, span=64):
    full = model.predict(features, sequential=True)
    out = []
    for w in WARMUPS:
        worst = 0.0
        after = w if model.bidirectional else 8
        for s in starts:
            part = model.predict(features[s - w : s + span + after], sequential=True)[w : w + span]
            worst = max(worst, float(np.abs(part - full[s : s + span]).max()))
        out.append(worst)
    return out


def trained_model(tmp, bidirectional):
    rng = np.random.default_rng(0)
    folder = tmp / ("data_bidirectional" if bidirectional else "data")
    folder.mkdir()
    steps = 40000
    x = np.zeros((steps, 28), np.float32)
    for t in range(1, steps):
        x[t] = 0.9 * x[t - 1] + rng.standard_normal(28)
    ema = np.zeros((steps, 6))
    for t in range(1, steps):
        ema[t] = ema[t - 1] + (x[t, :6] - ema[t - 1]) / 16
    kp = (np.tile([960.0, 540.0], 50) + ema @ rng.normal(0, 20, (6, 100))).astype(np.float32)
    np.save(folder / "a.features.npy", x)
    np.save(folder / "a.keypoints.npy", kp.reshape(steps, 50, 2))
    (folder / "index.json").write_text(json.dumps({"format": "a2b-dataset", "version": 1, "frame_rate": 96,
        "sequences": [{"name": "a", "features": "a.features.npy", "keypoints": "a.keypoints.npy"}]}))
    out = tmp / ("trained_bidirectional.safetensors" if bidirectional else "trained.safetensors")
    subprocess.run([str(BUILD / "a2b"), "train", str(folder), "-o", str(out), "--epochs", "15", "--pca-k", "6",
                    *(["--bidirectional"] if bidirectional else []), "--quiet"], check=True)
    return out, x


if __name__ == "__main__":
    with tempfile.TemporaryDirectory() as d:
        d = pathlib.Path(d)
        feats = random_features(20000, seed=3)
        starts = list(range(1000, 19000, 450))
        rows = {}
        for bidirectional in (False, True):
            kind = "bidir." if bidirectional else "causal"
            random_model = _a2b.Model(str(write_random_model(d / f"r_{kind}.safetensors", _a2b, seed=0, hidden=200,
                                                             k=15, bidirectional=bidirectional)))
            rows[f"random {kind}"] = measure(random_model, feats, starts)
            path, x = trained_model(d, bidirectional)
            rows[f"trained {kind}"] = measure(_a2b.Model(str(path)), x[:20000], starts)
        print("max |zero-state start - sequential| in px after W warm-up steps")
        print("W               " + " ".join(f"{w:>8d}" for w in WARMUPS))
        for name, vals in rows.items():
            print(f"{name:16s}" + " ".join(f"{v:8.1e}" for v in vals))
