"""scripts/feature_probe.py and scripts/nmf_probe.py, the probes behind
models/README.md's sessions 16 and 17: the score's piano roll lines up with the
sound of the take it was played in (also for the segments of a take with dropped
frames), the whitened semitone set ignores the gain it is meant to ignore, the
factorisation hears the notes it learnt, and the hand rules split the notes."""
import importlib.util
import json
import os
import shutil
import subprocess
import sys

import numpy as np

from a2b_paths import CLI, ROOT

def script(name):
    """scripts/NAME.py as a module, and a function that runs it as a command (with the built a2b)."""
    path = os.path.join(ROOT, "scripts", name + ".py")
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module, lambda *args: subprocess.run([sys.executable, path, *map(str, args)], capture_output=True,
                                                text=True, env=dict(os.environ, A2B=str(CLI)))


probe, probe_cli = script("feature_probe")
nmf, nmf_cli = script("nmf_probe")


def phrase_dataset(cli, tmp_path, *synth_options, min_segment="1.0"):
    """The bundled piano phrase played by the synthetic pianist (takes/phrase) and its semitone dataset (data)."""
    take, data = tmp_path / "takes" / "phrase", tmp_path / "data"
    r = cli("synth", "--instrument", "piano", "--score", os.path.join(ROOT, "examples", "piano_phrase.mid"),
            *synth_options, "--out", take)
    assert r.returncode == 0, r.stderr
    r = cli("dataset", take, "-o", data, "--features", "semitone", "--min-segment", min_segment, "--quiet")
    assert r.returncode == 0, r.stderr
    return take, data


def test_the_piano_roll_sounds_where_the_take_does(cli, tmp_path):
    # Missing hands drop frames, so the take is cut into segments that start after its first step.
    take, data = phrase_dataset(cli, tmp_path, "--lead", "2", "--missing-hands", "0.05", "--seed", "3",
                                min_segment="0.5")
    index = json.loads((data / "index.json").read_text())
    assert len(index["sequences"]) >= 2, "the test needs a take cut into segments"

    notes = probe.read_notes(take / "score.mid")
    assert len(notes) == json.loads((take / "take.json").read_text())["notes"]
    assert min(n[0] for n in notes) >= 2.0  # the lead-in is silence

    r = probe_cli("roll", data, tmp_path / "roll")
    assert r.returncode == 0, r.stderr
    onsets, checked = 0, 0
    for seq in index["sequences"]:
        sound = np.load(data / seq["features"])
        roll = np.load(tmp_path / "roll" / seq["features"])
        assert roll.shape == sound.shape
        at = roll[:, probe.BANDS] > 0
        onsets += int(roll[:, probe.BANDS].sum())
        # Each segment: the sound's onset strength (the semitone set's flux) is high within 30 ms of
        # the score's onsets, and low elsewhere.
        near = np.convolve(at, np.ones(7), mode="same") > 0
        if at.any():
            assert sound[near, probe.BANDS].mean() > 3 * sound[~near, probe.BANDS].mean(), seq["name"]
            checked += 1
    assert checked >= 2 and onsets <= len(notes)


def test_whitening_ignores_the_gain_and_keeps_the_peaks():
    rng = np.random.default_rng(1)
    bands = rng.uniform(2, 4, size=(50, probe.BANDS))
    bands[:, 40] += 6  # one key sounding
    white = probe.whiten(bands)
    assert np.allclose(probe.whiten(bands + 5.0), white)  # a louder recording: every ln-band up by the same
    assert (white >= 0).all() and (white.argmax(axis=1) == 40).all()
    rel = probe.relclip(bands + 5.0)
    assert np.allclose(rel, probe.relclip(bands)) and (rel[:, 40] == 1).all()


