#!/usr/bin/env python3
"""Real compositions from the music21 corpus as MIDI files for `a2b synth --score`.

    /usr/bin/python3 scripts/real_scores.py --instrument piano|violin --split train|test --out DIR

writes DIR/<piece>.mid and DIR/manifest.json (source, parts, excerpt, split of
every piece) by the project's split (docs/metrics.md, "The real-music split"):
one composer or collection is on one side only. The same corpus version gives
the same bytes.

Piano files have one MIDI track per hand (the upper voices on the right hand's
track, the lower on the left's: `a2b synth` takes the track with the higher
mean pitch as the right hand). Violin files have one line, the top note of any
chord, moved by octaves into the violin's range (G3 = MIDI 55 up).

A training set is checked against the test set of the same instrument (which
it writes first when `--test-dir` is not given): a training piece that shares
a run of NGRAM notes (pitch intervals with their rhythm) with any test piece
is dropped and listed in the manifest under "dropped". The same check is run
by tests/python/test_real_split.py over the files themselves.

music21 is not a Debian package: run by a Python without it, the script makes
build/venvs/music21 (pip, music21==MUSIC21_VERSION from PyPI) and runs itself
there.
"""
import argparse
import hashlib
import json
import os
import shutil
import struct
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
MUSIC21_VERSION = "10.5.2"
VENV = os.path.join(ROOT, "build", "venvs", "music21")

VIOLIN_LOWEST = 55   # G3, the open G string
VIOLIN_HIGHEST = 100  # E7, the top of a first-violin part
DEFAULT_QPM = 100.0   # when a score has no metronome mark
TEST_SECONDS = (45.0, 60.0, 90.0)  # an excerpt: at least, aimed at (cut at a bar line), at most
TRAIN_CHUNK_SECONDS = 60.0
NGRAM = 12            # notes in a shared run that counts as the same music
VELOCITY = 80

# ---------------------------------------------------------------- the split
# (collection, corpus paths or a prefix ending in '/', voicing). Voicing:
# "piano"  the score's two piano staves (upper = right hand);
# "upper_lower"  the parts sorted by mean pitch, upper half right hand;
# "part:N" / "parts:N,M"  those parts (0-based), each its own violin take.
SPLIT = {
    ("piano", "test"): [
        ("mozart_k545", ["mozart/k545/movement1_exposition.mxl"], "piano"),
        ("joplin", ["joplin/maple_leaf_rag.mxl"], "piano"),
        ("chopin", ["chopin/mazurka06-2.krn"], "piano"),
        ("schumann_clara", ["schumann_clara/polonaise_op1n%d.mxl" % i for i in (1, 2, 3, 4)], "piano"),
        ("schubert", ["schubert/Lindenbaum.xml"], "piano"),
        ("beach", ["beach/prayer_of_a_tired_child.musicxml"], "piano"),
    ],
    ("piano", "train"): [
        ("bach", ["bach/"], "upper_lower"),
        ("cpebach", ["cpebach/h186.mxl"], "upper_lower"),
        ("handel", ["handel/"], "upper_lower"),
        ("palestrina", ["palestrina/"], "upper_lower"),
        ("monteverdi", ["monteverdi/"], "upper_lower"),
        ("josquin", ["josquin/"], "upper_lower"),
        ("trecento", ["trecento/"], "upper_lower"),
        ("haydn", ["haydn/"], "upper_lower"),
        ("mozart_quartets", ["mozart/k80/", "mozart/k155/", "mozart/k156/", "mozart/k458/"], "upper_lower"),
        ("schumann_robert", ["schumann_robert/"], "upper_lower"),
    ],
    ("violin", "test"): [
        ("beethoven", ["beethoven/"], "part:0"),
        ("corelli", ["corelli/opus3no1/"], "part:0"),
        ("ryansMammoth_heldout", ["ryansMammoth/"], "part:0"),
    ],
    ("violin", "train"): [
        ("haydn", ["haydn/"], "parts:0,1"),
        ("mozart_quartets", ["mozart/k80/", "mozart/k155/", "mozart/k156/", "mozart/k458/"], "parts:0,1"),
        ("schumann_robert", ["schumann_robert/opus41no1/"], "parts:0,1"),
        ("ryansMammoth", ["ryansMammoth/"], "part:0"),
        ("oneills1850", ["oneills1850/"], "part:0"),
        ("airdsAirs", ["airdsAirs/"], "part:0"),
        ("essenFolksong", ["essenFolksong/"], "part:0"),
    ],
}
COMPOSERS = {"mozart_k545": "Wolfgang Amadeus Mozart", "mozart_quartets": "Wolfgang Amadeus Mozart",
             "joplin": "Scott Joplin", "chopin": "Frederic Chopin", "schumann_clara": "Clara Schumann",
             "schubert": "Franz Schubert", "beach": "Amy Beach", "beethoven": "Ludwig van Beethoven",
             "corelli": "Arcangelo Corelli", "haydn": "Joseph Haydn", "schumann_robert": "Robert Schumann",
             "bach": "Johann Sebastian Bach", "cpebach": "Carl Philipp Emanuel Bach", "handel": "George Frideric Handel",
             "palestrina": "Giovanni Pierluigi da Palestrina", "monteverdi": "Claudio Monteverdi",
             "josquin": "Josquin des Prez"}
