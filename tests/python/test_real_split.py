"""The real-music split (scripts/real_scores.py, docs/metrics.md): the committed
test sets are what the script makes, and no test piece's notes appear in any
training piece."""
import importlib.util
import json
import os
import subprocess

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SCRIPT = os.path.join(ROOT, "scripts", "real_scores.py")
TRAIN = os.path.join(ROOT, "build", "real_scores")

spec = importlib.util.spec_from_file_location("real_scores", SCRIPT)
rs = importlib.util.module_from_spec(spec)
spec.loader.exec_module(rs)


def committed(instrument):
    return os.path.join(ROOT, "docs", "eval", instrument, "scores")


def write(path, hands, instrument="violin"):
    with open(path, "wb") as f:
        f.write(rs.encode_midi(hands, instrument))


TUNE = [0, 2, 4, 5, 7, 9, 7, 5, 4, 2, 4, 0, -1, 0, 2, 4, 7, 12, 11, 9]
RHYTHM = [0.5, 0.25, 0.25, 0.5, 0.5, 1, 0.25, 0.25, 0.5, 0.5, 0.5, 0.25, 0.25, 1, 0.5, 0.5, 0.25, 0.25, 0.5, 1]


def melody(transpose=0, tempo=1.0, pitches=TUNE, rhythm=RHYTHM):
    t, out = 0.0, []
    for p, d in zip(pitches, rhythm):
        out.append((round(t, 4), round(t + d * tempo, 4), 67 + p + transpose, 80))
        t += d * tempo
    return out


def test_the_same_tune_transposed_and_at_another_tempo_is_found(tmp_path):
    write(tmp_path / "a.mid", {"right": melody()})
    write(tmp_path / "b.mid", {"right": melody(transpose=5, tempo=1.37)})
    grams = rs.ngrams(rs.read_midi_notes(str(tmp_path / "a.mid")))
    assert grams and rs.shared_runs(grams, str(tmp_path / "b.mid")) == len(grams)


def test_a_tune_inside_a_piano_hand_is_found(tmp_path):
    chords = [(s, e, p - 12, v) for s, e, p, v in melody()] + [(s, e, p - 19, v) for s, e, p, v in melody()]
    write(tmp_path / "test.mid", {"right": melody(transpose=-3)}, "violin")
    write(tmp_path / "train.mid", {"right": [(0.0, 4.0, 84, 80)], "left": chords}, "piano")
    grams = rs.ngrams(rs.read_midi_notes(str(tmp_path / "test.mid")))
    assert rs.shared_runs(grams, str(tmp_path / "train.mid")) > 0


def test_other_notes_or_another_rhythm_are_not_the_same_music(tmp_path):
    write(tmp_path / "a.mid", {"right": melody()})
    write(tmp_path / "b.mid", {"right": melody(pitches=[-p for p in TUNE])})        # inverted
    write(tmp_path / "c.mid", {"right": melody(rhythm=list(reversed(RHYTHM)))})     # other rhythm
    grams = rs.ngrams(rs.read_midi_notes(str(tmp_path / "a.mid")))
    assert rs.shared_runs(grams, str(tmp_path / "b.mid")) == 0
    assert rs.shared_runs(grams, str(tmp_path / "c.mid")) == 0


def test_midi_files_round_trip_through_the_reader(tmp_path):
    write(tmp_path / "p.mid", {"right": melody(), "left": melody(transpose=-24)}, "piano")
    notes = rs.read_midi_notes(str(tmp_path / "p.mid"))
    assert [(s, p) for s, p, t in notes if t == 1] == [(s, p) for s, e, p, v in melody()]
    assert [(s, p) for s, p, t in notes if t == 2] == [(s, p - 24) for s, e, p, v in melody()]


@pytest.mark.parametrize("instrument", ["piano", "violin"])
def test_committed_test_set_is_real_music_of_the_agreed_shape(instrument):
    m = json.load(open(os.path.join(committed(instrument), "manifest.json")))
    assert m["split"] == "test" and m["instrument"] == instrument
    files = sorted(f for f in os.listdir(committed(instrument)) if f.endswith(".mid"))
    assert files == sorted(e["file"] for e in m["pieces"])
    collections = {e["collection"] for e in m["pieces"]}
    assert "handwritten" in collections and len(collections) >= 4
    for e in m["pieces"]:
        notes = rs.read_midi_notes(os.path.join(committed(instrument), e["file"]))
        tracks = {t for _, _, t in notes}
        if e["collection"] == "handwritten":
            continue
        assert 45 <= e["seconds"] <= 90.5, e
        if instrument == "violin":
            onsets = [s for s, _, _ in notes]
            assert len(set(onsets)) == len(onsets), e["file"] + ": more than one note at an onset"
            assert min(p for _, p, _ in notes) >= rs.VIOLIN_LOWEST, e["file"]
        else:
            assert len(tracks) == 2, e["file"] + ": one track per hand"


def training_set(instrument):
    """build/real_scores/<instrument>/train: the training set in the build (the one training
    uses), written by the script when it is missing or was checked against another test set."""
    out = os.path.join(TRAIN, instrument, "train")
    manifest = os.path.join(out, "manifest.json")
    stale = not os.path.exists(manifest) or json.load(open(manifest)).get("checked_against") != \
        rs.test_manifest_sha1(committed(instrument))
    if stale:
        subprocess.run(["/usr/bin/python3", SCRIPT, "--instrument", instrument, "--split", "train", "--out", out],
                       check=True)
    return out


@pytest.mark.parametrize("instrument", ["piano", "violin"])
def test_no_test_piece_notes_appear_in_any_training_piece(instrument):
    test_grams = set()
    for f in os.listdir(committed(instrument)):
        if f.endswith(".mid"):
            test_grams |= rs.ngrams(rs.read_midi_notes(os.path.join(committed(instrument), f)))
    out = training_set(instrument)
    m = json.load(open(os.path.join(out, "manifest.json")))
    assert m["pieces"], "an empty training set"
    test_sources = {e["source"] for e in json.load(open(os.path.join(committed(instrument), "manifest.json")))["pieces"]}
    for e in m["pieces"]:
        assert e["source"] not in test_sources
        assert rs.shared_runs(test_grams, os.path.join(out, e["file"])) == 0, e["file"]
    # the split is by collection: no collection on both sides
    test_collections = {e["collection"] for e in json.load(open(os.path.join(committed(instrument), "manifest.json")))["pieces"]}
    assert not test_collections & {e["collection"] for e in m["pieces"]}
