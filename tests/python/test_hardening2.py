"""Issue 17, "Hardening II", from the outside: a user's shell running the CLI.
docs/hardening.md ("Hardening II") maps each numbered case to its test here.
Every refusal is one `a2b: error:` sentence with exit 1 and leaves no output;
no output may land on an input; valid streamed and non-UTF-8-named files work."""
import hashlib
import json
import os
import shutil
import struct
import subprocess

import numpy as np
import pytest

from a2b_paths import CLI, ROOT
from model_tools import metadata, random_tensors, write_random_model, write_safetensors

EXAMPLE = ROOT / "examples" / "piano_phrase.flac"
MIDI = ROOT / "examples" / "piano_phrase.mid"


def refused(result, *words):
    """Exit 1, exactly one line of stderr, `a2b: error: …` holding `words`."""
    assert result.returncode == 1, (result.returncode, result.stderr)
    lines = [line for line in result.stderr.strip().splitlines() if line.startswith("a2b:")]
    assert len(lines) == 1 and lines[0].startswith("a2b: error: "), result.stderr
    for w in words:
        assert w in lines[0], (w, lines[0])
    return lines[0]


def digest(path):
    """The bytes of a file, or of every file below a folder, as one hash."""
    h = hashlib.sha256()
    paths = [path] if path.is_file() else sorted(p for p in path.rglob("*") if p.is_file())
    for p in paths:
        h.update(str(p.relative_to(path.parent)).encode(errors="surrogateescape"))
        h.update(p.read_bytes())
    return h.hexdigest()


def tree(folder):
    return sorted(str(p.relative_to(folder)) for p in folder.rglob("*"))


@pytest.fixture(scope="module")
def files(tmp_path_factory, a2b_module, cli):
    """Every kind of input a command reads: audio, models, a rig, keypoints, a
    MIDI file, a soundfont, a take, a dataset of two pieces."""
    d = tmp_path_factory.mktemp("inputs")
    f = {"audio": d / "a.flac", "model": d / "piano.safetensors", "rig": d / "pianist.json", "midi": d / "s.mid"}
    shutil.copy(EXAMPLE, f["audio"])
    shutil.copy(ROOT / "rigs" / "pianist.json", f["rig"])
    shutil.copy(MIDI, f["midi"])
    write_random_model(f["model"], a2b_module, seed=3, hidden=16, k=5)
    f["violin_model"] = d / "violin.safetensors"
    write_safetensors(f["violin_model"], random_tensors(3, 16, 5), metadata(a2b_module, instrument="violin"))
    f["keypoints"] = d / "k.npy"
    r = cli("predict", f["audio"], "--model", f["model"], "-o", f["keypoints"])
    assert r.returncode == 0, r.stderr
    f["soundfont"] = d / "sf.sf2"
    shutil.copy("/usr/share/sounds/sf2/TimGM6mb.sf2", f["soundfont"])
    f["take"] = d / "take"
    r = cli("synth", "--generate", 3, "--seed", 2, "--out", f["take"], "--quiet")
    assert r.returncode == 0, r.stderr
    f["take2"] = d / "take2"
    r = cli("synth", "--generate", 3, "--seed", 5, "--out", f["take2"], "--quiet", "--split", "test")
    assert r.returncode == 0, r.stderr
    f["dataset"] = d / "ds"
    r = cli("dataset", f["take"], f["take2"], "-o", f["dataset"], "--quiet", "--min-segment", 0.5)
    assert r.returncode == 0, r.stderr
    return f


# --- 1. no output on an input ----------------------------------------------

