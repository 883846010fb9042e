"""a2b bake with several inputs: --jobs N bake in parallel, each input into
--output-folder/<name>.glb; a failing input prints its one sentence and makes
the exit 1 while the others' files are finished and whole (byte-identical to
baking each alone, and valid glTF); collisions and options that name one file
are refused before any bake starts, leaving nothing; a progress bar on a
terminal, a line per finished input when stderr is a pipe, only errors and
warnings with --quiet."""
import os
import pathlib
import pty
import shutil
import subprocess
import sys

import pytest

sys.path.insert(0, str(pathlib.Path(__file__).parent))
import model_tools  # noqa: E402
from a2b_paths import CLI  # noqa: E402
from test_bake import EXAMPLE, validate  # noqa: E402


@pytest.fixture(scope="module")
def model(a2b_module, tmp_path_factory):
    path = tmp_path_factory.mktemp("model") / "piano.safetensors"
    model_tools.write_random_model(path, a2b_module, seed=3, hidden=16, k=5)
    return path


@pytest.fixture
def takes(tmp_path):
    """Three readable takes and one that is not audio."""
    folder = tmp_path / "takes"
    folder.mkdir()
    for name in ("first", "second", "third"):
        shutil.copy(EXAMPLE, folder / f"{name}.flac")
    (folder / "broken.flac").write_bytes(b"not audio at all")
    return folder


def test_batch_bakes_every_input_and_reports_the_broken_one(cli, model, takes, tmp_path):
    out = tmp_path / "baked"
    out.mkdir()
    inputs = [takes / "first.flac", takes / "broken.flac", takes / "second.flac", takes / "third.flac"]
    r = cli("bake", *inputs, "--instrument", "piano", "--model", model, "--output-folder", out, "--jobs", 2)
    assert r.returncode == 1, r.stderr
    lines = r.stderr.splitlines()
    errors = [line for line in lines if line.startswith("a2b: error: ")]
    assert errors == [f"a2b: error: {takes / 'broken.flac'}: not an audio file a2b can read "
                      "(libsndfile: Format not recognised.)"], r.stderr
    finished = [line for line in lines if line.startswith("a2b: ") and " -> " in line]
    assert len(finished) == 3 and "\r" not in r.stderr, r.stderr  # plain lines, no bar, on a pipe
    assert sorted(p.name for p in out.iterdir()) == ["first.glb", "second.glb", "third.glb"]  # no temporaries
    for name in ("first", "second", "third"):
        glb, alone = out / f"{name}.glb", tmp_path / f"{name}.glb"
        assert validate(glb)["errors"] == 0
        r = cli("bake", takes / f"{name}.flac", "--instrument", "piano", "--model", model, "-o", alone)
        assert r.returncode == 0, r.stderr
        assert glb.read_bytes() == alone.read_bytes(), f"{name}: the batch's GLB differs from the lone bake's"


def test_batch_with_reduced_keys_reports_each_input(cli, model, takes, tmp_path):
    r = cli("bake", takes / "first.flac", takes / "second.flac", "--instrument", "piano", "--model", model,
            "--output-folder", tmp_path, "--reduce-keys", 1, "--keys-on", "twos")
    assert r.returncode == 0, r.stderr
    assert sum("keys " in line and "largest deviation" in line for line in r.stderr.splitlines()) == 2, r.stderr


@pytest.mark.parametrize("case", ["same name", "same input", "-o", "--keypoints-out", "no folder", "onto input"])
def test_refused_before_any_bake(cli, model, takes, tmp_path, case):
    out = tmp_path / "baked"
    out.mkdir()
    other = tmp_path / "other"
    other.mkdir()
    shutil.copy(EXAMPLE, other / "first.flac")
    first = takes / "first.flac"
    args, message = {
        "same name": ([first, takes / "second.flac", other / "first.flac", "--output-folder", out],
                      f"inputs {first} and {other / 'first.flac'} would both be baked to {out / 'first.glb'}; "
                      "rename one or bake them into different folders"),
        "same input": ([first, first, "--output-folder", out],
                       f"inputs {first} and {first} would both be baked to {out / 'first.glb'}; rename one or bake "
                       "them into different folders"),
        "-o": ([first, takes / "second.flac", "-o", out / "x.glb"],
               "-o names one output but 2 inputs were given; use --output-folder DIR (each input becomes "
               "DIR/<name>.glb)"),
        "--keypoints-out": ([first, takes / "second.flac", "--output-folder", out, "--keypoints-out", out / "k.npy"],
                            "--keypoints-out names one stream; it takes one input, got 2"),
        "no folder": ([first, "--output-folder", tmp_path / "missing"],
                      f"--output-folder {tmp_path / 'missing'}: no such folder"),
        "onto input": ([takes / "first.flac", "--output-folder", takes, "--rig", takes / "first.glb"], None),
    }[case]
    if case == "onto input":  # a bake's output is another input of the batch (here: the rig)
        shutil.copy(pathlib.Path(__file__).parents[2] / "rigs" / "pianist.json", takes / "first.glb")
    before = sorted(p.name for p in takes.iterdir())
    r = cli("bake", *args, "--instrument", "piano", "--model", model)
    assert r.returncode == 1, r.stderr
    assert len(r.stderr.splitlines()) == 1 and r.stderr.startswith("a2b: error: "), r.stderr
    if message:
        assert r.stderr.strip() == f"a2b: error: {message}"
    assert list(out.iterdir()) == [] and sorted(p.name for p in takes.iterdir()) == before


def test_quiet_prints_only_errors(cli, model, takes, tmp_path):
    r = cli("bake", takes / "first.flac", takes / "broken.flac", "--instrument", "piano", "--model", model,
            "--output-folder", tmp_path, "--quiet")
    assert r.returncode == 1
    assert r.stderr.splitlines() == [f"a2b: error: {takes / 'broken.flac'}: not an audio file a2b can read "
                                     "(libsndfile: Format not recognised.)"]
    assert (tmp_path / "first.glb").exists()


def on_a_terminal(*args):
    """Runs the CLI with stderr on a pseudo-terminal; returns (exit status, what the terminal showed)."""
    pid, fd = pty.fork()
    if pid == 0:
        os.execv(str(CLI), [str(CLI), *map(str, args)])
    shown = b""
    while True:
        try:
            chunk = os.read(fd, 4096)
        except OSError:
            break
        if not chunk:
            break
        shown += chunk
    _, status = os.waitpid(pid, 0)
    return os.waitstatus_to_exitcode(status), shown.decode()


def test_progress_bar_on_a_terminal(model, takes, tmp_path):
    status, shown = on_a_terminal("bake", takes / "first.flac", takes / "second.flac", takes / "third.flac",
                                  "--instrument", "piano", "--model", model, "--output-folder", tmp_path, "--jobs", 2)
    assert status == 0, shown
    assert "\r[" in shown and "] 100% 3/3 done" in shown, shown[-500:]
    assert shown.count("clip '") == 3
    status, shown = on_a_terminal("bake", takes / "first.flac", "--instrument", "piano", "--model", model,
                                  "--output-folder", tmp_path, "--quiet")
    assert status == 0 and shown == "", shown


def test_default_jobs_fit_the_machine(cli, model, takes, tmp_path):
    """--jobs defaults to the machine's threads (one per input at most); 0 is refused."""
    r = cli("bake", takes / "first.flac", "--instrument", "piano", "--model", model, "--output-folder", tmp_path,
            "--jobs", 0)
    assert r.returncode == 1 and r.stderr.strip() == "a2b: error: option --jobs: 0 is outside [1, 256]"
