"""a2b eval end to end: a tiny learnable dataset, a short training, and the
report (its sections, the final model's error recomputed here from the
model's own predictions, the mean-pose baseline, the summary's verdicts
against their values, the plots and the video); bad input ends in one clear
sentence and writes no report."""
import json
import re
import shutil
import struct

import numpy as np
import pytest

from model_tools import read_safetensors


def write_pieces(folder, a2b_module, names, split, seed, steps=1200, instrument="piano"):
    """Sequences whose keypoints follow a smoothed mix of their features two
    steps back (the delay), so a small LSTM can learn them."""
    rng = np.random.default_rng(seed)
    mix = np.random.default_rng(0).normal(0, 30, (100, 4))  # one mapping for every piece
    folder.mkdir()
    entries = []
    for name in names:
        x = np.zeros((steps, 28), np.float32)
        for t in range(1, steps):
            x[t] = 0.8 * x[t - 1] + rng.standard_normal(28)
        ema = np.zeros((steps, 4))
        for t in range(steps):
            prev = ema[t - 1] if t else 0
            ema[t] = prev + (x[max(t - 2, 0), :4] - prev) / 8
        kp = (np.tile([960.0, 540.0], 50) + ema @ mix.T).astype(np.float32).reshape(steps, 50, 2)
        np.save(folder / f"{name}.features.npy", x)
        np.save(folder / f"{name}.keypoints.npy", kp)
        entries.append({"name": name, "features": f"{name}.features.npy", "keypoints": f"{name}.keypoints.npy",
                        "split": split})
    index = {"format": "a2b-dataset", "version": 1, "frame_rate": 96, "instrument": instrument,
             "features": a2b_module.feature_options(), "sequences": entries}
    (folder / "index.json").write_text(json.dumps(index))
    return folder


def planar_r(p, g):
    """The planar correlation of two [T, 2] trajectories (docs/metrics.md)."""
    p, g = p - p.mean(axis=0), g - g.mean(axis=0)
    return float((p * g).sum() / np.sqrt((p * p).sum() * (g * g).sum()))


def paper_error(pred, truth):
    """Per frame the RMS over the 100 coordinates, averaged over frames."""
    d = (pred - truth).reshape(len(truth), 100)
    return np.sqrt((d ** 2).mean(axis=1)).mean()


def assert_png(path):
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", path
    w, h = struct.unpack(">II", data[16:24])
    assert w > 100 and h > 100, (path, w, h)


def table_row(md, first_cell):
    """The cells of the Markdown table row that starts with `first_cell`."""
    for line in md.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if line.startswith("|") and cells[0] == first_cell:
            return cells
    raise AssertionError(f"no table row '{first_cell}' in the report:\n{md}")


@pytest.fixture(scope="module")
def trained(tmp_path_factory, a2b_module, cli):
    """A training set, a held-out set of three pieces (one in two sequences),
    the final model and one variant."""
    tmp = tmp_path_factory.mktemp("eval")
    train = write_pieces(tmp / "train", a2b_module, [f"t{i}_000" for i in range(4)], "train", seed=1)
    test = write_pieces(tmp / "test", a2b_module, ["alpha_000", "alpha_001", "beta_000", "gamma_000"], "test",
                        seed=2, steps=900)
    models = {}
    for name, k in (("final", 4), ("pca_2", 2)):
        models[name] = tmp / f"{name}.safetensors"
        r = cli("train", train, "-o", models[name], "--hidden", 24, "--batch", 10, "--epochs", 8, "--pca-k", k,
                "--lr", 0.01, "--seed", 3, "--quiet")
        assert r.returncode == 0, r.stderr
    return tmp, test, models


