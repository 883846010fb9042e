#!/usr/bin/env python3
"""A transcription probe for the piano (models/README.md, session 17): score-informed
non-negative matrix factorisation of the semitone set; the notes it hears, given
hands by a rule, as a copy of a dataset that `a2b eval` scores with a model
trained on `feature_probe.py hands`: the sound alone into that model.

  nmf_probe.py learn DATASET TEMPLATES.npy          one spectral template per key, learnt from the takes
  nmf_probe.py score DATASET TEMPLATES.npy          key-step precision and recall against the takes' scores
  nmf_probe.py copy  DATASET TEMPLATES.npy OUT [ABSOLUTE RELATIVE]
                                                    the heard notes, hands by feature_probe.hands_in_context,
                                                    as `feature_probe.py hands` writes the score's

The spectrum V (88 semitone bands × steps: the magnitude √(exp S − 1) of
native/features/semitone.h's S) is modelled as W·H, W ≥ 0 the templates (88 keys and
NOISE free components), H ≥ 0 their activations, both fitted by the multiplicative
updates that minimise the generalised Kullback–Leibler divergence D(V ‖ WH)
(Lee & Seung 2001). Learning: H is zero wherever the take's score has the key
silent, so each key's template learns what that key sounds like. Hearing: W fixed,
H fitted from uniform; a key sounds at a step when its activation exceeds ABSOLUTE
and RELATIVE times the step's largest, held by a majority of 5 steps; a run of 4
steps or more is a note. DATASET: as for feature_probe.py (a piano dataset of the
semitone set, its takes at hand). Runs with /usr/bin/python3 (numpy).

Since session 18 the core hears this way too (native/features/heard_notes.h, the
shipped piano pair's second network). It is warm-started, every second step, and
gated against noise. `warm_activations` and `heard_keys` are its numpy oracle
(tests/python/test_heard_notes.py), and `learn` makes its templates
(scripts/build_models.sh).
"""
import json
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import feature_probe as fp  # noqa: E402

KEYS = fp.BANDS
NOISE = 4         # components active at every step: the room's noise, a soundfont's hiss
LEARN_EVERY = 3   # learning uses every third step (the window spans 9)
EPS = 1e-9
ABSOLUTE, RELATIVE = 256.0, 0.4  # chosen on the training takes (session 17): the best F1 of key-steps there
# Keys never heard (MIDI): native/features/heard_notes.h, HearingOptions::ignored_keys (session 19).
IGNORED_KEYS = (21, 22, 23, 24, 25, 27, 28, 30, 103, 107, 108)


def magnitude(features):
    """[bands × steps] √(exp S − 1): the bands' magnitude, as the factorisation models it."""
    return np.sqrt(np.expm1(np.maximum(features[:, :KEYS].astype(np.float64), 0.0))).T


def harmonic_templates():
    """The start of learning: each key 1 at its fundamental and 1 / 2i at the i-th partial of fp.HARMONICS,
    the noise components 0.1 in every band, all plus 0.001 (nothing starts at 0, where an update would keep it)."""
    W = np.zeros((KEYS, KEYS + NOISE))
    for k in range(KEYS):
        W[k, k] = 1.0
        for i, h in enumerate(fp.HARMONICS, start=1):
            if k + h < KEYS:
                W[k + h, k] = 1.0 / (2 * i)
    W[:, KEYS:] = 0.1
    return W + 1e-3


def update_activations(W, V, H):
    """H ← H ⊙ Wᵀ(V / WH) / Wᵀ1."""
    H *= (W.T @ (V / (W @ H + EPS))) / (W.sum(axis=0)[:, None] + EPS)


def update_templates(W, V, H):
    """W ← W ⊙ (V / WH)Hᵀ / 1Hᵀ, then each template scaled to a peak of 1 (H the other way)."""
    W *= ((V / (W @ H + EPS)) @ H.T) / (H.sum(axis=1)[None, :] + EPS)
    peak = W.max(axis=0) + EPS
    W /= peak
    H *= peak[:, None]


def score_rolls(dataset):
    """(sequence, its features, [steps × 88] keys the take's score has sounding) for each sequence."""
    roll_of = fp.probe_features(dataset, "score", None)
    for seq in fp.read_index(dataset)["sequences"]:
        features = np.load(os.path.join(dataset, seq["features"]))
        yield seq, features, roll_of(seq, features)[:, :KEYS] > 0


def learn(dataset, iterations=60):
    parts = [(magnitude(f[::LEARN_EVERY]), sounding[::LEARN_EVERY].T) for _, f, sounding in score_rolls(dataset)]
    V = np.concatenate([v for v, _ in parts], axis=1)
    mask = np.concatenate([m for _, m in parts], axis=1)
    H = np.vstack([mask, np.ones((NOISE, mask.shape[1]), bool)]) * V.mean()
    W = harmonic_templates()
    for _ in range(iterations):
        update_activations(W, V, H)
        update_templates(W, V, H)
    return W


def activations(features, W, iterations=80):
    """[steps × 88] each key's activation in a sequence, the templates fixed."""
    V = magnitude(features)
    H = np.full((W.shape[1], V.shape[1]), V.mean() + EPS)
    for _ in range(iterations):
        update_activations(W, V, H)
    return H[:KEYS].T


