"""_a2b.hear_notes (native/features/heard_notes.h) against its numpy oracle: the
activations of scripts/nmf_probe.py's warm_activations (float64, the same
equations), then the notes and hands that nmf_probe.sounding,
feature_probe.key_runs and feature_probe.hands_in_context give them, and
feature_probe.piano_roll by hand: the features a piano model that hears notes
reads. The sound is the bundled piano phrase played by the synthetic pianist.
Then the pair (a2b model pair, model/model.h "A pair"): made from an MFCC-28
model and a notes-by-hand model trained on the phrase's score, it predicts the
mean of the two and bakes; the wrong parts are refused in one sentence."""
import json
import wave

import numpy as np
import pytest

from a2b_paths import ROOT
from model_tools import read_safetensors

from test_feature_probe import nmf, phrase_dataset, probe, probe_cli


def write_wav(path, x, rate=44100):
    with wave.open(str(path), "wb") as w:
        w.setnchannels(1), w.setsampwidth(2), w.setframerate(rate)
        w.writeframes(np.clip(x * 32767, -32768, 32767).astype("<i2").tobytes())


@pytest.fixture(scope="module")
def phrase(cli, tmp_path_factory):
    take, data = phrase_dataset(cli, tmp_path_factory.mktemp("heard"), "--seed", "5")
    seq = json.loads((data / "index.json").read_text())["sequences"][0]
    return take, np.load(data / seq["features"])


def test_the_core_hears_what_its_oracle_hears(a2b_module, phrase):
    _, features = phrase
    W = nmf.harmonic_templates()
    activations, notes, roll = a2b_module.hear_notes(features, W)
    reference = nmf.warm_activations(features, W)
    assert activations.shape == reference.shape == (len(features), W.shape[1])
    # float32 against float64: each activation within 1e-3 of its own size plus 1e-4 of the largest
    assert np.all(np.abs(activations - reference) <= 1e-3 * np.abs(reference) + 1e-4 * reference.max())

    runs = probe.key_runs(nmf.heard_keys(reference, W))
    heard = probe.hands_in_context([n for n in runs if n[2] not in nmf.IGNORED_KEYS])
    assert len(heard) >= 10 and {h for *_, h in heard} == {0, 1}, "the phrase should be heard in both hands"
    assert sorted((a / probe.RATE, b / probe.RATE, p, 76, h) for a, b, p, h in notes) == sorted(heard)
    assert np.array_equal(roll, probe.piano_roll(heard, len(features), by_hand=True))


def test_noise_as_loud_as_music_is_heard_as_no_notes(cli, a2b_module, phrase, tmp_path):
    # The shipped pair's key templates (learnt from the training takes): white and pink noise at the
    # loudness every input is normalised to are heard as (nearly) no notes, the phrase as its notes.
    tensors, _ = read_safetensors(ROOT / "models/piano.safetensors")
    W = tensors["listener.key_templates"]
    rng = np.random.default_rng(3)
    white = rng.standard_normal(10 * 44100)
    spectrum = np.fft.rfft(white)
    spectrum[1:] /= np.sqrt(np.arange(1, len(spectrum)))  # power falling as 1/f
    pink = np.fft.irfft(spectrum, len(white))
    for name, x in (("white", white), ("pink", pink)):
        write_wav(tmp_path / f"{name}.wav", 0.1 * x / np.sqrt(np.mean(x ** 2)))
        r = cli("features", tmp_path / f"{name}.wav", "-o", tmp_path / f"{name}.npy", "--features", "semitone",
                "--instrument", "piano")
        assert r.returncode == 0, r.stderr
        _, notes, _ = a2b_module.hear_notes(np.load(tmp_path / f"{name}.npy"), W)
        assert len(notes) <= 10, f"{name} noise heard as {len(notes)} notes in 10 s"
    _, features = phrase
    _, notes, _ = a2b_module.hear_notes(features, W)
    assert len(notes) >= 20