def test_eval_writes_the_report_and_its_numbers_hold(trained, a2b_module, cli):
    tmp, test, models = trained
    out = tmp / "report"
    r = cli("eval", "--test", test, "--out", out, "--title", "tiny eval", "--video-seconds", 2,
            "--note", "A note for the reader.", f"final={models['final']}", f"pca 2={models['pca_2']}")
    assert r.returncode == 0, r.stderr
    md = (out / "report.md").read_text()
    for section in ("# tiny eval", "## Summary", "## Test error (paper Tables 1-2)", "## Per piece (final model)",
                    "## Per body part", "## Wrist tracking and smoothness", "## Piano: fingertips at the onsets",
                    "## Fig. 7: inputs never heard in training", "## Fig. 8: correlation against lag",
                    "## Fig. 6: first PCA coefficient", "## Video"):
        assert section in md, section
    assert "A note for the reader." in md
    assert "4 sequences, 3 pieces" in md
    for piece in ("alpha", "beta", "gamma"):
        table_row(md, piece)

    # The final model's error and the mean-pose baseline, recomputed here.
    model = a2b_module.Model(str(models["final"]))
    mean_pose = read_safetensors(models["final"])[0]["pca.mean"].reshape(50, 2)
    index = json.loads((test / "index.json").read_text())
    err = base = own = steps = 0
    planar = []
    for s in index["sequences"]:
        f = np.load(test / s["features"])
        k = np.load(test / s["keypoints"])
        p = model.predict(f)
        err += paper_error(p, k) * len(k)
        base += paper_error(np.broadcast_to(mean_pose, k.shape), k) * len(k)
        own += paper_error(np.broadcast_to(k.mean(axis=0), k.shape), k) * len(k)
        steps += len(k)
        p, k = p.reshape(-1, 50, 2), k.reshape(-1, 50, 2)
        planar += [planar_r(p[:, w], k[:, w]) * len(k) for w in (4, 7)]
    err, base, own = err / steps, base / steps, own / steps
    stronger = min(base, own)
    final = table_row(md, "final")
    assert float(final[1]) == pytest.approx(err, abs=0.006), (final, err)
    assert float(table_row(md, "baseline: training mean pose")[1]) == pytest.approx(base, abs=0.006)
    assert float(table_row(md, "baseline: own mean pose")[1]) == pytest.approx(own, abs=0.006)
    assert float(final[1]) < 0.8 * base, "the learnable pieces must beat the mean pose"
    assert float(final[2]) == pytest.approx(float(final[1]) / stronger, abs=0.006)
    assert float(final[3]) == pytest.approx(float(final[1]) / base, abs=0.006)
    assert "k 4, seq_len 60" in final[5] and "data train" in final[5], final
    assert "k 2," in table_row(md, "pca 2")[5]
    other = float(table_row(md, "baseline: another piece's audio")[1])
    assert other > err

    # Every verdict of the summary agrees with its value, and the line after
    # the table names exactly the checks that are not met.
    limits = {"test error / stronger baseline": lambda v: v <= 0.7,
              "right wrist correlation": lambda v: v >= 0.7,
              "left wrist correlation": lambda v: v >= 0.7,
              "jerk ratio": lambda v: 0.5 <= v <= 2,
              "Fig. 7: worst noise / music spread": lambda v: v <= 0.2}
    missed = []
    for what, ok in limits.items():
        row = table_row(md, what)
        value = float(row[1].split()[0])  # "n/a" would fail here: every check has a value
        assert (row[3] == "met") == ok(value), row
        if row[3] != "met":
            missed.append(what)
    summary = md.split("## Summary")[1].split("## Test error")[0]
    if missed:
        line = re.search(r"Not met: (.*)\.", summary).group(1)
        assert [m for m in limits if m in line] == missed, line
    else:
        assert "All targets met." in summary
    assert float(table_row(md, "test error / stronger baseline")[1]) == pytest.approx(err / stronger, abs=0.006)
    # The wrists' check is the planar correlation, step-weighted over the sequences.
    right, left = sum(planar[0::2]) / steps, sum(planar[1::2]) / steps
    assert float(table_row(md, "right wrist correlation")[1]) == pytest.approx(right, abs=0.006)
    assert float(table_row(md, "left wrist correlation")[1]) == pytest.approx(left, abs=0.006)
    # Without --takes there is no score: the onset check is reported as not met, never as met.
    assert table_row(md, "onsets within one key width")[1:4] == ["n/a", ">= 50 %", "**not met**"]
    assert "No score metrics for:" in md
    fig8 = table_row(md, "Fig. 8 as the paper reads it")
    assert fig8[1].startswith("peak ") and fig8[3] in ("met", "**not met**")
    for noise in ("white noise", "pink noise", "brown noise", "silence", "drum loop 120 bpm"):
        table_row(md, noise)

    for png in ("fig6_pca.png", "fig7_untrained.png", "fig8_sync.png", "summary_error.png", "piece_alpha.png"):
        assert_png(out / png)
    if shutil.which("ffmpeg"):
        assert (out / "skeleton.mp4").stat().st_size > 1000
    assert "final" in r.stderr and "px" in r.stderr


def test_eval_scores_the_smoothed_stream_with_smoothing(trained, cli):
    """--smoothing HZ scores what a bake's low-pass leaves of the prediction:
    the report says so, and the jitter the raw output has is gone from the
    jerk ratio; without it the raw output is scored."""
    tmp, test, models = trained
    jerk = {}
    for name, extra in (("raw", []), ("baked", ["--smoothing", 6])):
        out = tmp / f"smoothing-{name}"
        r = cli("eval", "--test", test, "--out", out, "--video-seconds", 1, *extra, f"final={models['final']}")
        assert r.returncode == 0, r.stderr
        md = (out / "report.md").read_text()
        assert ("smoothed as `a2b bake` smooths it" in md and "6.00 Hz" in md) == (name == "baked")
        jerk[name] = float(table_row(md, "jerk ratio")[1])
    assert jerk["baked"] < 0.5 * jerk["raw"], jerk
    r = cli("eval", "--test", test, "--out", tmp / "smoothing-bad", "--smoothing", "0.1", f"final={models['final']}")
    assert r.returncode == 1 and "--smoothing" in r.stderr and r.stderr.count("\n") <= 2, r.stderr
    assert not (tmp / "smoothing-bad").exists()


