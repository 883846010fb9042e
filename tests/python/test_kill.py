"""Nothing lost when a2b is killed (issue 7, part 4): SIGKILL during
`a2b train`'s checkpoint write and during `a2b bake`'s GLB write leaves the
previous file byte for byte under its final name and no partial file there;
the killed writer's temporary (".<name>.tmp-<pid>-<n>", the only name a
partial output ever has) is removed by the next run; a training run killed
after a checkpoint resumes from it and ends with exactly the weights of a run
that was never stopped.

The kills use real timing, no test hook: the test watches the output folder
and kills the moment the writer's temporary file holds bytes, so the kill
lands while they are being written (the partial temporary is still there
afterwards: that is how the test knows it hit the window). A kill that came too late
(the rename won the race) is retried with a fresh run."""
import os
import signal
import subprocess
import time

import numpy as np
import pytest

from a2b_paths import CLI, ROOT
from audio_tools import write_wav16
from model_tools import read_safetensors, write_random_model
from test_train_cli import write_dataset

TRAIN = ["--batch", "10", "--pca-k", "4", "--lr", "0.01", "--seed", "3", "--patience", "100", "--quiet"]
ATTEMPTS = 8
DEADLINE_S = 300  # a run that shows no checkpoint by then is a failure, not a wait


def temporaries(folder, name):
    return sorted(p.name for p in folder.iterdir() if p.name.startswith(f".{name}.tmp-"))


def writing(folder, name):
    """True while a temporary for `name` holds bytes: the write itself (not
    a2b bake's empty probe of the output folder at its start)."""
    for temp in temporaries(folder, name):
        try:
            if (folder / temp).stat().st_size > 0:
                return True
        except FileNotFoundError:
            pass
    return False


def start(args, cwd):
    return subprocess.Popen([str(CLI), *map(str, args)], cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)


def kill_when_writing(proc, folder, name):
    """Waits until `name` exists under its final name, remembers its bytes,
    then kills `proc` as soon as its next temporary for `name` appears.
    Returns (bytes before the kill, True when the kill hit the write), or
    None when the process ended first."""
    final = folder / name
    seen, start_time = None, time.monotonic()
    while proc.poll() is None and time.monotonic() - start_time < DEADLINE_S:
        try:
            stat = final.stat()
        except FileNotFoundError:
            stat = None
        if stat is not None and (seen is None or stat.st_ino != seen[0]):
            seen = (stat.st_ino, final.read_bytes())
            if os.stat(final).st_ino != seen[0]:
                seen = None  # replaced while being read: take the next one
            continue
        if seen is not None and writing(folder, name):
            os.kill(proc.pid, signal.SIGKILL)
            proc.wait()
            hit = writing(folder, name) and final.stat().st_ino == seen[0]
            return seen[1], hit
        time.sleep(0.0005)
    if proc.poll() is None:
        proc.kill()
        proc.wait()
        pytest.fail(f"no {name} after {DEADLINE_S} s")
    return None


def tensors_of(path):
    tensors, meta = read_safetensors(path)
    return {k: v for k, v in tensors.items()}, meta


# --- a2b train -------------------------------------------------------------


@pytest.fixture(scope="module")
def dataset(a2b_module, tmp_path_factory):
    return write_dataset(tmp_path_factory.mktemp("kill") / "data", a2b_module, steps=3000)


@pytest.mark.parametrize("network", [[], ["--bidirectional"], ["--ema-decay", "0.99"]],
                         ids=["causal", "bidirectional", "weight-average"])
