#!/usr/bin/env python3
"""Feature probes for the piano model (models/README.md, session 16): copies of an
a2b dataset whose feature columns are replaced, so that `a2b train` and `a2b eval`
run on them unchanged, and a measure of what no model of the sound can know.

  feature_probe.py whiten  DATASET OUT   peaks of the semitone set above its local envelope
  feature_probe.py relclip DATASET OUT   the semitone set within 30 dB of the frame's loudest band
  feature_probe.py roll    DATASET OUT   the take's own score as a piano roll: a perfect transcription
  feature_probe.py hands   DATASET OUT   the same with each hand's notes apart (what the sound does not say)
  feature_probe.py split   DATASET OUT   the same, the hands guessed from the notes alone (guessed_hands)
  feature_probe.py heard   DATASET OUT   the notes a simple transcription hears, hands by the same rule: the sound alone
  feature_probe.py heard-hands DATASET OUT  the same, each heard note given the hand of its score note (to train on)
  feature_probe.py floor   DATASET OTHER the truth against another performance of the same scores

DATASET is a piano dataset of `a2b dataset --features semitone` (90 columns: 88
bands A0–C8, flux, loudness: native/features/semitone.h). OUT copies its
index.json and links its keypoints. The by-hand probes (hands, split, heard,
heard-hands) name their columns "notes-by-hand" (NOTES_BY_HAND): `hands` is what
the second network of a piano pair trains on (a2b train --features notes-by-hand,
then a2b model pair; scripts/build_models.sh). The others keep the set's record
("semitone"), so a model trained on them is a probe, not a model to bake with: a
bake computes the real semitone set. A feature_probe.json marks OUT: an OUT that exists is replaced
only if it carries one. The score probes find each sequence's first step in its take by
matching the sequence's features against `a2b features` of the take's audio
(segments of a take with dropped frames start later than its first frame), and
read the take's score.mid (one track per hand: channel 0 right, 1 left).
Runs with /usr/bin/python3 (numpy); A2B=path/to/a2b (default build/a2b).
"""
import json
import os
import shutil
import struct
import subprocess
import sys
import tempfile

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
A2B = os.environ.get("A2B", os.path.join(ROOT, "build", "a2b"))
RATE = 96.0  # steps per second (the dataset's frame_rate)
BANDS = 88   # piano semitone bands, MIDI 21..108
LOWEST = 21
LN_30_DB = np.log(10.0 ** 3)  # 30 dB of power in the bands' natural-log units


# --- transforms of the semitone bands -----------------------------------------

def whiten(bands, half=6):
    """max(0, S[m] − mean S[m−6 .. m+6]): a gain or a smooth EQ cancels; what stands out are the partials."""
    m = bands.shape[1]
    cum = np.cumsum(np.pad(bands, ((0, 0), (1, 0))), axis=1)
    lo = np.clip(np.arange(m) - half, 0, m)
    hi = np.clip(np.arange(m) + half + 1, 0, m)
    return np.maximum(0.0, bands - (cum[:, hi] - cum[:, lo]) / (hi - lo))


def relclip(bands):
    """clip(1 + (S[m] − max_m S) / ln 1000, 0, 1): the bands within 30 dB of the frame's loudest."""
    return np.clip(1.0 + (bands - bands.max(axis=1, keepdims=True)) / LN_30_DB, 0.0, 1.0)


def transformed(features, transform):
    out = features.copy()
    out[:, :BANDS] = transform(features[:, :BANDS].astype(np.float64)).astype(np.float32)
    return out


# --- scores --------------------------------------------------------------------

def _varint(data, i):
    value = 0
    while True:
        byte = data[i]
        i += 1
        value = (value << 7) | (byte & 0x7F)
        if not byte & 0x80:
            return value, i