def output_at_input_cases():
    """(command line, the input it points an output at): every command with
    each of its outputs pointed at each of its inputs."""
    A, M, R, K = "{audio}", "{model}", "{rig}", "{keypoints}"
    bake = ["bake", A, "--instrument", "piano", "--model", M, "--rig", R, "-o", "{fresh}/o.glb"]
    cases = [
        (["features", A, "-o", A], "audio"),
        (["predict", A, "--model", M, "-o", A], "audio"),
        (["predict", A, "--model", M, "-o", M], "model"),
        (["predict", A, "--model", M, "--format", "openpose", "-o", A], "audio"),
        (["predict", A, "--model", M, "--format", "openpose", "-o", "{audio_folder}"], "audio"),
        (bake + ["--keypoints-out", A], "audio"),
        (bake + ["--keypoints-out", M], "model"),
        (bake + ["--keypoints-out", R], "rig"),
        (["bake", A, "--instrument", "piano", "--keypoints", K, "--rig", R, "-o", "{fresh}/o.glb", "--keypoints-out", K],
         "keypoints"),
        (["bake", "{audio_glb}", "--instrument", "piano", "--model", M, "-o", "{audio_glb}"], "audio_glb"),
        (["train", "{dataset}", "-o", "{dataset}/index.json", "--epochs", 1], "dataset"),
        (["train", "{dataset}", "-o", "{dataset}/new.safetensors", "--epochs", 1], "dataset"),
        (["train", "{dataset}", "-o", "{fresh}/m.safetensors", "--curve", "{dataset}/c", "--epochs", 1], "dataset"),
        (["dataset", "{take}", "-o", "{take}"], "take"),
        (["dataset", "{take}", "-o", "{take}/inside"], "take"),
        (["dataset", "{take}", "--reference", "{take2}", "-o", "{take2}"], "take2"),
        (["synth", "--score", "{midi}", "--out", "{midi}"], "midi"),
        (["synth", "--generate", 2, "--soundfont", "{soundfont}", "--out", "{soundfont}"], "soundfont"),
        (["eval", "--test", "{dataset}", "--out", "{dataset}", "m={model}"], "dataset"),
        (["eval", "--test", "{dataset}", "--out", "{model}", "m={model}"], "model"),
        (["solve-report", "--score", "{midi}", "--instrument", "piano", "-o", "{midi}"], "midi"),
        (["solve-report", "--score", "{midi}", "--instrument", "piano", "--rig", R, "-o", "{fresh}/r.json",
          "--markdown", R], "rig"),
        (["solve-report", "--score", "{midi}", "--instrument", "piano", "--keypoints", K, "-o", "{fresh}/r.json",
          "--markdown", K], "keypoints"),
    ]
    return [pytest.param(args, target, id=f"{i:02d}-{args[0]}-{target}") for i, (args, target) in enumerate(cases)]


@pytest.mark.parametrize("args, target", output_at_input_cases())
@pytest.mark.parametrize("spelling", ["plain", "symlink", "dotdot"])
def test_every_output_pointed_at_every_input_leaves_it_unchanged(cli, files, tmp_path, args, target, spelling):
    # A copy of the inputs for each case, so that a case that destroys one (as
    # main did) cannot make the next fail for another reason.
    shutil.copytree(files["audio"].parent, tmp_path / "in", symlinks=True)
    names = {k: tmp_path / "in" / v.relative_to(files["audio"].parent) for k, v in files.items()}
    names["audio_folder"] = tmp_path / "in"
    glb = tmp_path / "take.glb"  # a recording whose name ends in .glb, baked onto itself
    shutil.copy(EXAMPLE, glb)
    names["audio_glb"] = glb
    names["fresh"] = tmp_path / "fresh"
    names["fresh"].mkdir()
    (tmp_path / "links").mkdir()
    inputs = {k: v for k, v in names.items() if k != "fresh"}
    before = {k: digest(v) for k, v in inputs.items() if v.exists()}

    def spell(p):
        p = str(p)
        if spelling == "symlink":  # the same file through a link
            link = tmp_path / "links" / f"link{len(os.listdir(tmp_path / 'links'))}"
            os.symlink(p, link)
            return str(link)
        if spelling == "dotdot":
            return os.path.join(os.path.dirname(p), "..", os.path.basename(os.path.dirname(p)), os.path.basename(p))
        return p

    line = []
    for a in args:
        s = str(a)
        if s.startswith("{"):
            key, rest = s[1:].split("}", 1)
            # An output (after an output option) is spelled `spelling`'s way; an input as it is.
            is_output = line and line[-1] in ("-o", "--out", "--keypoints-out", "--curve", "--markdown", "--glb")
            s = (spell(names[key]) if is_output else str(names[key])) + rest
        line.append(s)
    r = cli(*line)
    assert r.returncode == 1, (line, r.stderr)
    refused(r)
    after = {k: digest(v) for k, v in inputs.items() if v.exists()}
    assert after[target] == before[target] and after == before, line
    assert tree(names["fresh"]) == []


def test_output_at_a_hard_link_of_the_input(cli, files, tmp_path):
    link = tmp_path / "same.flac"
    os.link(files["audio"], link)
    before = digest(files["audio"])
    refused(cli("features", files["audio"], "-o", link), f"-o {link}: is the input {files['audio']}")
    assert digest(files["audio"]) == before