def test_a_silent_key_comes_in_and_stray_notes_do_not_move_the_hands(a2b_module):
    # Templates: key k sounds in band k alone (88 keys, no noise component). A quiet floor, then
    # from step 40 a low chord (MIDI 36, 43, 48) and a high melody note (84), and at step 60 one
    # stray high note (100) for 6 steps.
    W = np.eye(88, dtype=np.float32) + 1e-3
    magnitude = np.full((120, 88), 1.0)
    for pitch, (a, b) in {36: (40, 120), 43: (40, 120), 48: (40, 120), 84: (40, 120), 100: (60, 66)}.items():
        magnitude[a:b, pitch - 21] = 1000.0
    features = np.log1p(magnitude ** 2).astype(np.float32)  # S = ln(1 + |v|²)
    _, notes, roll = a2b_module.hear_notes(features, W)
    by_pitch = {p: (a, b, h) for a, b, p, h in notes}
    assert set(by_pitch) == {36, 43, 48, 84, 100}
    assert all(abs(by_pitch[p][0] - 40) <= 2 for p in (36, 43, 48, 84))  # warm-started, yet on time
    assert [by_pitch[p][2] for p in (36, 43, 48)] == [1, 1, 1] and by_pitch[84][2] == 0 and by_pitch[100][2] == 0
    assert roll.shape == (120, 90) and roll[50, 88 // 2 + (36 - 21) // 2] > 0 and roll[50, (84 - 21) // 2] > 0


def test_the_keys_the_hearing_ignores_are_not_heard(a2b_module):
    # Key templates as above; A0 (21) and C8 (108), keys the hearing ignores by default, sound beside
    # C4 (60): heard only when no key is ignored. A list out of order is refused.
    W = np.eye(88, dtype=np.float32) + 1e-3
    magnitude = np.full((100, 88), 1.0)
    for pitch in (21, 60, 108):
        magnitude[20:80, pitch - 21] = 1000.0
    features = np.log1p(magnitude ** 2).astype(np.float32)
    assert {p for _, _, p, _ in a2b_module.hear_notes(features, W)[1]} == {60}
    assert {p for _, _, p, _ in a2b_module.hear_notes(features, W, ignored_keys=[])[1]} == {21, 60, 108}
    with pytest.raises(a2b_module.InvalidInput, match="ignored_keys must be MIDI numbers 0..127 in increasing order"):
        a2b_module.hear_notes(features, W, ignored_keys=[60, 21])


def test_bad_templates_are_refused_in_one_sentence(a2b_module):
    features = np.zeros((10, 90), np.float32)
    with pytest.raises(a2b_module.InvalidInput, match="bands <= components <= 96"):
        a2b_module.hear_notes(features, np.ones((88, 40), np.float32))
    with pytest.raises(a2b_module.InvalidInput, match="finite and >= 0"):
        a2b_module.hear_notes(features, -np.ones((88, 92), np.float32))
    with pytest.raises(a2b_module.InvalidInput, match="narrower"):
        a2b_module.hear_notes(np.zeros((10, 50), np.float32), np.ones((88, 92), np.float32))


@pytest.fixture(scope="module")
def pair_parts(cli, a2b_module, phrase, tmp_path_factory):
    """An MFCC-28 piano model, a notes-by-hand model trained on the phrase's score, and key templates."""
    from model_tools import write_random_model

    tmp = tmp_path_factory.mktemp("pair")
    take, _ = phrase
    data = tmp / "data"
    r = cli("dataset", take, "-o", data, "--features", "semitone", "--quiet")
    assert r.returncode == 0, r.stderr
    r = probe_cli("hands", data, tmp / "notes-data")
    assert r.returncode == 0, r.stderr
    assert json.loads((tmp / "notes-data/index.json").read_text())["features"]["algorithm"] == "notes-by-hand"
    r = cli("train", tmp / "notes-data", "-o", tmp / "notes.safetensors", "--features", "notes-by-hand",
            "--epochs", "1", "--hidden", "8", "--pca-k", "4", "--quiet")
    assert r.returncode == 0, r.stderr
    np.save(tmp / "templates.npy", nmf.harmonic_templates())
    return tmp, take, write_random_model(tmp / "mfcc.safetensors", a2b_module, seed=2)


def test_a_pair_bakes_and_predicts_the_mean_of_its_networks(cli, a2b_module, pair_parts):
    tmp, take, mfcc = pair_parts
    r = cli("model", "pair", mfcc, tmp / "notes.safetensors", "--key-templates", tmp / "templates.npy",
            "-o", tmp / "pair.safetensors")
    assert r.returncode == 0, r.stderr
    info = cli("model", "info", tmp / "pair.safetensors")
    assert "listener" in info.stdout and "88 keys x 92 components" in info.stdout
    pair = a2b_module.Model(str(tmp / "pair.safetensors"))
    r = cli("features", take / "audio.wav", "-o", tmp / "rows.npy", "--features", "mfcc28+semitone",
            "--instrument", "piano")
    assert r.returncode == 0, r.stderr
    rows = np.load(tmp / "rows.npy")
    _, _, roll = a2b_module.hear_notes(rows[:, 28:], nmf.harmonic_templates())
    alone = a2b_module.Model(str(mfcc)).predict(np.ascontiguousarray(rows[:, :28]))
    notes = a2b_module.Model(str(tmp / "notes.safetensors")).predict(roll)
    assert np.allclose(pair.predict(rows), (alone + notes) / 2, atol=1e-3)
    r = cli("bake", take / "audio.wav", "--instrument", "piano", "--model", tmp / "pair.safetensors",
            "-o", tmp / "pair.glb")
    assert r.returncode == 0, r.stderr
    assert (tmp / "pair.glb").stat().st_size > 1000


def test_a_pair_hears_with_the_keys_it_is_told_to_ignore(cli, pair_parts):
    # By default the hearing's own list (features/heard_notes.h); --ignore-keys sets another, in any
    # order, or none; a bad list is refused in one sentence naming the option, and nothing is written.
    tmp, _, mfcc = pair_parts
    parts = (mfcc, tmp / "notes.safetensors", "--key-templates", tmp / "templates.npy")

    def hearing(out):
        line = next(l for l in cli("model", "info", out).stdout.splitlines() if l.startswith("hearing"))
        return json.loads(line.split(None, 1)[1]).get("ignored_keys", [])

    for flags, keys in (((), [21, 22, 23, 24, 25, 27, 28, 30, 103, 107, 108]),
                        (("--ignore-keys", "108,21,21"), [21, 108]), (("--ignore-keys", "none"), [])):
        out = tmp / "keys.safetensors"
        r = cli("model", "pair", *parts, *flags, "-o", out)
        assert r.returncode == 0, r.stderr
        assert hearing(out) == keys
        out.unlink()
    for bad in ("200", "21,,22", "C8", ""):
        r = cli("model", "pair", *parts, "--ignore-keys", bad, "-o", tmp / "bad.safetensors")
        assert r.returncode == 1 and "--ignore-keys" in r.stderr and r.stderr.count("\n") == 1, r.stderr
        assert not (tmp / "bad.safetensors").exists()


def test_a_pair_of_the_wrong_parts_is_refused_and_writes_nothing(cli, pair_parts):
    tmp, _, mfcc = pair_parts
    out = tmp / "wrong.safetensors"
    notes, templates = tmp / "notes.safetensors", tmp / "templates.npy"
    r = cli("model", "pair", notes, mfcc, "--key-templates", templates, "-o", out)
    assert r.returncode == 1 and "notes.safetensors: the first of a pair must be a piano model of MFCC-28" in r.stderr
    np.save(tmp / "flat.npy", np.ones(88, np.float32))
    r = cli("model", "pair", mfcc, notes, "--key-templates", tmp / "flat.npy", "-o", out)
    assert r.returncode == 1 and "flat.npy" in r.stderr and r.stderr.count("\n") == 1
    np.save(tmp / "negative.npy", -nmf.harmonic_templates())
    r = cli("model", "pair", mfcc, notes, "--key-templates", tmp / "negative.npy", "-o", out)
    assert r.returncode == 1 and "negative.npy: key templates" in r.stderr
    r = cli("model", "pair", mfcc, notes, "-o", out)
    assert r.returncode == 1 and "--key-templates" in r.stderr
    r = cli("model", "pair", mfcc, notes, "--key-templates", templates, "-o", notes)
    assert r.returncode == 1 and "-o" in r.stderr
    assert not out.exists() and a2b_module_loads(notes)


def a2b_module_loads(path):
    """The file is still a model (an output refused onto it left it whole)."""
    import _a2b

    return _a2b.Model(str(path)).k == 4