HANDWRITTEN = {"piano": "examples/piano_phrase.mid", "violin": "examples/violin_phrase.mid"}
# Fiddle tunes: a tenth of ryansMammoth (by a hash of the file name) is held out
# of training; TEST_TUNES of that tenth are test pieces.
TEST_TUNES = 8
# Test pieces taken at most from one collection (evenly spaced through its
# files), so one composer does not dominate the table and the evaluation stays
# within minutes.
TEST_PIECES_PER_COLLECTION = 8
# Training minutes taken at most from one collection (pieces in a fixed
# pseudo-random order), so no collection swamps the rest.
TRAIN_MINUTES_PER_COLLECTION = 20.0


def held_out_tune(path):
    return int(hashlib.sha1(os.path.basename(path).encode()).hexdigest(), 16) % 10 == 0


def order_key(path):
    return hashlib.sha1(path.encode()).hexdigest()


# ---------------------------------------------------------------- music21 → notes
def corpus_files(prefixes):
    from music21 import corpus
    base = os.path.dirname(corpus.__file__)
    out = []
    for p in prefixes:
        if not p.endswith("/"):
            out.append(p)
            continue
        for d, _, files in os.walk(os.path.join(base, p)):
            for f in files:
                if f.endswith((".mxl", ".xml", ".musicxml", ".krn", ".abc")):
                    out.append(os.path.relpath(os.path.join(d, f), base))
    # one encoding per work: a .krn beside a .mxl of the same name is the same music
    rank = {".mxl": 0, ".xml": 1, ".musicxml": 2, ".krn": 3, ".abc": 4}
    stems = {}
    for f in sorted(out, key=lambda f: rank[os.path.splitext(f)[1]]):
        stems.setdefault(os.path.splitext(f)[0], f)
    return sorted(stems.values())


def seconds_map(score):
    """A function quarter-length offset → seconds from the score's metronome marks."""
    spans = []
    for start, end, mark in score.metronomeMarkBoundaries():
        qpm = mark.getQuarterBPM() if mark is not None and mark.number else None
        spans.append((float(start), float(end), float(qpm) if qpm else DEFAULT_QPM))
    if not spans:
        spans = [(0.0, float("inf"), DEFAULT_QPM)]

    def to_seconds(ql):
        s = 0.0
        for start, end, qpm in spans:
            if ql <= start:
                break
            s += (min(ql, end) - start) * 60.0 / qpm
        if ql > spans[-1][1]:
            s += (ql - spans[-1][1]) * 60.0 / spans[-1][2]
        return s
    return to_seconds


def part_notes(part, to_seconds, top_only):
    """[(start s, end s, pitch, velocity)] of a part, ties joined, grace notes left out."""
    notes = []
    for n in part.flatten().stripTies().notes:
        ql = float(n.duration.quarterLength)
        if ql <= 0:
            continue
        a = float(n.getOffsetInHierarchy(part))
        start, end = to_seconds(a), to_seconds(a + ql)
        vel = n.volume.velocity if n.volume.velocity else VELOCITY
        pitches = [p.midi for p in n.pitches] if hasattr(n, "pitches") else [n.pitch.midi]
        if top_only:
            pitches = [max(pitches)]
        for p in pitches:
            notes.append((round(start, 4), round(end, 4), int(p), int(vel)))
    notes.sort()
    return notes


def bar_lines(score, to_seconds):
    part = score.parts[0]
    return sorted({round(to_seconds(float(m.getOffsetInHierarchy(part))), 4)
                   for m in part.getElementsByClass("Measure")})