def test_refuses_what_is_not_a_piano_semitone_dataset(cli, tmp_path):
    (tmp_path / "d").mkdir()
    (tmp_path / "d" / "index.json").write_text(json.dumps(
        {"format": "a2b-dataset", "version": 1, "features": {"algorithm": "mfcc"}, "sequences": []}))
    r = probe_cli("whiten", tmp_path / "d", tmp_path / "out")
    assert r.returncode != 0 and "not a piano dataset of the semitone set" in r.stderr
    assert not (tmp_path / "out").exists()


def test_never_overwrites_what_it_did_not_write(cli, tmp_path):
    take, data = phrase_dataset(cli, tmp_path)
    work = tmp_path / "work"
    work.mkdir()
    (work / "notes.txt").write_text("mine")
    r = probe_cli("whiten", data, work)
    assert r.returncode != 0 and "not overwritten" in r.stderr and (work / "notes.txt").read_text() == "mine"
    own = tmp_path / "own"
    shutil.copytree(data, own)  # a dataset of one's own, not a probe's copy
    r = probe_cli("whiten", data, own)
    assert r.returncode != 0 and "not overwritten" in r.stderr and sorted(os.listdir(own)) == sorted(os.listdir(data))
    before = sorted(p.name for p in data.iterdir())
    r = probe_cli("whiten", data, data)
    assert r.returncode != 0 and "cannot replace" in r.stderr and sorted(p.name for p in data.iterdir()) == before
    assert probe_cli("whiten", data, tmp_path / "white").returncode == 0
    assert probe_cli("relclip", data, tmp_path / "white").returncode == 0  # a probe's copy is replaced


def test_a_take_that_is_gone_is_named_and_leaves_nothing_behind(cli, tmp_path):
    take, data = phrase_dataset(cli, tmp_path)
    (take / "audio.wav").unlink()  # fails while the copy is being written
    r = probe_cli("roll", data, tmp_path / "roll")
    assert r.returncode != 0 and "audio.wav" in r.stderr, r.stderr
    assert r.stderr.count("\n") == 1  # one sentence, no traceback
    assert sorted(p.name for p in tmp_path.iterdir()) == ["data", "takes"]  # no copy, whole or partial
    (take / "take.json").unlink()
    r = probe_cli("roll", data, tmp_path / "roll")
    assert r.returncode != 0 and "is not here" in r.stderr and r.stderr.count("\n") == 1, r.stderr


def test_the_transcription_hears_the_score_and_the_hands_follow_it(cli, tmp_path):
    take, data = phrase_dataset(cli, tmp_path, "--lead", "2")
    for command in ("hands", "heard", "heard-hands"):
        r = probe_cli(command, data, tmp_path / command)
        assert r.returncode == 0, r.stderr
    (seq,) = json.loads((data / "index.json").read_text())["sequences"]
    truth, heard, heard_hands = (np.load(tmp_path / c / seq["features"]) for c in ("hands", "heard", "heard-hands"))
    keys = slice(0, probe.BANDS)
    # A simple transcription (models/README.md, session 16: about 0.55 precision and 0.6 recall of the steps
    # on real music): by hand, in two-semitone bins, given the score's hands (what the probe trains on).
    hit = ((heard_hands[:, keys] > 0) & (truth[:, keys] > 0)).sum()
    print("precision %.2f recall %.2f" % (hit / (heard_hands[:, keys] > 0).sum(), hit / (truth[:, keys] > 0).sum()))
    assert hit > 0.45 * (heard_hands[:, keys] > 0).sum() and hit > 0.5 * (truth[:, keys] > 0).sum()
    # The same notes with the rule's hands: the same onsets at the same steps.
    assert np.array_equal(heard[:, probe.BANDS], heard_hands[:, probe.BANDS]) and heard[:, probe.BANDS].sum() > 10
    # Silence is not heard: nothing in the lead-in.
    assert not heard_hands[:int(1.5 * probe.RATE), keys].any()


