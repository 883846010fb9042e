"""Issue 7's bad-input cases that the other suites did not cover, from the
outside (docs/hardening.md maps every case to its test): each ends in one
sentence naming the file, exit 1 or a Python exception, and no output, not
even a temporary; silence and channels in phase opposition are not errors
but warnings, printed by every command that reads audio and returned by
_a2b.bake_poses; an existing output file is replaced whole, an existing
folder is refused."""
import json
import re
import struct

import numpy as np
import pytest

from a2b_paths import ROOT
from audio_tools import tone, write_wav16
from model_tools import write_random_model

EXAMPLE = ROOT / "examples" / "piano_phrase.flac"


@pytest.fixture(scope="module")
def model(a2b_module, tmp_path_factory):
    return write_random_model(tmp_path_factory.mktemp("model") / "tiny.safetensors", a2b_module, seed=3, hidden=16, k=5)


def one_error_line(result, path):
    assert result.returncode == 1, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith(f"a2b: error: {path}: "), lines[0]
    return lines[0]


def nothing_in(folder):
    return sorted(p.name for p in folder.iterdir()) == []


def riff(fmt_tag, channels=1, rate=44100, bits=16, data_bytes=8000, riff_bytes=None, present=None):
    block = channels * bits // 8
    header = (b"RIFF" + struct.pack("<I", 36 + data_bytes if riff_bytes is None else riff_bytes) + b"WAVEfmt " +
              struct.pack("<IHHIIHH", 16, fmt_tag, channels, rate, rate * block, block, bits) +
              b"data" + struct.pack("<I", data_bytes))
    return header + bytes(data_bytes if present is None else present)


# --- audio -----------------------------------------------------------------

def make_audio(kind, folder):
    path = folder / f"{kind}.wav"
    if kind == "codec_tag":  # WAV holding a codec libsndfile does not decode
        path.write_bytes(riff(0x1234))
    elif kind == "m4a":
        path = folder / "take.m4a"
        path.write_bytes(struct.pack(">I", 24) + b"ftypM4A \x00\x00\x00\x00M4A mp42isom" + bytes(4000))
    elif kind == "data_size_overflows":  # data chunk declares 4 GiB − 16, 100 kB follow
        path.write_bytes(riff(1, data_bytes=0xFFFFFFF0, riff_bytes=0xFFFFFFFF, present=100000))
    elif kind == "longer_than_the_limit":  # 4.5 hours of 4 kHz 8-bit, sparse on disk
        frames = int(4.5 * 3600 * 4000)
        with open(path, "wb") as f:
            f.write(riff(1, rate=4000, bits=8, data_bytes=frames, present=0))
            f.truncate(44 + frames)
    return path


AUDIO = {
    "codec_tag": "is a WAV file with codec tag 0x1234, which a2b cannot decode; convert it to PCM WAV or FLAC",
    "m4a": "is an MP4/M4A container (AAC or ALAC audio), which a2b cannot decode",
    "data_size_overflows": "file is truncated (header declares 4294967280 bytes of audio, 100000 are present)",
    "longer_than_the_limit": "is 16200 s long; a2b reads at most 14400 s (4.0 hours)",
}


@pytest.mark.parametrize("kind", list(AUDIO))
def test_bad_audio_cli(cli, model, tmp_path, kind):
    path = make_audio(kind, tmp_path)
    out = tmp_path / "out"
    out.mkdir()
    for command in (["info", path], ["features", path, "-o", out / "f.npy"],
                    ["bake", path, "--instrument", "piano", "--model", model, "-o", out / "b.glb"]):
        assert AUDIO[kind] in one_error_line(cli(*command), path)
        assert nothing_in(out), "no output, not even a temporary file"


@pytest.mark.parametrize("kind", list(AUDIO))
def test_bad_audio_python(a2b_module, tmp_path, kind):
    path = make_audio(kind, tmp_path)
    with pytest.raises(a2b_module.InvalidInput) as info:
        a2b_module.load_audio(str(path))
    assert str(info.value).startswith(f"{path}: ") and AUDIO[kind] in str(info.value)


def silent(folder):
    return write_wav16(folder / "silence.wav", np.zeros(44100 * 3, np.float32), 44100)


def opposed(folder):
    x = tone(44100, 3.0, 330, amp=0.5)  # loud channels whose mix is 46 dB under them, not digital silence
    return write_wav16(folder / "opposed.wav", np.stack([x, -0.99 * x], 1), 44100)


WARNINGS = {silent: "is silent (RMS below -100 dBFS)", opposed: "the channels cancel when mixed to mono"}


@pytest.mark.parametrize("make", list(WARNINGS), ids=["silence", "phase_opposition"])
def test_silence_and_phase_opposition_bake_with_a_warning(cli, model, tmp_path, make):
    audio = make(tmp_path)
    out = tmp_path / "clip.glb"
    r = cli("bake", audio, "--instrument", "piano", "--model", model, "-o", out, "--keypoints-out", tmp_path / "k.npy")
    assert r.returncode == 0, r.stderr
    warnings = [line for line in r.stderr.splitlines() if line.startswith("a2b: warning: ")]
    assert len(warnings) == 1 and warnings[0] == f"a2b: warning: {audio}: " + warnings[0].split(": ", 3)[3]
    assert WARNINGS[make] in warnings[0]
    assert np.isfinite(np.load(tmp_path / "k.npy")).all()
    assert out.read_bytes()[:4] == b"glTF"
    r = cli("features", audio, "-o", tmp_path / "f.npy")
    assert r.returncode == 0 and WARNINGS[make] in r.stderr