def monophonic(notes):
    """One line: at one onset the highest note; a note ends where the next begins."""
    by_onset = {}
    for n in notes:
        if n[0] not in by_onset or n[2] > by_onset[n[0]][2]:
            by_onset[n[0]] = n
    line = [by_onset[k] for k in sorted(by_onset)]
    return [(s, min(e, line[i + 1][0]) if i + 1 < len(line) else e, p, v) for i, (s, e, p, v) in enumerate(line)]


def into_violin_range(notes):
    """Octave shift that puts the line's lowest note at G3 or above (0 when it already is)."""
    lo, hi = min(n[2] for n in notes), max(n[2] for n in notes)
    shift = 0
    while lo + shift < VIOLIN_LOWEST:
        shift += 12
    while hi + shift > VIOLIN_HIGHEST and lo + shift - 12 >= VIOLIN_LOWEST:
        shift -= 12
    return shift


def voicings(score, voicing, instrument):
    """[(label, {hand: notes})]: one take per entry (violin: one per chosen part)."""
    to_seconds = seconds_map(score)
    parts = list(score.parts)
    if instrument == "violin":
        idx = [int(i) for i in voicing.split(":")[1].split(",")]
        out = []
        for i in idx:
            if i < len(parts):
                line = monophonic(part_notes(parts[i], to_seconds, True))
                if line:
                    out.append(("part%d %s" % (i + 1, parts[i].partName or ""), {"right": line}))
        return out
    if voicing == "piano":
        piano = [p for p in parts if (p.partName or "").lower().startswith("piano")] or parts[-2:]
        parts = piano[-2:] if len(piano) >= 2 else piano
    tracks = [(p, part_notes(p, to_seconds, False)) for p in parts]
    tracks = [(p, n) for p, n in tracks if n]
    if not tracks:
        return []
    tracks.sort(key=lambda t: -sum(n[2] for n in t[1]) / len(t[1]))  # highest mean pitch first
    half = max(1, (len(tracks) + 1) // 2) if len(tracks) > 1 else 1
    right = sorted(n for _, ns in tracks[:half] for n in ns)
    left = sorted(n for _, ns in tracks[half:] for n in ns)
    names = ["%d %s" % (parts.index(p) + 1, p.partName or "") for p, _ in tracks]
    label = "right: parts %s; left: parts %s" % (", ".join(names[:half]), ", ".join(names[half:]) or "none")
    hands = {"right": right}
    if left:
        hands["left"] = left
    return [(label, hands)]


def scores_in(path):
    from music21 import corpus, stream
    parsed = corpus.parse(path)
    if isinstance(parsed, stream.Opus):
        return [(s, "%s #%d" % (path, i + 1)) for i, s in enumerate(parsed.scores)]
    return [(parsed, path)]


def title_of(score, path):
    md = score.metadata
    title = (md.title or md.movementName or "") if md else ""
    composer = (md.composer or "") if md else ""
    return title or os.path.splitext(os.path.basename(path))[0], composer


# ---------------------------------------------------------------- excerpts
def cut(hands, start, end):
    out = {}
    for h, ns in hands.items():
        kept = [(round(s - start, 4), round(min(e, end) - start, 4), p, v) for s, e, p, v in ns if start <= s < end]
        if kept:
            out[h] = kept
    return out


def span(hands):
    ns = [n for v in hands.values() for n in v]
    return (min(n[0] for n in ns), max(n[1] for n in ns)) if ns else (0.0, 0.0)


def excerpt_end(bars, start, total):
    """The first bar line at or after start + aim (not past start + most), else start + most."""
    least, aim, most = TEST_SECONDS
    for b in bars:
        if b >= start + aim and b <= start + most:
            return b
    return min(total, start + most)


def repeated(hands, least):
    """A tune shorter than `least` played again from the top until it is not (as fiddlers do)."""
    _, end = span(hands)
    if end <= 0:
        return hands, 1
    times = 1
    while end * times < least:
        times += 1
    out = {h: [(round(s + k * end, 4), round(e + k * end, 4), p, v) for k in range(times) for s, e, p, v in ns]
           for h, ns in hands.items()}
    return out, times


def excerpts(hands, bars, split):
    """[(start, end, hands)]: test: the opening excerpt; train: the piece in chunks at bar lines."""
    first, total = span(hands)
    if split == "test":
        end = excerpt_end(bars, first, total)
        return [(first, end, cut(hands, first, end))]
    out, start = [], first
    while start < total - 1.0:
        end = next((b for b in bars if b >= start + TRAIN_CHUNK_SECONDS), total + 1)
        part = cut(hands, start, end)
        if part:
            out.append((start, min(end, total), part))
        start = end
    return out


# ---------------------------------------------------------------- MIDI
TICKS_PER_SECOND = 960  # 480 per quarter at 120 bpm


def varlen(v):
    out = [v & 0x7F]
    while v > 0x7F:
        v >>= 7
        out.append((v & 0x7F) | 0x80)
    return bytes(reversed(out))


def track(events):
    data, now = b"", 0
    for tick, msg in events:
        data += varlen(tick - now) + msg
        now = tick
    data += varlen(0) + b"\xff\x2f\x00"
    return b"MTrk" + struct.pack(">I", len(data)) + data


def encode_midi(hands, instrument):
    """Type 1: a tempo track, then one track per hand (right: channel 1, left: channel 2)."""
    program = 0 if instrument == "piano" else 40
    tracks = [track([(0, b"\xff\x51\x03" + (500000).to_bytes(3, "big"))])]
    for ch, hand in enumerate(["right", "left"]):
        if hand not in hands:
            continue
        ev = [(0, -2, bytes([0xC0 | ch, program]))]
        for s, e, p, v in hands[hand]:
            a = int(round(s * TICKS_PER_SECOND))
            b = max(a + 1, int(round(e * TICKS_PER_SECOND)))
            ev.append((a, 1, bytes([0x90 | ch, p, v])))
            ev.append((b, -1, bytes([0x80 | ch, p, 0])))
        ev.sort(key=lambda x: (x[0], x[1], x[2]))
        tracks.append(track([(t, m) for t, _, m in ev]))
    return b"MThd" + struct.pack(">IHHH", 6, 1, len(tracks), 480) + b"".join(tracks)


def read_midi_notes(path):
    """[(start s, pitch, track)] of a MIDI file (enough for the split check: onsets and pitches)."""
    data = open(path, "rb").read()
    assert data[:4] == b"MThd", path
    ntracks, division = struct.unpack(">HH", data[10:14])
    pos, notes, tempos, raw = 14, [], [(0, 500000)], []
    for t in range(ntracks):
        length = struct.unpack(">I", data[pos + 4:pos + 8])[0]
        p, end, tick, status = pos + 8, pos + 8 + length, 0, 0
        pos = end
        while p < end:
            v = 0
            while True:
                b = data[p]; p += 1
                v = (v << 7) | (b & 0x7F)
                if not b & 0x80:
                    break
            tick += v
            b = data[p]
            if b < 0x80:
                b = status
            else:
                p += 1
            if b == 0xFF:
                kind, n = data[p], data[p + 1]
                if kind == 0x51:
                    tempos.append((tick, int.from_bytes(data[p + 2:p + 5], "big")))
                p += 2 + n
                continue
            status = b
            if b & 0xF0 in (0xC0, 0xD0):
                p += 1
                continue
            d1, d2 = data[p], data[p + 1]
            p += 2
            if b & 0xF0 == 0x90 and d2 > 0 and (b & 0x0F) != 9:
                raw.append((tick, d1, t))
    tempos.sort()

    def seconds(tick):
        s, last, us = 0.0, 0, 500000
        for tt, u in tempos:
            if tt >= tick:
                break
            s += (tt - last) * us / 1e6 / division
            last, us = tt, u
        return s + (tick - last) * us / 1e6 / division
    return sorted((round(seconds(tk), 4), p, t) for tk, p, t in raw)


# ---------------------------------------------------------------- the split check
def lines(notes):
    """The melodic lines of a file's notes: per track, the highest and the lowest note at each onset."""
    out = []
    for t in sorted({n[2] for n in notes}):
        by = {}
        for s, p, tt in notes:
            if tt == t:
                by.setdefault(s, []).append(p)
        onsets = sorted(by)
        out.append([(s, max(by[s])) for s in onsets])
        out.append([(s, min(by[s])) for s in onsets])
    return out


def ngrams(notes, n=NGRAM):
    """Runs of n notes as (pitch interval, rhythm) tuples: transposition and tempo do not change them.
    Rhythm is the ratio of successive inter-onset intervals, rounded to quarters of an octave in log2."""
    import math
    grams = set()
    for line in lines(notes):
        steps = []
        for i in range(1, len(line) - 1):
            a = line[i][0] - line[i - 1][0]
            b = line[i + 1][0] - line[i][0]
            ratio = round(4 * math.log2(b / a)) if a > 0 and b > 0 else 99
            steps.append((line[i][1] - line[i - 1][1], ratio))
        for i in range(len(steps) - (n - 2) + 1):
            run = tuple(steps[i:i + n - 2])
            if len({s[0] for s in run}) > 2:  # a repeated note or a plain trill is not a piece's signature
                grams.add(run)
    return grams


def shared_runs(test_grams, path):
    return len(test_grams & ngrams(read_midi_notes(path)))


# ---------------------------------------------------------------- writing a set
def safe_name(s):
    keep = "".join(c if c.isalnum() else "_" for c in s)
    while "__" in keep:
        keep = keep.replace("__", "_")
    return keep.strip("_")[:80]


def pieces_of(instrument, split):
    """Yields (collection, corpus path) in the set's deterministic order."""
    for collection, paths, voicing in SPLIT[(instrument, split)]:
        files = corpus_files(paths)
        if collection.startswith("ryansMammoth"):
            held = [f for f in files if held_out_tune(f)]
            files = held[:TEST_TUNES] if split == "test" else [f for f in files if not held_out_tune(f)]
        if split == "train":
            files.sort(key=order_key)
        elif len(files) > TEST_PIECES_PER_COLLECTION:
            k = TEST_PIECES_PER_COLLECTION
            files = [files[round(i * (len(files) - 1) / (k - 1))] for i in range(k)]
        yield collection, files, voicing


def test_manifest_sha1(test_dir):
    with open(os.path.join(test_dir, "manifest.json"), "rb") as f:
        return hashlib.sha1(f.read()).hexdigest()


def make_set(instrument, split, out, test_dir=None, log=print):
    import music21
    os.makedirs(out, exist_ok=True)
    entries, dropped = [], []
    test_grams = None
    if split == "train":
        test_grams = set()
        for f in sorted(os.listdir(test_dir)):
            if f.endswith(".mid"):
                test_grams |= ngrams(read_midi_notes(os.path.join(test_dir, f)))
    else:
        src = os.path.join(ROOT, HANDWRITTEN[instrument])
        name = "handwritten_" + os.path.splitext(os.path.basename(src))[0] + ".mid"
        shutil.copyfile(src, os.path.join(out, name))
        entries.append({"file": name, "collection": "handwritten", "source": HANDWRITTEN[instrument],
                        "title": "hand-written example", "composer": "a2b", "part": "as written",
                        "excerpt": "whole file", "split": split})
    for collection, files, voicing in pieces_of(instrument, split):
        minutes = 0.0
        for path in files:
            if split == "train" and minutes >= TRAIN_MINUTES_PER_COLLECTION:
                break
            try:
                scores = scores_in(path)
            except Exception as e:  # a corpus file music21 cannot read is named and skipped
                dropped.append({"source": path, "reason": "music21 could not parse it: %s" % str(e)[:120]})
                continue
            for score, where in scores:
                if split == "train" and minutes >= TRAIN_MINUTES_PER_COLLECTION:
                    break
                title, composer = title_of(score, where)
                composer = composer or COMPOSERS.get(collection, "")
                to_seconds = seconds_map(score)
                bars = bar_lines(score, to_seconds) if score.parts else []
                for label, hands in voicings(score, voicing, instrument):
                    shift = into_violin_range(hands["right"]) if instrument == "violin" else 0
                    hands = {h: [(s, e, p + shift, v) for s, e, p, v in ns] for h, ns in hands.items()}
                    times = 1
                    if span(hands)[1] < TEST_SECONDS[0]:
                        hands, times = repeated(hands, TEST_SECONDS[0])
                    for k, (start, end, notes) in enumerate(excerpts(hands, bars, split)):
                        if sum(len(v) for v in notes.values()) < NGRAM:
                            continue
                        stem = safe_name("%s_%s_%s" % (collection, os.path.splitext(where)[0].split("/", 1)[-1],
                                                       label.split(" ")[0] if instrument == "violin" else ""))
                        name = "%s_%02d.mid" % (stem, k + 1)
                        entry = {"file": name, "collection": collection, "source": where, "title": title,
                                 "composer": composer, "part": label, "split": split,
                                 "excerpt": "%.2f-%.2f s of the score" % (start, end) +
                                            (" (played %d times from the top)" % times if times > 1 else ""),
                                 "transposed_semitones": shift, "seconds": round(span(notes)[1], 2),
                                 "notes": sum(len(v) for v in notes.values())}
                        path_out = os.path.join(out, name)
                        with open(path_out + ".tmp", "wb") as fh:
                            fh.write(encode_midi(notes, instrument))
                        if test_grams is not None:
                            n = shared_runs(test_grams, path_out + ".tmp")
                            if n:
                                os.remove(path_out + ".tmp")
                                dropped.append({"source": where, "file": name,
                                                "reason": "shares %d runs of %d notes with the test set" % (n, NGRAM)})
                                continue
                        os.replace(path_out + ".tmp", path_out)
                        entries.append(entry)
                        minutes += entry["seconds"] / 60
        log("%s %s %s: %d pieces, %.1f min" % (instrument, split, collection,
                                               sum(e["collection"] == collection for e in entries), minutes))
    manifest = {"instrument": instrument, "split": split, "music21": music21.__version__,
                "checked_against": test_manifest_sha1(test_dir) if split == "train" else None,
                "corpus": "the corpus inside the music21 wheel (PyPI)",
                "tempo": "the score's metronome marks, else %g quarter notes per minute" % DEFAULT_QPM,
                "check": "no file shares a run of %d notes (pitch intervals with rhythm) with the test set" % NGRAM,
                "pieces": entries, "dropped": dropped,
                "seconds": round(sum(e.get("seconds", 0) for e in entries), 1)}
    with open(os.path.join(out, "manifest.json.tmp"), "w") as fh:
        json.dump(manifest, fh, indent=1, sort_keys=True)
        fh.write("\n")
    os.replace(os.path.join(out, "manifest.json.tmp"), os.path.join(out, "manifest.json"))
    return manifest


def ensure_music21():
    """Runs the script again inside build/venvs/music21 when this Python has no music21."""
    try:
        import music21  # noqa: F401
        return
    except ImportError:
        pass
    py = os.path.join(VENV, "bin", "python")
    if not os.path.exists(py) or subprocess.call([py, "-c", "import music21"], stderr=subprocess.DEVNULL):
        print("real_scores.py: installing music21 %s in %s" % (MUSIC21_VERSION, VENV), file=sys.stderr)
        subprocess.check_call(["/usr/bin/python3", "-m", "venv", "--clear", VENV])
        subprocess.check_call([py, "-m", "pip", "install", "-q", "music21==" + MUSIC21_VERSION])
    os.execv(py, [py] + sys.argv)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--instrument", choices=["piano", "violin"], required=True)
    ap.add_argument("--split", choices=["train", "test"], required=True)
    ap.add_argument("--out", required=True, help="the folder the MIDI files and manifest.json go into")
    ap.add_argument("--test-dir", help="train: the test set to check against (default: the committed "
                                       "docs/eval/<instrument>/scores)")
    args = ap.parse_args()
    ensure_music21()
    if os.path.exists(args.out) and os.listdir(args.out):
        if not os.path.exists(os.path.join(args.out, "manifest.json")):
            sys.exit("real_scores.py: --out %s: the folder is not empty and holds no manifest.json" % args.out)
    test_dir = args.test_dir or os.path.join(ROOT, "docs", "eval", args.instrument, "scores")
    if args.split == "train" and not os.path.exists(os.path.join(test_dir, "manifest.json")):
        sys.exit("real_scores.py: --test-dir %s: no test set there (write it with --split test)" % test_dir)
    # Written into a temporary folder beside the output, then moved over it.
    parent = os.path.dirname(os.path.abspath(args.out))
    os.makedirs(parent, exist_ok=True)
    work = tempfile.mkdtemp(prefix=".real_scores.", dir=parent)
    try:
        m = make_set(args.instrument, args.split, work, test_dir,
                     log=lambda s: print(s, file=sys.stderr, flush=True))
        if os.path.exists(args.out):
            shutil.rmtree(args.out)
        os.replace(work, args.out)
    finally:
        if os.path.exists(work):
            shutil.rmtree(work)
    print("%s: %d pieces, %.1f minutes, %d dropped" % (args.out, len(m["pieces"]), m["seconds"] / 60, len(m["dropped"])))


if __name__ == "__main__":
    main()