def test_two_outputs_on_one_file(cli, files, tmp_path):
    refused(cli("bake", files["audio"], "--instrument", "piano", "--model", files["model"], "-o", tmp_path / "x.glb",
                "--keypoints-out", tmp_path / "x.glb"), "are the same file")
    assert tree(tmp_path) == []


# --- 2. eval and ffmpeg ------------------------------------------------------

def fake_program(folder, name, script):
    folder.mkdir(exist_ok=True)
    p = folder / name
    p.write_text("#!/bin/sh\n" + script + "\n")
    p.chmod(0o755)
    return folder


@pytest.mark.parametrize("ffmpeg", ["fails", "missing", "bad_audio"])
def test_eval_when_ffmpeg_fails_is_one_sentence_and_leaves_no_png(files, tmp_path, ffmpeg):
    out = tmp_path / "report"
    env = dict(os.environ)
    args = [str(CLI), "eval", "--test", str(files["dataset"]), "--out", str(out), f"m={files['model']}"]
    if ffmpeg == "fails":  # exits at once, closing the pipe a2b writes frames into
        env["PATH"] = str(fake_program(tmp_path / "bin", "ffmpeg", "exit 1")) + ":" + env["PATH"]
    elif ffmpeg == "missing":
        env["PATH"] = str(tmp_path / "empty")
    else:
        args += ["--video-audio", "/nonexistent.wav"]
    r = subprocess.run(args, capture_output=True, text=True, env=env)
    words = {"fails": "ffmpeg failed", "missing": "ffmpeg is not on PATH", "bad_audio": "/nonexistent.wav: no such file"}
    refused(r, words[ffmpeg])
    assert not out.exists(), tree(out)


# --- 3, 4. dataset: takes of one name, names that are not UTF-8 ------------

def test_two_takes_with_one_folder_name_are_both_kept(cli, files, tmp_path):
    for parent in ("a", "b"):
        (tmp_path / parent).mkdir()
    shutil.copytree(files["take"], tmp_path / "a" / "take")
    shutil.copytree(files["take2"], tmp_path / "b" / "take")
    one = tmp_path / "one"
    assert cli("dataset", tmp_path / "a" / "take", "-o", one, "--quiet", "--min-segment", 0.5).returncode == 0
    both = tmp_path / "both"
    r = cli("dataset", tmp_path / "a" / "take", tmp_path / "b" / "take", "-o", both, "--quiet", "--min-segment", 0.5)
    assert r.returncode == 0, r.stderr
    names = [s["name"] for s in json.loads((both / "index.json").read_text())["sequences"]]
    assert len(names) == len(set(names)), names
    first = json.loads((one / "index.json").read_text())["sequences"]
    assert len(names) > len(first)
    for s in first:  # the first take's data is still the first take's
        assert np.array_equal(np.load(one / s["keypoints"]), np.load(both / s["keypoints"]))


LATIN1 = os.fsdecode(b"caf\xe9")  # "café" in Latin-1: not valid UTF-8


def test_file_names_that_are_not_utf8_work(files, tmp_path):
    def cli(*args):  # a2b's messages name the files as they are: bytes
        return subprocess.run([str(CLI), *map(str, args)], capture_output=True, text=True, errors="surrogateescape")

    audio = tmp_path / f"{LATIN1}.flac"
    shutil.copy(EXAMPLE, audio)
    r = cli("features", audio, "-o", tmp_path / f"{LATIN1}.npy")
    assert r.returncode == 0, r.stderr
    side = json.loads((tmp_path / f"{LATIN1}.npy.json").read_bytes().decode("utf-8"))
    assert side["source"].endswith("caf\ufffd.flac")
    r = cli("bake", audio, "--instrument", "piano", "--model", files["model"], "-o", tmp_path / f"{LATIN1}.glb")
    assert r.returncode == 0, r.stderr
    take = tmp_path / LATIN1
    shutil.copytree(files["take"], take)
    r = cli("dataset", take, "-o", tmp_path / "ds", "--quiet", "--min-segment", 0.5)
    assert r.returncode == 0, r.stderr
    index = json.loads((tmp_path / "ds" / "index.json").read_bytes().decode("utf-8"))
    for s in index["sequences"]:
        assert s["name"].startswith("caf\ufffd_") and np.load(tmp_path / "ds" / s["keypoints"]).shape[1:] == (50, 2)
    json.loads((tmp_path / "ds" / "ingest_report.json").read_bytes().decode("utf-8"))
    r = cli("train", tmp_path / "ds", "-o", tmp_path / f"{LATIN1}.safetensors", "--epochs", 1, "--quiet", "--hidden", 8)
    assert r.returncode == 0, r.stderr