def test_train_killed_after_a_checkpoint_resumes_to_the_same_weights(dataset, tmp_path, network):
    """Uninterrupted run vs. a run killed after its first checkpoint and
    started again with the same command: identical tensors, curve and
    best epoch (batch order and dropout are functions of seed and epoch)."""
    args = ["train", dataset, "-o", "m.safetensors", *network, "--hidden", "96", "--epochs", "8", *TRAIN]
    reference, killed = tmp_path / "reference", tmp_path / "killed"
    reference.mkdir(), killed.mkdir()
    r = subprocess.run([str(CLI), *map(str, args)], cwd=reference, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert not (reference / "m.checkpoint.safetensors").exists(), "a finished run removes its checkpoint"

    for _ in range(ATTEMPTS):
        proc = start(args, killed)
        checkpoint = killed / "m.checkpoint.safetensors"
        while proc.poll() is None and not checkpoint.exists():
            time.sleep(0.001)
        if proc.poll() is None:
            os.kill(proc.pid, signal.SIGKILL)
            proc.wait()
        if checkpoint.exists():
            break
    else:
        pytest.fail("every run ended before it could be killed")
    epoch = int(read_safetensors(checkpoint)[1]["epoch"])
    assert 1 <= epoch < 8

    resumed = subprocess.run([str(CLI), *map(str, args[:-1])], cwd=killed, capture_output=True, text=True)
    assert resumed.returncode == 0, resumed.stderr
    assert f"resuming from m.checkpoint.safetensors after epoch {epoch}" in resumed.stderr, resumed.stderr
    assert f"epoch {epoch:3d} " not in resumed.stderr and f"epoch {epoch + 1:3d} " in resumed.stderr
    assert not checkpoint.exists()
    want, want_meta = tensors_of(reference / "m.safetensors")
    got, got_meta = tensors_of(killed / "m.safetensors")
    assert sorted(got) == sorted(want)
    for name in want:
        assert np.array_equal(got[name], want[name]), f"tensor {name} differs after the resume"
    for key in ("epoch", "validation_loss", "validation_error_px", "test_error_px"):
        assert got_meta[key] == want_meta[key], key
    strip_seconds = lambda text: [line.rsplit(",", 1)[0] for line in text.splitlines()]
    assert strip_seconds((killed / "m.curve.csv").read_text()) == strip_seconds((reference / "m.curve.csv").read_text())


def test_train_killed_while_writing_its_checkpoint_keeps_the_previous_one(dataset, tmp_path):
    """A 17 MB checkpoint (LSTM 512 with Adam's moments) gives the kill a
    window of milliseconds; the checkpoint under the final name must be the
    previous epoch's, byte for byte, and resuming must work from it."""
    def args(epochs):
        return ["train", dataset, "-o", "m.safetensors", "--hidden", "512", "--epochs", str(epochs), *TRAIN]

    name = "m.checkpoint.safetensors"
    for attempt in range(ATTEMPTS):
        for p in tmp_path.iterdir():
            p.unlink()
        outcome = kill_when_writing(start(args(30), tmp_path), tmp_path, name)
        assert outcome is not None, "the run ended before a second checkpoint"
        before, hit = outcome
        after = (tmp_path / name).read_bytes()
        if hit:
            break
    else:
        pytest.fail(f"{ATTEMPTS} kills all came after the rename")
    print(f"killed during the checkpoint write on attempt {attempt + 1}; left {temporaries(tmp_path, name)}")
    assert after == before, "the checkpoint under its final name changed"
    tensors, meta = read_safetensors(tmp_path / name)  # complete and readable
    assert meta["format"] == "a2b-training-checkpoint"
    assert all(np.isfinite(t).all() for t in tensors.values())

    one_more = args(int(meta["epoch"]) + 1)[:-1]  # not --quiet: the resume is reported
    resumed = subprocess.run([str(CLI), *map(str, one_more)], cwd=tmp_path, capture_output=True, text=True)
    assert resumed.returncode == 0, resumed.stderr
    assert f"after epoch {meta['epoch']}" in resumed.stderr
    assert [p.name for p in tmp_path.iterdir() if ".tmp-" in p.name] == [], "the next run removes stale temporaries"


def test_resume_refuses_a_checkpoint_of_another_run(dataset, tmp_path):
    args = ["train", dataset, "-o", tmp_path / "m.safetensors", "--hidden", "16", *TRAIN]
    proc = start([*args, "--epochs", "1000"], tmp_path)
    checkpoint = tmp_path / "m.checkpoint.safetensors"
    while proc.poll() is None and not checkpoint.exists():
        time.sleep(0.001)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    assert checkpoint.exists()
    other = [a if a != "3" else "4" for a in args]  # --seed 4
    r = subprocess.run([str(CLI), *map(str, other)], capture_output=True, text=True)
    assert r.returncode == 1
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"a2b: error: {checkpoint}: cannot resume training"), r.stderr
    assert "seed = 3, this run has seed = 4" in lines[0] and "--restart" in lines[0]
    r = subprocess.run([str(CLI), *map(str, other), "--restart", "--epochs", "2"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert read_safetensors(tmp_path / "m.safetensors")[1]["hyperparameters"].endswith("seed=4 delay_ms=24 validation=pieces")
    assert not checkpoint.exists()


# --- a2b bake --------------------------------------------------------------


def long_take(path, minutes):
    rate = 44100
    t = np.arange(rate * 10) / rate
    phrase = 0.3 * np.sin(2 * np.pi * 220 * t) * (0.5 + 0.5 * np.sin(2 * np.pi * 0.5 * t))
    write_wav16(path, np.tile(phrase, 6 * minutes), rate)
    return path


def test_bake_killed_while_writing_its_glb_keeps_the_previous_one(a2b_module, tmp_path):
    """A 20-minute bake writes a ~20 MB GLB; killed during that write, the
    previous GLB (of another recording) stays under the final name."""
    model = write_random_model(tmp_path / "tiny.safetensors", a2b_module, seed=3, hidden=16, k=5)
    audio = long_take(tmp_path / "take.wav", 20)
    out = tmp_path / "out" / "take.glb"
    out.parent.mkdir()
    first = subprocess.run([str(CLI), "bake", ROOT / "examples" / "piano_phrase.flac", "--instrument", "piano",
                            "--model", model, "-o", out], capture_output=True, text=True)
    assert first.returncode == 0, first.stderr
    previous = out.read_bytes()
    args = ["bake", audio, "--instrument", "piano", "--model", model, "-o", out]
    for attempt in range(ATTEMPTS):
        outcome = kill_when_writing(start(args, tmp_path), out.parent, out.name)
        assert outcome is not None, "the bake ended before its GLB was written"
        before, hit = outcome
        if hit:
            break
        out.write_bytes(previous)  # the kill came after the rename: put the old clip back and retry
    else:
        pytest.fail(f"{ATTEMPTS} kills all came after the rename")
    print(f"killed during the GLB write on attempt {attempt + 1}; left {temporaries(out.parent, out.name)}")
    assert before == previous and out.read_bytes() == previous
    assert temporaries(out.parent, out.name), "the killed writer's temporary is the only partial file"

    done = subprocess.run([str(CLI), *map(str, args)], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert sorted(p.name for p in out.parent.iterdir()) == ["take.glb"], "the next bake removed the stale temporary"
    assert out.read_bytes()[:4] == b"glTF" and out.read_bytes() != previous