def test_eval_bad_input_gives_one_clear_sentence_and_no_report(trained, a2b_module, cli, tmp_path):
    tmp, test, models = trained
    final = f"final={models['final']}"

    def refused(*args, says):
        out = tmp_path / "out"
        r = cli("eval", *args)
        assert r.returncode == 1, r.stderr
        assert all(s in r.stderr for s in says), r.stderr
        assert r.stderr.count("\n") <= 2 and "Traceback" not in r.stderr and "terminate" not in r.stderr, r.stderr
        assert not (out / "report.md").exists()

    out = tmp_path / "out"
    refused("--out", out, final, says=["--test"])
    refused("--test", test, "--out", out, says=["NAME=MODEL"])
    refused("--test", tmp_path, "--out", out, final, says=[str(tmp_path)])
    garbage = tmp_path / "garbage.safetensors"
    garbage.write_bytes(b"\x10\x00\x00\x00\x00\x00\x00\x00{not json at all")
    refused("--test", test, "--out", out, f"final={garbage}", says=["garbage.safetensors"])
    refused("--test", test, "--out", out, f"final={tmp_path / 'missing.safetensors'}", says=["missing.safetensors"])
    refused("--test", test, "--out", out, f"={models['final']}", says=["NAME=MODEL"])
    one = write_pieces(tmp_path / "one", a2b_module, ["solo_000", "solo_001"], "test", seed=4, steps=300)
    refused("--test", one, "--out", out, final, says=["one piece", "solo", "at least two"])
    violin = write_pieces(tmp_path / "violin", a2b_module, ["a_000", "b_000"], "test", seed=5, steps=300,
                          instrument="violin")
    refused("--test", violin, "--out", out, final, says=["piano model", "violin dataset"])


@pytest.mark.parametrize("instrument", ["piano", "violin"])
def test_eval_with_takes_reports_the_score_metrics(tmp_path, cli, instrument):
    """Real takes of the synthetic performer with their scores: the score metrics
    are computed (numbers, not n/a), and a model trained on other takes of the
    same performer tracks the truth better than a constant would."""
    def synth(name, seed, split):
        r = cli("synth", "--instrument", instrument, "--generate", 16, "--seed", seed, "--split", split,
                "--out", tmp_path / split / name, "--quiet")
        assert r.returncode == 0, r.stderr

    for i in range(3):
        synth(f"train{i}", 20 + i, "train")
    for i in range(2):
        synth(f"piece{i}", 40 + i, "test")
    for split in ("train", "test"):
        r = cli("dataset", tmp_path / split, "--reference", tmp_path / "train" / "train0", "-o", tmp_path / f"{split}.data",
                "--quiet")
        assert r.returncode == 0, r.stderr
    model = tmp_path / "m.safetensors"
    r = cli("train", tmp_path / "train.data", "-o", model, "--instrument", instrument, "--hidden", 24, "--epochs", 3,
            "--pca-k", 4, "--seed", 1, "--quiet")
    assert r.returncode == 0, r.stderr
    out = tmp_path / "report"
    r = cli("eval", "--test", tmp_path / "test.data", "--takes", tmp_path / "test", "--out", out, "--video-seconds", 1,
            f"final={model}")
    assert r.returncode == 0, r.stderr
    md = (out / "report.md").read_text()
    assert "No score metrics" not in md
    if instrument == "piano":
        row = table_row(md, "onsets within one key width")
        assert row[1].endswith("%") and 0 <= float(row[1].split()[0]) <= 100, row
        floor = float(re.search(r"the truth itself against the same keys: ([0-9.]+) key widths", md).group(1))
        assert floor < 0.5, "the truth's fingertips sit on the fitted keys"
    else:
        row = table_row(md, "bow-change F1 (the model's right wrist)")
        assert 0 <= float(row[1]) <= 1, row
        truth_share = float(re.search(r"the truth itself by the same rule: ([0-9.]+) %", md).group(1))
        assert truth_share > 60, "the bow angle of the truth says its string"
        # The reference row, recomputed: the truth with the right wrist's and
        # hand's travel along the bow (the wrist's principal axis) at its mean.
        errors, steps = [], []
        for entry in json.loads((tmp_path / "test.data" / "index.json").read_text())["sequences"]:
            g = np.load(tmp_path / "test.data" / entry["keypoints"]).astype(np.float64).reshape(-1, 50, 2)
            w = g[:, 4] - g[:, 4].mean(axis=0)
            u = np.linalg.eigh(w.T @ w)[1][:, -1]
            blind = g.copy()
            blind[:, [4] + list(range(8, 29))] -= (w @ u)[:, None, None] * u
            errors.append(paper_error(blind, g)), steps.append(len(g))
        row = table_row(md, "reference: the truth without the bow's direction")
        assert float(row[1]) == pytest.approx(np.average(errors, weights=steps), abs=0.01), row
        assert float(row[2]) < 1, "all but the bow's travel is the truth: better than sitting still"
    for piece in ("piece0", "piece1"):
        cells = table_row(md, piece)
        assert "n/a" not in cells, cells

    # --takes that is not a folder: one sentence, no report.
    bad = tmp_path / "bad"
    r = cli("eval", "--test", tmp_path / "test.data", "--takes", tmp_path / "nothing", "--out", bad, f"final={model}")
    assert r.returncode == 1 and "--takes" in r.stderr and not (bad / "report.md").exists(), r.stderr