# --- 5, 6. truncated AIFF/RF64/W64 refused, streamed FLAC/WAV read ----------

def sox(*args):
    subprocess.run(["sox", *map(str, args)], check=True, capture_output=True)


def ffmpeg(*args, stdout=None):
    return subprocess.run(["ffmpeg", "-loglevel", "error", "-y", *map(str, args)], check=True, stdout=stdout,
                          stderr=subprocess.PIPE).stdout


@pytest.fixture(scope="module")
def tone(tmp_path_factory):
    d = tmp_path_factory.mktemp("tone")
    sox("-n", "-r", 48000, "-c", 1, "-b", 16, d / "tone.wav", "synth", 2, "sine", 440, "gain", -6)
    return d / "tone.wav"


@pytest.mark.parametrize("kind", ["aiff", "w64", "rf64"])
def test_truncated_aiff_rf64_and_w64_are_refused(cli, tone, tmp_path, kind):
    full = tmp_path / f"full.{kind}"
    if kind == "rf64":
        full = tmp_path / "full.wav"
        ffmpeg("-i", tone, "-rf64", "always", full)
    else:
        sox(tone, full)
    assert cli("info", full).returncode == 0
    cut = tmp_path / f"cut_{full.name}"
    cut.write_bytes(full.read_bytes()[:60000])
    refused(cli("info", cut), f"{cut}: file is truncated")
    refused(cli("features", cut, "-o", tmp_path / "f.npy"), "truncated")
    assert not (tmp_path / "f.npy").exists()


@pytest.mark.parametrize("fmt", ["flac", "wav"])
def test_files_written_to_a_pipe_are_read_to_the_end(cli, tone, tmp_path, fmt):
    streamed = tmp_path / f"streamed.{fmt}"
    streamed.write_bytes(ffmpeg("-i", tone, "-f", fmt, "-", stdout=subprocess.PIPE))  # what `ffmpeg … - | cat >` writes
    header = streamed.read_bytes()
    if fmt == "wav":
        assert header[4:8] == b"\xff\xff\xff\xff"
    else:
        assert header[18 + 4:18 + 8] == b"\x00\x00\x00\x00" and header[21] & 0x0F == 0  # total samples 0
    r = cli("info", streamed)
    assert r.returncode == 0, r.stderr
    assert "duration  2.000 s (96000 frames)" in r.stdout, r.stdout
    for path, out in ((tone, "ref.npy"), (streamed, "s.npy")):
        assert cli("features", path, "-o", tmp_path / out).returncode == 0
    assert np.array_equal(np.load(tmp_path / "ref.npy"), np.load(tmp_path / "s.npy"))


# --- 7. absurd coordinates ---------------------------------------------------

def test_absurd_coordinates_drop_their_frames(cli, files, tmp_path):
    take = tmp_path / "take"
    shutil.copytree(files["take"], take)
    frames = sorted((take / "pose").glob("*_keypoints.json"))
    for f in frames[10:14]:
        j = json.loads(f.read_text())
        j["people"][0]["pose_keypoints_2d"][0] = 3e38
        f.write_text(json.dumps(j))
    r = cli("dataset", take, "-o", tmp_path / "ds", "--min-segment", 0.1)
    assert r.returncode == 0, r.stderr
    report = json.loads((tmp_path / "ds" / "ingest_report.json").read_text())
    assert report["dropped"]["absurd_coordinates"] == 4, report["dropped"]
    for s in json.loads((tmp_path / "ds" / "index.json").read_text())["sequences"]:
        assert np.isfinite(np.load(tmp_path / "ds" / s["keypoints"])).all()


# --- 8. the model's instrument ----------------------------------------------

def test_bake_and_predict_check_the_models_instrument(cli, files, a2b_module, tmp_path):
    out = tmp_path / "o.glb"
    refused(cli("bake", files["audio"], "--instrument", "piano", "--model", files["violin_model"], "-o", out),
            "a violin model cannot bake the piano")
    for name, meta in (("none", {"instrument": ""}), ("cello", {"instrument": "cello"})):
        m = tmp_path / f"{name}.safetensors"
        write_safetensors(m, random_tensors(3, 16, 5), metadata(a2b_module, **meta))
        refused(cli("bake", files["audio"], "--instrument", "piano", "--model", m, "-o", out), str(m))
        refused(cli("predict", files["audio"], "--model", m, "-o", tmp_path / "k.npy"), str(m))
    assert tree(tmp_path) == ["cello.safetensors", "none.safetensors"]


