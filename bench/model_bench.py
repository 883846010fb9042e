"""Side-by-side speed of a2b and PyTorch (CPU) on the same weights, one run:
  inference steps/s at one and two threads (paper size: LSTM 200, k = 15);
  training seconds per epoch, batch 100, sequence length 60, Adam, clipping;
  each for the causal LSTM and beside it the bidirectional one (issue 13).
Run: A2B_BUILD=build-model /usr/bin/python3 bench/model_bench.py"""
import json
import os
import pathlib
import subprocess
import sys
import tempfile
import time

import numpy as np
import torch

ROOT = pathlib.Path(__file__).resolve().parents[1]
BUILD = pathlib.Path(os.environ.get("A2B_BUILD", ROOT / "build")).resolve()
sys.path.insert(0, str(BUILD / "addon" / "a2b_blender"))
sys.path.insert(0, str(ROOT / "tests" / "python"))
import _a2b  # noqa: E402
from model_tools import random_features, read_safetensors, torch_network, write_random_model  # noqa: E402


def best_of(f, n=3):
    times = []
    for _ in range(n):
        t0 = time.perf_counter()
        f()
        times.append(time.perf_counter() - t0)
    return min(times)


def inference(tmp, bidirectional):
    name = "bidirectional" if bidirectional else "causal"
    path = write_random_model(tmp / f"bench_{name}.safetensors", _a2b, seed=0, hidden=200, k=15,
                              bidirectional=bidirectional)
    tensors, _ = read_safetensors(path)
    model = _a2b.Model(str(path))
    net = torch_network(tensors).eval()
    long = random_features(96 * 3600)  # one hour
    short = long[: 96 * 120]            # two minutes for PyTorch, which is slower
    print(f"inference ({name} LSTM 200, k 15), steps per second:")
    for threads in (1, 2):
        torch.set_num_threads(threads)
        x = torch.from_numpy(((short - tensors["norm.input_mean"]) / tensors["norm.input_std"]).astype(np.float32))[None]
        with torch.no_grad():
            net(x[:, :1000])
            t_torch = best_of(lambda: net(x), 2)
        model.forward(long[:20000], threads=threads)
        t_a2b = best_of(lambda: model.forward(long, threads=threads), 2)
        a, p = len(long) / t_a2b, len(short) / t_torch
        print(f"  threads {threads}: a2b {a:10.0f}  ({a / 96:6.0f}x real time)   PyTorch {p:9.0f}   a2b/PyTorch {a / p:5.1f}x")
    seq = best_of(lambda: model.forward(long[:20000], sequential=True), 1)
    print(f"  a2b sequential (one chunk, matrix-vector steps): {20000 / seq:.0f} steps/s")


def training(tmp, bidirectional, chunks=2500, seq=60, batch=100):
    name = "bidirectional" if bidirectional else "causal"
    rng = np.random.default_rng(0)
    folder = tmp / f"data_{name}"
    folder.mkdir()
    steps = chunks * seq
    x = rng.standard_normal((steps, 28)).astype(np.float32)
    kp = (np.tile([960.0, 540.0], 50) + rng.normal(0, 20, (steps, 100))).astype(np.float32).reshape(steps, 50, 2)
    np.save(folder / "a.features.npy", x)
    np.save(folder / "a.keypoints.npy", kp)
    (folder / "index.json").write_text(json.dumps({"format": "a2b-dataset", "version": 1, "frame_rate": 96,
        "sequences": [{"name": "a", "features": "a.features.npy", "keypoints": "a.keypoints.npy"}]}))
    out = tmp / f"t_{name}.safetensors"
    subprocess.run([str(BUILD / "a2b"), "train", str(folder), "-o", str(out), "--epochs", "3", "--pca-k", "15",
                    "--delay-ms", "24", *(["--bidirectional"] if bidirectional else []), "--quiet"], check=True)
    rows = (tmp / f"t_{name}.curve.csv").read_text().splitlines()[1:]
    a2b_epoch = min(float(r.split(",")[-1]) for r in rows)

    torch.set_num_threads(1)
    n_train, n_val = chunks - round(chunks * 0.2), round(chunks * 0.2)
    net = torch_network(read_safetensors(out)[0])
    net.train()
    drop = torch.nn.Dropout(0.1)
    opt = torch.optim.Adam(net.parameters(), lr=1e-3)
    X = torch.randn(n_train, seq, 28)
    Y = torch.randn(n_train, seq, 15)
    XV = torch.randn(n_val, seq, 28)
    mask = torch.ones(1, seq, 1)
    mask[:, :2] = 0

    def epoch():
        perm = torch.randperm(n_train)
        for i in range(0, n_train, batch):
            idx = perm[i : i + batch]
            opt.zero_grad()
            h = drop(net.lstm(X[idx])[0])
            loss = (((net.fc(h) - Y[idx]) ** 2) * mask).sum() / (mask.sum() * len(idx) * 15)
            loss.backward()
            torch.nn.utils.clip_grad_norm_(net.parameters(), 5.0)
            opt.step()
        with torch.no_grad():
            for i in range(0, n_val, batch):
                net(XV[i : i + batch])

    torch_epoch = best_of(epoch, 2)
    threads = "a2b's two directions on two threads, PyTorch one" if bidirectional else "one thread"
    print(f"training epoch ({n_train} train + {n_val} validation chunks of {seq}, batch {batch}, {name} LSTM 200, "
          f"k 15, {threads}):")
    print(f"  a2b {a2b_epoch:.3f} s   PyTorch {torch_epoch:.3f} s   PyTorch/a2b {torch_epoch / a2b_epoch:.2f}x")


if __name__ == "__main__":
    print(f"torch {torch.__version__}, {os.cpu_count()} cpus")
    with tempfile.TemporaryDirectory() as d:
        for bidirectional in (False, True):
            inference(pathlib.Path(d), bidirectional)
        for bidirectional in (False, True):
            training(pathlib.Path(d), bidirectional)