def read_notes(path):
    """A Standard MIDI File's notes as (onset s, offset s, pitch, velocity, channel), tempo changes followed."""
    data = open(path, "rb").read()
    if data[:4] != b"MThd":
        raise ValueError("%s: not a Standard MIDI File" % path)
    _, tracks, division = struct.unpack(">HHH", data[8:14])
    i = 8 + struct.unpack(">I", data[4:8])[0]
    events = []  # (tick, order: tempo, off, on; kind, payload)
    for _ in range(tracks):
        length = struct.unpack(">I", data[i + 4:i + 8])[0]
        j, end, tick, status = i + 8, i + 8 + length, 0, 0
        while j < end:
            delta, j = _varint(data, j)
            tick += delta
            if data[j] == 0xFF:  # meta event
                kind = data[j + 1]
                size, k = _varint(data, j + 2)
                if kind == 0x51:
                    events.append((tick, 0, "tempo", int.from_bytes(data[k:k + 3], "big")))
                j = k + size
                continue
            if data[j] in (0xF0, 0xF7):  # sysex
                size, k = _varint(data, j + 1)
                j = k + size
                continue
            if data[j] & 0x80:
                status = data[j]
                j += 1
            kind = status & 0xF0
            if kind in (0xC0, 0xD0):  # one data byte
                j += 1
                continue
            key, value = data[j], data[j + 1]
            j += 2
            if kind == 0x90 and value > 0:
                events.append((tick, 2, "on", (status & 15, key, value)))
            elif kind == 0x80 or kind == 0x90:
                events.append((tick, 1, "off", (status & 15, key)))
        i = end
    events.sort(key=lambda e: (e[0], e[1]))
    tempo, last, seconds = 500000, 0, 0.0
    sounding, notes = {}, []
    for tick, _, kind, payload in events:
        seconds += (tick - last) * tempo / 1e6 / division
        last = tick
        if kind == "tempo":
            tempo = payload
        elif kind == "on":
            sounding.setdefault(payload[:2], []).append((seconds, payload[2]))
        elif sounding.get(payload):
            onset, velocity = sounding[payload].pop(0)
            notes.append((onset, seconds, payload[1], velocity, payload[0]))
    return sorted(notes)


def piano_roll(notes, steps, by_hand=False):
    """[steps × 90]: keys sounding at velocity / 127 (88 keys; by_hand: channel 0's then channel 1's
    notes in 44 bins of two semitones each), then onsets at the step, then keys sounding."""
    roll = np.zeros((steps, BANDS + 2), np.float32)
    for onset, offset, pitch, velocity, channel in notes:
        a, b = int(np.ceil(onset * RATE)), int(np.ceil(offset * RATE))
        if LOWEST <= pitch < LOWEST + BANDS and (not by_hand or channel in (0, 1)):
            col = channel * BANDS // 2 + (pitch - LOWEST) // 2 if by_hand else pitch - LOWEST
            roll[a:b, col] = np.maximum(roll[a:b, col], velocity / 127.0)
        if a < steps:
            roll[a, BANDS] += 1
    roll[:, BANDS + 1] = (roll[:, :BANDS] > 0).sum(axis=1)
    return roll


def guessed_hands(notes):
    """The notes with the hand a rule gives them from their pitches alone (channel 0 right, 1 left): at
    each onset, the notes sounding then are split at the midpoint of the lowest and highest of them, a
    note there or above to the right; a note sounding alone goes by middle C (60)."""
    out = []
    for onset, offset, pitch, velocity, _ in notes:
        sounding = [p for on, off, p, _, _ in notes if on <= onset < off]
        lo, hi = min(sounding), max(sounding)
        split = (lo + hi) / 2.0 if hi > lo else 60
        out.append((onset, offset, pitch, velocity, 0 if pitch >= split else 1))
    return out