@pytest.mark.parametrize("make", list(WARNINGS), ids=["silence", "phase_opposition"])
def test_bake_poses_returns_and_warns(a2b_module, model, tmp_path, make):
    audio = make(tmp_path)
    rig = str(ROOT / "rigs" / "pianist.json")
    with pytest.warns(UserWarning, match=re.escape(WARNINGS[make])):
        result = a2b_module.bake_poses(rig, [0.0, 1.0, 2.0], audio=str(audio), model=str(model))
    assert len(result["warnings"]) == 1 and WARNINGS[make] in result["warnings"][0]
    assert np.isfinite(result["rotations"]).all()


# --- model, keypoints, rigs, scores ------------------------------------------

def test_model_header_length_that_overflows(cli, tmp_path):
    path = tmp_path / "huge_header.safetensors"
    path.write_bytes(struct.pack("<Q", 2**63 + 8) + b"{}" + bytes(64))
    out = tmp_path / "out"
    out.mkdir()
    line = one_error_line(cli("bake", EXAMPLE, "--instrument", "piano", "--model", path, "-o", out / "b.glb"), path)
    assert "header length 9223372036854775816, expected 1 to" in line
    assert nothing_in(out)


def test_keypoint_stream_whose_shape_overflows(cli, model, tmp_path):
    path = tmp_path / "k.npy"
    header = "{'descr': '<f4', 'fortran_order': False, 'shape': (4611686018427387904, 50, 2), }"
    header += " " * (117 - len(header)) + "\n"
    path.write_bytes(b"\x93NUMPY\x01\x00" + struct.pack("<H", len(header)) + header.encode() + bytes(400))
    out = tmp_path / "out"
    out.mkdir()
    r = cli("bake", EXAMPLE, "--instrument", "piano", "--keypoints", path, "-o", out / "b.glb")
    assert r.returncode == 1 and len(r.stderr.strip().splitlines()) == 1, r.stderr
    assert f"{path}: .npy shape (4611686018427387904, 50, 2) needs more than the 400 bytes" in r.stderr
    assert nothing_in(out)


def rig_with(tmp_path, change):
    rig = json.loads((ROOT / "rigs" / "pianist.json").read_text())
    bones = {b["name"]: b for b in rig["bones"]}
    change(bones)
    path = tmp_path / "rig.json"
    path.write_text(json.dumps(rig))
    return path


@pytest.mark.parametrize("change, words", [
    (lambda bones: bones["f_pinky.03.L"].update(name="renamed"), "the rig has no bone 'f_pinky.03.L'"),
    (lambda bones: bones["spine"].update(parent="spine.002"), "bone 'spine' has parent 'spine.002', which is not defined before it"),
], ids=["missing_bone", "cyclic_parent"])
def test_bad_rig_cli(cli, model, tmp_path, change, words):
    rig = rig_with(tmp_path, change)
    out = tmp_path / "out"
    out.mkdir()
    line = one_error_line(cli("bake", EXAMPLE, "--instrument", "piano", "--model", model, "--rig", rig,
                              "-o", out / "b.glb"), rig)
    assert words in line
    assert nothing_in(out)


def test_midi_without_notes(cli, tmp_path):
    path = tmp_path / "empty.mid"
    path.write_bytes(b"MThd\x00\x00\x00\x06\x00\x00\x00\x01\x00\x60MTrk\x00\x00\x00\x04\x00\xff\x2f\x00")
    line = one_error_line(cli("synth", "--instrument", "piano", "--score", path, "--out", tmp_path / "take"), path)
    assert "the file has no notes at all" in line
    assert not (tmp_path / "take").exists()


# --- output paths ----------------------------------------------------------

def test_bake_output_paths(cli, model, tmp_path):
    """An existing file is replaced whole (as cc -o and ffmpeg -y do: a bake is
    re-run to be redone, and the atomic rename never leaves the old file half
    overwritten); a folder, a missing folder or an unwritable place is
    refused before any work, with the previous output untouched."""
    out = tmp_path / "clip.glb"
    out.write_bytes(b"an older clip")
    r = cli("bake", EXAMPLE, "--instrument", "piano", "--model", model, "-o", out)
    assert r.returncode == 0, r.stderr
    assert out.read_bytes()[:4] == b"glTF"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["clip.glb"]

    folder = tmp_path / "a folder.glb"
    folder.mkdir()
    assert "is a folder, expected a file name" in one_error_line(
        cli("bake", EXAMPLE, "--instrument", "piano", "--model", model, "-o", folder), folder)
    missing = tmp_path / "no" / "such" / "clip.glb"
    assert "does not exist" in one_error_line(
        cli("bake", EXAMPLE, "--instrument", "piano", "--model", model, "-o", missing), missing)
    unwritable = "/proc/a2b-test.glb"  # not even root may create files in /proc
    r = cli("bake", EXAMPLE, "--instrument", "piano", "--model", model, "-o", unwritable)
    assert "cannot write in '/proc'" in one_error_line(r, unwritable)
    assert list(folder.iterdir()) == []
