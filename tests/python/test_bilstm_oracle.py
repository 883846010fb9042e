"""The bidirectional LSTM against PyTorch (the independent oracle):
torch.nn.LSTM(bidirectional=True) + Linear(2H, k) loaded by load_state_dict
from the file's tensors; a2b train --bidirectional end to end. The training
pass against torch autograd is test_model_oracle.py's (both networks).
Tolerances as there."""
import numpy as np
import pytest

from model_tools import random_features, read_safetensors, write_random_model
from test_model_oracle import first_difference, torch_forward
from test_train_cli import write_dataset


@pytest.mark.parametrize("hidden,k,seed", [(200, 15, 0), (37, 7, 1), (8, 1, 2)])
def test_forward_matches_torch(a2b_module, tmp_path, hidden, k, seed):
    path = write_random_model(tmp_path / "m.safetensors", a2b_module, seed=seed, hidden=hidden, k=k,
                              bidirectional=True)
    tensors, _ = read_safetensors(path)
    features = random_features(700, seed=seed)
    want = torch_forward(tensors, features)
    model = a2b_module.Model(str(path))
    assert model.bidirectional
    for sequential, threads in ((True, 1), (False, 1), (False, 2), (False, 3)):
        got = model.forward(features, threads=threads, sequential=sequential, warmup=700)
        err = np.abs(got - want).max()
        assert err <= 1e-5, f"threads {threads}: max abs error {err:.3g} > 1e-5; " + first_difference(got, want, 1e-5)


@pytest.mark.parametrize("threads", [1, 2])
def test_chunked_equals_sequential(a2b_module, tmp_path, threads):
    """The default warm-up serves the backward direction too (it warms up
    from the future side of each chunk)."""
    path = write_random_model(tmp_path / "m.safetensors", a2b_module, seed=7, hidden=200, k=15, bidirectional=True)
    model = a2b_module.Model(str(path))
    features = random_features(96 * 120, seed=8)
    seq = model.predict(features, sequential=True)
    err = np.abs(seq - model.predict(features, threads=threads)).max()
    assert err <= 1e-3, f"chunked differs from sequential by {err:.3g} px"
    assert np.abs(model.predict(features, threads=threads, warmup=0) - seq).max() > 1e-3


def test_train_bidirectional_matches_torch_and_says_so(a2b_module, cli, tmp_path):
    data = write_dataset(tmp_path / "data", a2b_module)
    model = tmp_path / "m.safetensors"
    r = cli("train", data, "-o", model, "--bidirectional", "--hidden", 16, "--batch", 10, "--epochs", 4,
            "--pca-k", 4, "--lr", 0.01, "--seed", 3)
    assert r.returncode == 0, r.stderr
    assert "bidirectional LSTM" in r.stderr
    losses = [float(line.split(",")[2]) for line in (tmp_path / "m.curve.csv").read_text().splitlines()[1:]]
    assert len(losses) == 4 and losses[-1] < losses[0]
    tensors, meta = read_safetensors(model)
    assert meta["bidirectional"] == "true" and meta["delay_steps"] == "0"
    assert tensors["fc.weight"].shape == (4, 32) and tensors["lstm.weight_hh_l0_reverse"].shape == (64, 16)

    features = np.load(data / "s2.features.npy")
    got = a2b_module.Model(str(model)).forward(features, sequential=True)
    assert np.abs(got - torch_forward(tensors, features)).max() <= 1e-5

    info = cli("model", "info", model)
    assert info.returncode == 0 and "bidirectional LSTM 28 -> 2 x 16 -> Linear 4" in info.stdout

    # An explicit delay still applies; the causal default stays 24 ms = 2 steps.
    r = cli("train", data, "-o", tmp_path / "d.safetensors", "--bidirectional", "--delay-ms", 50, "--hidden", 8,
            "--batch", 10, "--epochs", 1, "--pca-k", 4, "--quiet")
    assert r.returncode == 0, r.stderr
    assert read_safetensors(tmp_path / "d.safetensors")[1]["delay_steps"] == "5"
    r = cli("train", data, "-o", tmp_path / "c.safetensors", "--hidden", 8, "--batch", 10, "--epochs", 1,
            "--pca-k", 4, "--quiet")
    assert r.returncode == 0, r.stderr
    causal_tensors, causal_meta = read_safetensors(tmp_path / "c.safetensors")
    assert causal_meta["delay_steps"] == "2" and "bidirectional" not in causal_meta
    assert not any(name.endswith("_reverse") for name in causal_tensors)


def test_bidirectional_record_mismatch_is_refused(a2b_module, tmp_path):
    from model_tools import metadata, random_tensors, write_safetensors

    path = write_safetensors(tmp_path / "m.safetensors", random_tensors(1, bidirectional=True), metadata(a2b_module))
    with pytest.raises(a2b_module.InvalidInput, match="m.safetensors: has the tensors of a backward LSTM"):
        a2b_module.Model(str(path))


def test_bake_and_predict_with_a_bidirectional_model(a2b_module, cli, tmp_path):
    """A bidirectional model file bakes and predicts like a causal one."""
    from a2b_paths import ROOT

    example = ROOT / "examples" / "piano_phrase.flac"
    model = write_random_model(tmp_path / "m.safetensors", a2b_module, seed=4, hidden=16, k=5, delay=0,
                               bidirectional=True)
    r = cli("bake", example, "--instrument", "piano", "--model", model, "-o", tmp_path / "b.glb", "--keypoints-out",
            tmp_path / "k.npy")
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "b.glb").stat().st_size > 0
    r = cli("predict", example, "--model", model, "-o", tmp_path / "p.npy", "--threads", 2)
    assert r.returncode == 0, r.stderr
    predicted = np.load(tmp_path / "p.npy")
    assert predicted.shape[1:] == (50, 2) and np.isfinite(predicted).all()
    # The backward direction makes early poses depend on later sound.
    loaded = a2b_module.Model(str(model))
    x = random_features(400, seed=9)
    changed = x.copy()
    changed[300:] += 2
    assert np.abs(loaded.predict(x)[280:300] - loaded.predict(changed)[280:300]).max() > 1e-3