def hands_in_context(notes, seconds=1.0, tail=0.05, min_span=10):
    """The notes with a hand from their pitches, robust to a transcription's stray notes: for each note,
    the notes sounding within ±seconds of its onset, each weighted by how long it sounds there; the
    split is the midpoint of their weighted tail and 1 − tail quantiles of pitch (a stray note or two
    at either end moves neither), a note at or above it the right hand's; spans under min_span
    semitones (one hand's reach) split at middle C. Chosen on heard notes of training takes
    (models/README.md, session 17): the score's hand for 82.7 % of them, guessed_hands 77.6 %."""
    onsets = np.array([n[0] for n in notes])
    offsets = np.array([n[1] for n in notes])
    pitches = np.array([n[2] for n in notes], float)
    out = []
    for i, (onset, offset, pitch, velocity, _) in enumerate(notes):
        weight = np.clip(np.minimum(offsets, onset + seconds) - np.maximum(onsets, onset - seconds), 0.0, None)
        weight[i] = max(weight[i], 1e-3)  # the note itself always counts
        order = np.argsort(pitches)
        cumulative = np.cumsum(weight[order]) / weight.sum()
        lo, hi = (pitches[order][min(np.searchsorted(cumulative, q), len(notes) - 1)] for q in (tail, 1.0 - tail))
        split = (lo + hi) / 2.0 if hi - lo >= min_span else 60
        out.append((onset, offset, pitch, velocity, 0 if pitch >= split else 1))
    return out


# Semitones above a note's where its partials fall (harmonics 2–8, rounded).
HARMONICS = (12, 19, 24, 28, 31, 34, 36)


def transcribed(features, floor_db=30.0, min_peak=1.0, min_steps=4):
    """The notes a simple transcription hears in a sequence's semitone set (times in the sequence):
    per step, the bands that are a local maximum, stand min_peak above their whitened envelope and
    lie within floor_db of the loudest band, less those no louder than 1 (ln units) above a lower
    note they are a harmonic of; each key held by a majority of 5 steps; a run of min_steps or more
    steps is a note (velocity 76, channel 0)."""
    bands = features[:, :BANDS].astype(np.float64)
    white = whiten(bands)
    # dB to the bands' ln units: 10 / ln 10 ≈ 4.343
    peak = (white > min_peak) & (bands > bands.max(axis=1, keepdims=True) - floor_db / 4.343)
    peak[:, 1:-1] &= (bands[:, 1:-1] >= bands[:, :-2]) & (bands[:, 1:-1] >= bands[:, 2:])
    sounding = np.zeros_like(peak)
    for t in range(len(bands)):
        kept = []
        for m in np.flatnonzero(peak[t]):
            if not any(m - h in kept and bands[t, m] < bands[t, m - h] + 1.0 for h in HARMONICS):
                kept.append(m)
        sounding[t, kept] = True
    return key_runs(held_by_majority(sounding), min_steps)


def held_by_majority(keys):
    """[steps × keys] a key held at a step where it is heard in 3 of the 5 steps around it."""
    votes = np.cumsum(np.pad(keys.astype(int), ((3, 2), (0, 0))), axis=0)
    return (votes[5:] - votes[:-5]) >= 3


def key_runs(keys, min_steps=4):
    """The runs of min_steps or more steps of each key held, as notes (velocity 76, channel 0)."""
    notes = []
    for m in range(keys.shape[1]):
        edges = np.flatnonzero(np.diff(np.concatenate([[0], keys[:, m].astype(int), [0]])))
        notes += [(a / RATE, b / RATE, m + LOWEST, 76, 0) for a, b in zip(edges[::2], edges[1::2]) if b - a >= min_steps]
    return sorted(notes)


def matched_hands(notes, score):
    """Each note the hand of a score note of its pitch sounding at its onset (from 50 ms before),
    else the one guessed_hands gives it."""
    out = []
    for (onset, offset, pitch, velocity, _), (_, _, _, _, rule) in zip(notes, guessed_hands(notes)):
        hand = [n[4] for n in score if n[2] == pitch and n[0] - 0.05 <= onset < n[1]]
        out.append((onset, offset, pitch, velocity, hand[0] if hand else rule))
    return out