# --- 9. failures leave no output; a folder output is replaced whole ---------

@pytest.mark.parametrize("seconds", ["0", "nan"])
def test_eval_checks_its_options_before_work(cli, files, tmp_path, seconds):
    out = tmp_path / "e"
    refused(cli("eval", "--test", files["dataset"], "--out", out, "--video-seconds", seconds, f"m={files['model']}"),
            "--video-seconds")
    assert not out.exists()


def test_train_checks_the_curve_before_training(cli, files, tmp_path):
    refused(cli("train", files["dataset"], "-o", tmp_path / "m.safetensors", "--curve", "/nonexistent/c", "--epochs", 1),
            "/nonexistent/c.csv")
    assert tree(tmp_path) == []


def test_synth_checks_the_soundfont_before_making_the_folder(cli, tmp_path):
    refused(cli("synth", "--generate", 2, "--soundfont", "/nope.sf2", "--out", tmp_path / "t"), "--soundfont /nope.sf2")
    assert tree(tmp_path) == []


def test_predict_openpose_replaces_the_folder_whole(cli, files, tmp_path):
    long_audio = tmp_path / "a.wav"
    sox(files["audio"], long_audio, "repeat", 1)
    out = tmp_path / "frames"
    assert cli("predict", long_audio, "--model", files["model"], "--format", "openpose", "-o", out).returncode == 0
    longer = len(list(out.iterdir()))
    assert cli("predict", files["audio"], "--model", files["model"], "--format", "openpose", "-o", out).returncode == 0
    names = sorted(p.name for p in out.iterdir())
    assert 0 < len(names) < longer and all(n.startswith("a_") for n in names), names[:3]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.wav", "frames"]  # no temporary or old folder
    (out / "notes.txt").write_text("mine")  # a folder holding what a2b did not write is not replaced
    refused(cli("predict", files["audio"], "--model", files["model"], "--format", "openpose", "-o", out),
            "holds 'notes.txt'")
    assert (out / "notes.txt").read_text() == "mine"


# --- 10. messages ------------------------------------------------------------

def test_pipes_devices_and_symlink_loops_are_named(cli, tmp_path):
    fifo = tmp_path / "fifo.wav"
    os.mkfifo(fifo)
    refused(cli("info", fifo), f"{fifo}: is a pipe")
    refused(cli("model", "info", fifo), f"{fifo}: is a pipe")  # (the open would wait for a writer)
    refused(cli("synth", "--score", fifo, "--out", tmp_path / "t"), f"{fifo}: is a pipe")
    refused(cli("info", "/dev/zero"), "/dev/zero: is a device")
    refused(cli("bake", EXAMPLE, "--instrument", "piano", "--rig", "/dev/zero", "-o", tmp_path / "o.glb"),
            "/dev/zero: is a device")
    r = subprocess.run([str(CLI), "info", "/dev/stdin"], input="", capture_output=True, text=True)
    refused(r, "/dev/stdin: is a pipe")
    loop = tmp_path / "loop.wav"
    os.symlink(loop, loop)
    refused(cli("info", loop), f"{loop}: a symlink loop")
    refused(cli("model", "info", loop), f"{loop}: cannot open the model file (a symlink loop")
    refused(cli("synth", "--score", loop, "--out", tmp_path / "t"), f"{loop}: cannot open the MIDI file (a symlink loop")
    take = tmp_path / "take"
    take.mkdir()
    (take / "take.json").write_text(json.dumps({"image_width": 1920, "image_height": 1080, "fps": 24,
                                                "audio": str(EXAMPLE), "keypoints": "pose"}))
    os.symlink(take / "pose", take / "pose")
    r = cli("dataset", take, "-o", tmp_path / "ds")
    refused(r)  # exit 1 with a sentence, not "internal error" with 3


@pytest.mark.parametrize("args, words", [
    (["bake", EXAMPLE, "--instrument", "piano", "-o", ".glb"], "-o .glb: names only the extension"),
    (["train", ROOT, "-o", "m.safetensors", "--lr", "0"], "option --lr: 0 is outside [1e-07, 1]"),
    (["bake", EXAMPLE, "--instrument", "piano", "--smoothing", "0"], "option --smoothing: 0 is outside [0.5, 43.2]"),
    (["bake", EXAMPLE, "--instrument", "piano", "--smoothing", "1e-30"], "option --smoothing: 1e-30 is outside"),
    (["info", "--", "-not-an-option.wav"], "-not-an-option.wav: no such file"),
], ids=["glb_stem", "lr", "smoothing_0", "smoothing_tiny", "double_dash"])
def test_messages_say_what_is_wrong(cli, tmp_path, monkeypatch, args, words):
    monkeypatch.chdir(tmp_path)
    refused(cli(*args), words)
    assert tree(tmp_path) == []


