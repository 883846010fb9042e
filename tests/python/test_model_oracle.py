"""The network against PyTorch (the independent oracle): torch.nn.LSTM +
torch.nn.Linear loaded by load_state_dict with the tensors parsed straight
from the safetensors file. Tolerances: forward ≤ 1e-5 in normalised units,
gradients ≤ 1e-4 relative per tensor, chunked vs sequential ≤ 1e-3 px."""
import numpy as np
import pytest
import torch

from model_tools import decode_numpy, random_features, read_safetensors, torch_network, write_random_model

torch.set_num_threads(1)


def torch_forward(tensors, features):
    x = (features - tensors["norm.input_mean"]) / tensors["norm.input_std"]
    with torch.no_grad():
        return torch_network(tensors)(torch.from_numpy(x.astype(np.float32))[None])[0].numpy()


def first_difference(a, b, tol):
    bad = np.argwhere(np.abs(a - b) > tol)
    return f"first differing row {bad[0][0]}: {a[bad[0][0]]} vs {b[bad[0][0]]}" if len(bad) else ""


@pytest.mark.parametrize("hidden,k,seed", [(200, 15, 0), (37, 7, 1), (8, 1, 2)])
def test_forward_matches_torch(a2b_module, tmp_path, hidden, k, seed):
    path = write_random_model(tmp_path / "m.safetensors", a2b_module, seed=seed, hidden=hidden, k=k)
    tensors, _ = read_safetensors(path)
    features = random_features(700, seed=seed)
    want = torch_forward(tensors, features)
    model = a2b_module.Model(str(path))
    for sequential in (True, False):
        got = model.forward(features, sequential=sequential, warmup=700)
        err = np.abs(got - want).max()
        assert err <= 1e-5, f"max abs error {err:.3g} > 1e-5; " + first_difference(got, want, 1e-5)


def test_predict_is_pca_inverse_of_delayed_output(a2b_module, tmp_path):
    path = write_random_model(tmp_path / "m.safetensors", a2b_module, seed=3, hidden=24, k=6, delay=3)
    tensors, meta = read_safetensors(path)
    features = random_features(300, seed=4)
    want = decode_numpy(torch_forward(tensors, features), tensors, int(meta["delay_steps"]))
    got = a2b_module.Model(str(path)).predict(features)
    assert got.shape == (300, 50, 2) and got.dtype == np.float32
    # 1e-5 normalised × std ≤ 80 px per coefficient, k = 6 coefficients.
    err = np.abs(got - want).max()
    assert err <= 5e-3, f"max abs error {err:.3g} px"


def test_shared_output_std(a2b_module, tmp_path):
    path = write_random_model(tmp_path / "m.safetensors", a2b_module, seed=5, hidden=12, k=4, shared_std=True)
    tensors, _ = read_safetensors(path)
    assert tensors["norm.output_std"].shape == (1,)
    features = random_features(100, seed=6)
    want = decode_numpy(torch_forward(tensors, features), tensors, 2)
    assert np.abs(a2b_module.Model(str(path)).predict(features) - want).max() <= 5e-3


@pytest.mark.parametrize("threads", [1, 2])
def test_chunked_equals_sequential(a2b_module, tmp_path, threads):
    path = write_random_model(tmp_path / "m.safetensors", a2b_module, seed=7, hidden=200, k=15)
    model = a2b_module.Model(str(path))
    features = random_features(96 * 120, seed=8)  # two minutes: 7 chunks with the default warm-up
    seq = model.predict(features, sequential=True)
    chunked = model.predict(features, threads=threads)
    err = np.abs(seq - chunked).max()
    assert err <= 1e-3, f"chunked differs from sequential by {err:.3g} px"
    # A too-short warm-up must show: the test can fail.
    assert np.abs(model.predict(features, threads=threads, warmup=0) - seq).max() > 1e-3


@pytest.mark.parametrize("bidirectional", [False, True], ids=["causal", "bidirectional"])
def test_gradients_match_torch_autograd(a2b_module, bidirectional):
    """Both directions' tensors and the output layer reading [h_fwd ; h_bwd]
    against torch.nn.LSTM(bidirectional=True) when bidirectional."""
    rng = np.random.default_rng(11)
    B, T, I, H, K = 6, 17, 28, 32, 5
    a = 1 / np.sqrt(H)
    w = {}
    for suffix in ("", "_reverse") if bidirectional else ("",):
        w[f"lstm.weight_ih_l0{suffix}"] = rng.uniform(-a, a, (4 * H, I))
        w[f"lstm.weight_hh_l0{suffix}"] = rng.uniform(-a, a, (4 * H, H))
        w[f"lstm.bias_ih_l0{suffix}"] = rng.uniform(-a, a, 4 * H)
        w[f"lstm.bias_hh_l0{suffix}"] = rng.uniform(-a, a, 4 * H)
    w["fc.weight"] = rng.uniform(-a, a, (K, 2 * H if bidirectional else H))
    w["fc.bias"] = rng.uniform(-a, a, K)
    w = {n: v.astype(np.float32) for n, v in w.items()}
    x = rng.standard_normal((B, T, I)).astype(np.float32)
    target = rng.standard_normal((B, T, K)).astype(np.float32)
    mask = np.ones((B, T), np.float32)
    mask[:, :3] = 0  # the delayed steps, as in training
    loss, grads = a2b_module.lstm_loss_and_grads(w, x, target, mask)
    assert sorted(grads) == sorted(w)

    tensors = dict(w)
    net = torch_network(tensors).double()
    y = net(torch.from_numpy(x).double())
    m = torch.from_numpy(mask).double()[..., None]
    ref = (((y - torch.from_numpy(target).double()) ** 2) * m).sum() / (m.sum() * K)
    ref.backward()
    assert abs(loss - ref.item()) <= 1e-5 * abs(ref.item())
    params = dict(net.named_parameters())
    for name, g in grads.items():
        want = params[name].grad.numpy()
        rel = np.linalg.norm(g - want) / np.linalg.norm(want)
        assert rel <= 1e-4, f"{name}: relative error {rel:.3g}"