def first_step(take_features, features):
    """The step of the take at which a sequence's features begin (exactly: the same a2b computed both)."""
    n = len(features)
    for start in range(len(take_features) - n + 1):
        if np.abs(take_features[start, :BANDS] - features[0, :BANDS]).max() < 1e-3 and \
                np.abs(take_features[start:start + n, :BANDS] - features[:, :BANDS]).max() < 1e-3:
            return start
    raise ValueError("no step of the take's audio matches the sequence's features")


def take_features(take):
    """The semitone set of a take's whole audio, as a2b dataset computed it for the take's segments."""
    with tempfile.TemporaryDirectory(prefix="feature_probe.") as scratch:
        out = os.path.join(scratch, "take.npy")
        run = subprocess.run([A2B, "features", os.path.join(take, "audio.wav"), "-o", out,
                              "--features", "semitone", "--instrument", "piano"], capture_output=True, text=True)
        if run.returncode:
            raise RuntimeError(run.stderr.strip())
        return np.load(out)


# --- datasets --------------------------------------------------------------------

def read_index(dataset):
    index = json.load(open(os.path.join(dataset, "index.json")))
    spec = index.get("features", {})
    if (spec.get("algorithm"), spec.get("relative"), spec.get("lowest_midi"), spec.get("highest_midi")) != \
            ("semitone-spectrum", False, LOWEST, LOWEST + BANDS - 1):
        raise ValueError("%s: not a piano dataset of the semitone set" % dataset)
    return index


PROBE_MARK = "feature_probe.json"  # in every copy this script writes: only such a copy is ever replaced


def is_probe(folder):
    return os.path.isfile(os.path.join(folder, PROBE_MARK))


# The record a2b gives the piano's notes by hand (native/features/feature_set.cpp, "notes-by-hand"): the
# copies of the by-hand probes name it, so a2b trains the second network of a pair on them
# (a2b train --features notes-by-hand; a2b model pair).
NOTES_BY_HAND = {
    "algorithm": "notes-by-hand", "frame_rate": 96.0, "lowest_midi": LOWEST, "highest_midi": LOWEST + BANDS - 1,
    "order": "per hand (right, then left) a bin of two semitones each, velocity / 127 where a note sounds; "
             "onsets at the step; bins sounding",
    "from": "a take's score (trained on); the sound, through a pair's key templates (baked)",
}


def write_probe(dataset, out, features_of, command, record=None):
    """OUT: the dataset with each sequence's features replaced by features_of(sequence, features), its
    index naming the feature record `record` (None: the dataset's own).
    An OUT that exists is replaced only if it is a copy this script wrote (a dataset of its own is not)."""
    index = read_index(dataset)
    if os.path.realpath(out) == os.path.realpath(dataset):
        raise ValueError("%s: the copy cannot replace the dataset it is made from" % out)
    if os.path.exists(out) and not is_probe(out):
        raise ValueError("%s exists and is not a copy feature_probe.py wrote: not overwritten" % out)
    out = out.rstrip("/")
    tmp = tempfile.mkdtemp(prefix=os.path.basename(out) + ".partial.", dir=os.path.dirname(os.path.abspath(out)))
    try:
        for seq in index["sequences"]:
            features = np.load(os.path.join(dataset, seq["features"]))
            np.save(os.path.join(tmp, seq["features"]), features_of(seq, features))
            os.symlink(os.path.abspath(os.path.join(dataset, seq["keypoints"])), os.path.join(tmp, seq["keypoints"]))
        copied = dict(index, features=record) if record else index
        with open(os.path.join(tmp, "index.json"), "w") as f:
            json.dump(copied, f, indent=1)
        with open(os.path.join(tmp, PROBE_MARK), "w") as mark:
            json.dump({"probe": command, "dataset": os.path.abspath(dataset)}, mark)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)  # nothing half-written is left behind
        raise
    shutil.rmtree(out, ignore_errors=True)
    os.rename(tmp, out)