def warm_activations(features, W, iterations=7, first_iterations=80, every=2):
    """[steps × 88 + NOISE] the activations as a2b hears them (native/features/heard_notes.h), the
    oracle of its test: every `every`-th step, the first from its mean magnitude with first_iterations
    updates, each later one from the analysed step before plus 0.001 of its mean with `iterations`;
    the steps between linear between their analysed neighbours, those after the last held."""
    V = magnitude(features)
    T = V.shape[1]
    H = np.empty((W.shape[1], T))
    colsum = W.sum(axis=0)[:, None] + EPS
    h = None
    for t in range(0, T, every):
        v = V[:, t:t + 1]
        h = np.full((W.shape[1], 1), v.mean() + EPS) if h is None else h + (1e-3 * v.mean() + EPS)
        for _ in range(first_iterations if t == 0 else iterations):
            h *= (W.T @ (v / (W @ h + EPS))) / colsum
        H[:, t:t + 1] = h
    analysed = np.arange(0, T, every)
    for c in range(W.shape[1]):
        H[c] = np.interp(np.arange(T), analysed, H[c, analysed])  # held beyond the last
    return H.T


def sounding(activation, absolute=ABSOLUTE, relative=RELATIVE):
    """Keys heard at each step: above both thresholds, then held by a majority of 5 steps."""
    return fp.held_by_majority((activation > absolute) & (activation > relative * activation.max(axis=1, keepdims=True)))


def heard_keys(activation, W, absolute=ABSOLUTE, relative=RELATIVE, max_noise_share=0.2, noise_steps=12):
    """Keys heard at each step as a2b hears them (native/features/heard_notes.h), the oracle of its
    test: `sounding` of the keys' activations [steps × 88 + NOISE], except at steps around which (±
    noise_steps) the noise components make more than max_noise_share of the modelled magnitude."""
    part = activation * W.sum(axis=0)
    all_ = part.sum(axis=1)
    share = np.where(all_ > 0, part[:, KEYS:].sum(axis=1) / np.where(all_ > 0, all_, 1.0), 0.0)
    cumulative = np.concatenate([[0.0], np.cumsum(share)])
    steps = np.arange(len(share))
    a, b = np.maximum(steps - noise_steps, 0), np.minimum(steps + noise_steps + 1, len(share))
    noisy = cumulative[b] - cumulative[a] > max_noise_share * (b - a)
    keys = activation[:, :KEYS]
    heard = (keys > absolute) & (keys > relative * keys.max(axis=1, keepdims=True)) & ~noisy[:, None]
    return fp.held_by_majority(heard)


def score(dataset, W):
    pairs = [(activations(f, W), truth) for _, f, truth in score_rolls(dataset)]
    act, truth = np.concatenate([a for a, _ in pairs]), np.concatenate([t for _, t in pairs])
    print("%d steps, %d key-steps sounding in the scores" % (len(act), truth.sum()))
    for absolute in (32.0, 64.0, 128.0, 256.0, 512.0):
        for relative in (0.2, 0.3, 0.4, 0.5):
            keys = sounding(act, absolute, relative)
            hit = (keys & truth).sum()
            p, r = hit / max(keys.sum(), 1), hit / max(truth.sum(), 1)
            print("absolute %5.0f relative %.1f  precision %.3f recall %.3f F1 %.3f"
                  % (absolute, relative, p, r, 2 * p * r / max(p + r, EPS)))


def copy(dataset, W, out, absolute, relative):
    def features_of(seq, features):
        heard = fp.key_runs(sounding(activations(features, W), absolute, relative))
        return fp.piano_roll(fp.hands_in_context(heard), len(features), by_hand=True)
    fp.write_probe(dataset, out, features_of, "nmf_probe copy %g %g" % (absolute, relative), fp.NOTES_BY_HAND)


def templates(path):
    W = np.load(path)
    if W.shape != (KEYS, KEYS + NOISE) or not np.all(np.isfinite(W)) or W.min() < 0:
        raise ValueError("%s: not templates nmf_probe.py learn wrote (%d x %d, finite, non-negative)"
                         % (path, KEYS, KEYS + NOISE))
    return W


def main(argv):
    command = argv[1] if len(argv) > 1 else None
    if not (command in ("learn", "score") and len(argv) == 4 or command == "copy" and len(argv) in (5, 7)):
        sys.exit(__doc__)
    dataset, path = argv[2:4]
    try:
        if command == "learn":
            W = learn(dataset)
            partial = path + ".partial.npy"
            np.save(partial, W)
            try:
                os.replace(partial, path)
            except OSError:
                os.remove(partial)  # nothing half-written is left behind
                raise
        elif command == "score":
            score(dataset, templates(path))
        else:
            absolute, relative = (float(argv[5]), float(argv[6])) if len(argv) == 7 else (ABSOLUTE, RELATIVE)
            copy(dataset, templates(path), argv[4], absolute, relative)
    except KeyError as e:
        sys.exit("nmf_probe.py: %s: not an a2b dataset as a2b dataset writes it (no %s)" % (dataset, e))
    except (OSError, ValueError, RuntimeError) as e:
        sys.exit("nmf_probe.py: %s" % e)


if __name__ == "__main__":
    main(sys.argv)
