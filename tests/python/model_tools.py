"""Generated model fixtures and an independent safetensors reader/writer
(numpy only: the format is an 8-byte length, a JSON header and raw data), so
the model tests never depend on shipped models nor on a2b's own writer."""
import json
import struct

import numpy as np

FEATURE_DIM = 28


def write_safetensors(path, tensors, metadata=None):
    header, blobs, offset = {}, [], 0
    for name in sorted(tensors):
        a = np.ascontiguousarray(tensors[name], dtype="<f4")
        header[name] = {"dtype": "F32", "shape": list(a.shape), "data_offsets": [offset, offset + a.nbytes]}
        blobs.append(a.tobytes())
        offset += a.nbytes
    if metadata is not None:
        header["__metadata__"] = metadata
    text = json.dumps(header).encode()
    text += b" " * ((8 - (len(text) + 8) % 8) % 8)
    with open(path, "wb") as f:
        f.write(struct.pack("<Q", len(text)))
        f.write(text)
        for b in blobs:
            f.write(b)
    return path


def read_safetensors(path):
    data = open(path, "rb").read()
    (n,) = struct.unpack("<Q", data[:8])
    header = json.loads(data[8 : 8 + n])
    meta = header.pop("__metadata__", {})
    base = 8 + n
    tensors = {}
    for name, h in header.items():
        b, e = h["data_offsets"]
        tensors[name] = np.frombuffer(data[base + b : base + e], dtype="<f4").reshape(h["shape"]).copy()
    return tensors, meta


def random_tensors(seed=0, hidden=16, k=5, weight_scale=None, shared_std=False, bidirectional=False):
    """Tensors of a model with PyTorch's initialisation U(-1/sqrt(H), 1/sqrt(H));
    bidirectional adds the *_reverse LSTM tensors and fc.weight reads 2H."""
    rng = np.random.default_rng(seed)
    a = weight_scale if weight_scale is not None else 1 / np.sqrt(hidden)
    u = lambda *shape: rng.uniform(-a, a, size=shape).astype(np.float32)
    comps, _ = np.linalg.qr(rng.standard_normal((100, k)))
    lstm = {}
    for suffix in ("", "_reverse") if bidirectional else ("",):
        lstm.update({
            f"lstm.weight_ih_l0{suffix}": u(4 * hidden, FEATURE_DIM),
            f"lstm.weight_hh_l0{suffix}": u(4 * hidden, hidden),
            f"lstm.bias_ih_l0{suffix}": u(4 * hidden),
            f"lstm.bias_hh_l0{suffix}": u(4 * hidden),
        })
    t = {
        **lstm,
        "fc.weight": u(k, 2 * hidden if bidirectional else hidden),
        "fc.bias": u(k),
        "pca.mean": np.tile([960.0, 540.0], 50).astype(np.float32) + rng.normal(0, 50, 100).astype(np.float32),
        "pca.components": comps.T.astype(np.float32),
        "norm.input_mean": rng.normal(0, 3, FEATURE_DIM).astype(np.float32),
        "norm.input_std": rng.uniform(0.5, 4, FEATURE_DIM).astype(np.float32),
        "norm.output_mean": rng.normal(0, 10, k).astype(np.float32),
        "norm.output_std": (np.array([40.0]) if shared_std else rng.uniform(10, 80, k)).astype(np.float32),
    }
    return t


def metadata(a2b_module, delay=2, **extra):
    m = {
        "format": "a2b-model",
        "format_version": "1",
        "instrument": "piano",
        "features": json.dumps(a2b_module.feature_options()),
        "delay_steps": str(delay),
    }
    m.update(extra)
    return m


def write_random_model(path, a2b_module, seed=0, hidden=16, k=5, delay=2, bidirectional=False, **kw):
    extra = {"bidirectional": "true"} if bidirectional else {}
    write_safetensors(path, random_tensors(seed, hidden, k, bidirectional=bidirectional, **kw),
                      metadata(a2b_module, delay, **extra))
    return path


def random_features(T, seed=1):
    """Feature-like input: smooth random walks around a fixed mean, [T, 28]."""
    rng = np.random.default_rng(seed)
    steps = rng.standard_normal((T, FEATURE_DIM)).astype(np.float32)
    walk = np.cumsum(steps, axis=0) * 0.2
    walk -= np.convolve(walk[:, 0], np.ones(1), "same")[:, None] * 0
    return (rng.normal(0, 3, FEATURE_DIM) + np.sin(walk) * 3 + rng.standard_normal((T, FEATURE_DIM))).astype(np.float32)


def torch_network(tensors):
    """torch.nn.LSTM + torch.nn.Linear with the file's tensors via load_state_dict
    (bidirectional when they hold the *_reverse tensors)."""
    import torch

    hidden = tensors["lstm.weight_hh_l0"].shape[1]
    inputs = tensors["lstm.weight_ih_l0"].shape[1]
    k = tensors["fc.weight"].shape[0]
    bidirectional = "lstm.weight_ih_l0_reverse" in tensors

    class Net(torch.nn.Module):
        def __init__(self):
            super().__init__()
            self.lstm = torch.nn.LSTM(inputs, hidden, batch_first=True, bidirectional=bidirectional)
            self.fc = torch.nn.Linear(2 * hidden if bidirectional else hidden, k)

        def forward(self, x):
            return self.fc(self.lstm(x)[0])

    net = Net()
    state = {n: torch.from_numpy(v) for n, v in tensors.items() if n.startswith(("lstm.", "fc."))}
    net.load_state_dict(state, strict=True)
    return net


def decode_numpy(y, tensors, delay):
    """Normalised outputs [T, k] -> keypoints [T, 50, 2] as DESIGN.md defines it."""
    T = y.shape[0]
    coeffs = y.astype(np.float64) * tensors["norm.output_std"] + tensors["norm.output_mean"]
    src = np.minimum(np.arange(T) + delay, T - 1)
    kp = coeffs[src] @ tensors["pca.components"].astype(np.float64) + tensors["pca.mean"]
    return kp.reshape(T, 50, 2)