def test_matched_hands_take_the_score_notes_hand_and_fall_back_to_the_rule():
    score = [(0.0, 1.0, 48, 80, 1), (0.0, 1.0, 72, 80, 0), (1.0, 2.0, 62, 80, 1)]
    heard = [(0.02, 0.9, 48, 76, 0), (0.0, 0.9, 72, 76, 0), (1.01, 1.9, 62, 76, 0), (1.01, 1.9, 90, 76, 1)]
    hands = [n[4] for n in probe.matched_hands(heard, score)]
    # 62 is the left hand's in the score, though the rule would split it to the right of 62..90's midpoint;
    # 90 is in no score note: the rule's right hand.
    assert hands == [1, 0, 1, 0]


def test_the_factorisation_hears_the_notes_of_its_templates(cli, tmp_path):
    take, data = phrase_dataset(cli, tmp_path, "--lead", "2")
    templates = tmp_path / "templates.npy"
    r = nmf_cli("learn", data, templates)
    assert r.returncode == 0, r.stderr
    W = np.load(templates)
    assert W.shape == (probe.BANDS, probe.BANDS + nmf.NOISE) and W.min() >= 0
    nmf.fp.A2B = str(CLI)
    (seq, features, truth), = nmf.score_rolls(str(data))
    heard = nmf.sounding(nmf.activations(features, W))
    hit = (heard & truth).sum()
    precision, recall = hit / heard.sum(), hit / truth.sum()
    assert precision > 0.8 and recall > 0.6, (precision, recall)
    # Harmonic templates alone, not learnt, hear the phrase worse: learning is what the templates add.
    start = nmf.sounding(nmf.activations(features, nmf.harmonic_templates()))
    assert (start & truth).sum() / start.sum() < precision
    r = nmf_cli("copy", data, templates, tmp_path / "heard")
    assert r.returncode == 0, r.stderr
    copied = np.load(tmp_path / "heard" / seq["features"])
    assert copied.shape == (len(features), probe.BANDS + 2) and copied[:, :probe.BANDS].max() > 0


def test_the_factorisation_refuses_what_are_not_its_templates(cli, tmp_path):
    take, data = phrase_dataset(cli, tmp_path)
    np.save(tmp_path / "bad.npy", np.ones((3, 3)))
    r = nmf_cli("copy", data, tmp_path / "bad.npy", tmp_path / "heard")
    assert r.returncode != 0 and "bad.npy" in r.stderr and "not templates" in r.stderr, r.stderr
    assert r.stderr.count("\n") == 1 and not (tmp_path / "heard").exists()
    r = nmf_cli("learn", data)
    assert r.returncode != 0 and "nmf_probe.py learn" in r.stderr


def test_hands_in_context_are_not_moved_by_a_stray_note_or_a_rest():
    melody = [(0.5 * i, 0.5 * i + 0.5, 64 + 2 * i, 80, 0) for i in range(4)]  # the right hand, to 2 s
    bass = [(0.0, 2.0, 55, 70, 1), (0.0, 2.0, 60, 70, 1),
            (2.0, 2.5, 48, 70, 1), (2.0, 2.5, 52, 70, 1), (2.0, 2.5, 55, 70, 1)]
    stray = [(1.0, 1.05, 100, 76, 0)]  # a partial heard as a note, for a moment
    notes = sorted(melody + bass + stray)
    rule = {n[:3]: n[4] for n in probe.guessed_hands(notes)}
    # The stray moves the rule's split above the melody note sounding with it ...
    assert rule[(1.0, 1.5, 68)] == 1
    # ... and the left hand's chord after the melody ended, alone, is split between the hands.
    assert rule[(2.0, 2.5, 52)] == 0 and rule[(2.0, 2.5, 55)] == 0
    hands = {n[:3]: n[4] for n in probe.hands_in_context(notes)}
    assert all(hands[n[:3]] == n[4] for n in melody + bass), hands
    # A hand's reach alone (under 10 semitones) goes by middle C.
    assert [n[4] for n in probe.hands_in_context([(0, 1, 62, 80, 1), (0, 1, 67, 80, 1), (1, 2, 55, 80, 0)])] == [0, 0, 1]