def take_folder(path, dataset):
    """A take of the ingest report: its path as a2b dataset was given it, from here or from the checkout."""
    for folder in (path, os.path.join(ROOT, path)):
        if os.path.isfile(os.path.join(folder, "take.json")):
            return folder
    raise ValueError("%s: the take %s of its ingest_report.json is not here" % (dataset, path))


def probe_features(dataset, notes, hands):
    """features_of for the note probes: each sequence's piano roll.
    notes: "score" (the take's score.mid, a perfect transcription) or "heard" (transcribed(), the sound alone);
    hands: None (88 keys), "score" (the score's; a heard note takes the hand of a score note of its pitch
    sounding at its onset, else the rule's) or "rule" (guessed_hands)."""
    if notes == "heard" and hands == "rule":  # the sound alone: no take, no score
        return lambda seq, features: piano_roll(guessed_hands(transcribed(features)), len(features), by_hand=True)
    report = json.load(open(os.path.join(dataset, "ingest_report.json")))
    takes = {os.path.basename(t["path"]): take_folder(t["path"], dataset) for t in report["takes"]}
    cache = {}

    def features_of(seq, features):
        take = takes[seq["name"].rsplit("_", 1)[0]]  # sequence "<take>_<segment>"
        if take not in cache:
            cache.clear()
            cache[take] = (take_features(take), read_notes(os.path.join(take, "score.mid")))
        audio, score = cache[take]
        start = first_step(audio, features)
        if notes == "score":
            played = guessed_hands(score) if hands == "rule" else score
            return piano_roll(played, start + len(features), by_hand=hands is not None)[start:]
        shift = start / RATE  # the score's times are the take's
        heard = matched_hands(transcribed(features), [(a - shift, b - shift, p, v, h) for a, b, p, v, h in score])
        return piano_roll(heard, len(features), by_hand=True)
    return features_of


def truth_floor(dataset, other):
    """Error (a2b eval's: per step the RMS over the 100 coordinates, averaged) between two datasets' truths."""
    a = {s["name"]: s for s in json.load(open(os.path.join(dataset, "index.json")))["sequences"]}
    b = {s["name"]: s for s in json.load(open(os.path.join(other, "index.json")))["sequences"]}
    total, steps = 0.0, 0
    for name in sorted(set(a) & set(b)):
        ka = np.load(os.path.join(dataset, a[name]["keypoints"])).reshape(-1, 100)
        kb = np.load(os.path.join(other, b[name]["keypoints"])).reshape(-1, 100)
        n = min(len(ka), len(kb))
        error = np.sqrt(((ka[:n] - kb[:n]) ** 2).mean(axis=1))
        print("%-48s %6d steps  %6.2f px" % (name, n, error.mean()))
        total, steps = total + error.sum(), steps + n
    print("all: %.2f px over %d steps" % (total / steps, steps))


def main(argv):
    if len(argv) != 4 or argv[1] not in ("whiten", "relclip", "roll", "hands", "split", "heard", "heard-hands", "floor"):
        sys.exit(__doc__)
    command, dataset, out = argv[1:]
    try:
        run(command, dataset, out)
    except KeyError as e:
        sys.exit("feature_probe.py: %s: not an a2b dataset as a2b dataset writes it (no %s)" % (dataset, e))
    except (OSError, ValueError, RuntimeError) as e:
        sys.exit("feature_probe.py: %s" % e)


def run(command, dataset, out):
    if command == "floor":
        truth_floor(dataset, out)
    elif command in ("whiten", "relclip"):
        transform = whiten if command == "whiten" else relclip
        write_probe(dataset, out, lambda seq, features: transformed(features, transform), command)
    else:
        notes, hands = {"roll": ("score", None), "hands": ("score", "score"), "split": ("score", "rule"),
                        "heard": ("heard", "rule"), "heard-hands": ("heard", "score")}[command]
        write_probe(dataset, out, probe_features(dataset, notes, hands), command, NOTES_BY_HAND if hands else None)


if __name__ == "__main__":
    main(sys.argv)
