"""The feature sets end to end (issue 13): a semitone dataset, a semitone model
trained on it, and that model baked by the CLI and by `_a2b.bake_poses` (the
add-on's path), beside an MFCC-28 model file, which keeps working, and the
shipped piano pair (MFCC-28 and the notes heard by hand); and the sentences
that refuse a wrong set."""
import json
import pathlib

import numpy as np
import pytest

from a2b_paths import ROOT
from model_tools import write_random_model


@pytest.fixture(scope="module")
def semitone_run(tmp_path_factory, cli):
    tmp = tmp_path_factory.mktemp("semitone")
    for seed in (1, 2):
        r = cli("synth", "--instrument", "piano", "--generate", "12", "--seed", seed, "--out", tmp / f"takes/t{seed}",
                "--quiet")
        assert r.returncode == 0, r.stderr
    r = cli("dataset", tmp / "takes", "-o", tmp / "ds", "--features", "semitone", "--quiet")
    assert r.returncode == 0, r.stderr
    r = cli("train", tmp / "ds", "-o", tmp / "semi.safetensors", "--features", "semitone", "--epochs", "2",
            "--hidden", "16", "--pca-k", "4", "--quiet")
    assert r.returncode == 0, r.stderr
    return tmp


def test_semitone_dataset_and_model_record_their_set(semitone_run):
    index = json.loads((semitone_run / "ds/index.json").read_text())
    assert index["features"]["algorithm"] == "semitone-spectrum"
    assert index["features"]["lowest_midi"] == 21 and index["features"]["highest_midi"] == 108
    features = np.load(semitone_run / "ds" / index["sequences"][0]["features"])
    assert features.shape[1] == 90
    header = (semitone_run / "semi.safetensors").read_bytes()
    size = int.from_bytes(header[:8], "little")
    meta = json.loads(header[8:8 + size])["__metadata__"]
    assert meta["feature_set"] == "semitone"
    assert json.loads(meta["features"]) == index["features"]


def test_cli_and_blender_path_bake_a_semitone_an_mfcc_and_a_pair_model(semitone_run, cli, a2b_module):
    audio = semitone_run / "takes/t1/audio.wav"
    mfcc = write_random_model(semitone_run / "mfcc.safetensors", a2b_module, seed=4)
    for name, model in (("semi", semitone_run / "semi.safetensors"), ("mfcc", mfcc),
                        ("pair", ROOT / "models/piano.safetensors")):
        out = semitone_run / f"{name}.glb"
        r = cli("bake", audio, "--instrument", "piano", "--model", model, "-o", out)
        assert r.returncode == 0, r.stderr
        assert out.stat().st_size > 1000
        poses = a2b_module.bake_poses(str(ROOT / "rigs/pianist.json"), [0.0, 0.5, 1.0, 2.0], audio=str(audio),
                                      model=str(model))
        rotations = np.asarray(poses["rotations"])
        assert rotations.shape[0] == 4 and np.isfinite(rotations).all()


def test_a_wrong_feature_set_is_refused_in_one_sentence(semitone_run, cli):
    r = cli("train", semitone_run / "ds", "-o", semitone_run / "x.safetensors", "--features", "mfcc28")
    assert r.returncode == 1
    assert "holds semitone features, not mfcc28" in r.stderr
    assert not (semitone_run / "x.safetensors").exists()
    r = cli("dataset", semitone_run / "takes", "-o", semitone_run / "y", "--features", "chroma")
    assert r.returncode == 1 and "--features: 'chroma' is not one of mfcc28, semitone" in r.stderr
    assert not (semitone_run / "y").exists()
    r = cli("features", semitone_run / "takes/t1/audio.wav", "-o", semitone_run / "f.npy", "--features", "semitone",
            "--instrument", "violin")
    assert r.returncode == 0, r.stderr
    assert np.load(semitone_run / "f.npy").shape[1] == 48
    sidecar = json.loads((semitone_run / "f.npy.json").read_text())
    assert sidecar["features"]["lowest_midi"] == 55