def test_a_message_quoting_a_files_bytes_is_utf8(cli, files, tmp_path):
    rig = tmp_path / "rig.json"
    rig.write_bytes(b"\xb2\xff not json")  # the JSON parser's message quotes the byte it stopped at
    refused(cli("bake", files["audio"], "--instrument", "piano", "--model", files["model"], "--rig", rig,
                "-o", tmp_path / "o.glb"), f"{rig}: not valid JSON", "last read: '\ufffd'")


def test_empty_keypoint_stream_says_how_long_it_is(cli, files, tmp_path):
    k = tmp_path / "k.npy"
    np.save(k, np.zeros((0, 50, 2), np.float32))
    refused(cli("bake", files["audio"], "--instrument", "piano", "--keypoints", k, "-o", tmp_path / "o.glb"),
            f"--keypoints {k}: holds 0 steps")


def test_a_250_character_output_name_is_written(cli, files, tmp_path):
    name = "n" * 246 + ".npy"  # the sidecar's name, + ".json", is 255 bytes: the most a name may have
    r = cli("features", files["audio"], "-o", tmp_path / name)
    assert r.returncode == 0, r.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == [name, name + ".json"]


COMMANDS = ["bake", "dataset", "eval", "features", "info", "model", "predict", "solve-report", "synth", "train"]


@pytest.mark.parametrize("command", COMMANDS)
def test_every_command_answers_help_with_its_usage(cli, command):
    for flag in ("--help", "-h"):
        r = cli(command, flag)
        assert r.returncode == 0, r.stderr
        assert r.stdout.startswith(f"usage: a2b {command} "), r.stdout


def test_guide_states_the_fps_range():
    guide = (ROOT / "docs" / "guide-cli.md").read_text()
    assert "`--fps` takes any rate," not in guide and "`--fps` takes any rate from 23.976 to 120" in guide


def test_midi_tempo_zero_is_refused(cli, tmp_path):
    track = (b"\x00\xff\x51\x03\x00\x00\x00"  # tempo: 0 µs per quarter note
             b"\x00\x90\x3c\x40\x60\x80\x3c\x40\x00\xff\x2f\x00")
    midi = tmp_path / "t0.mid"
    midi.write_bytes(b"MThd" + struct.pack(">IHHH", 6, 0, 1, 96) + b"MTrk" + struct.pack(">I", len(track)) + track)
    refused(cli("synth", "--score", midi, "--out", tmp_path / "take"), f"{midi}: track 1 sets the tempo to 0")
    assert tree(tmp_path) == ["t0.mid"]


# --- 11. never exit 3: the argument fuzzer ----------------------------------

def test_argument_fuzzer(a2b_module, tmp_path):
    """Seeded and short (tests/python/cli_fuzz.py runs it longer): every
    command, random valid and invalid options and files; exit 0 or 1, one
    sentence and no output on 1, no input changed."""
    import cli_fuzz

    files = cli_fuzz.make_inputs(tmp_path / "inputs", a2b_module)
    done, failures = cli_fuzz.fuzz(files, tmp_path / "runs", seed=17, runs=40, seconds=50, timeout=120)
    assert done > 0
    assert not failures, "\n".join(f"{why}: a2b {' '.join(line)}" for line, why in failures)


def test_a_bake_failing_after_its_keypoints_leaves_neither(files, tmp_path):
    """The keypoint stream (403 KB) is written before the GLB (680 KB): with
    files limited to 500 KB the GLB's write fails (EFBIG), and the stream
    written before it must go too."""
    import resource
    import signal

    def limit_file_size():
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)  # a failed write, not a kill
        resource.setrlimit(resource.RLIMIT_FSIZE, (500_000, 500_000))

    out = tmp_path / "out"
    out.mkdir()
    r = subprocess.run([str(CLI), "bake", str(files["audio"]), "--instrument", "piano", "--keypoints",
                        str(files["keypoints"]), "-o", str(out / "o.glb"), "--keypoints-out", str(out / "k.npy")],
                       capture_output=True, text=True, preexec_fn=limit_file_size)
    refused(r, "o.glb: write failed")
    assert tree(out) == []
