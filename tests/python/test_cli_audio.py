"""The audio and feature commands from the outside: output files, version,
info, and every bad input a user can give — one sentence naming the file,
a non-zero exit, a documented exception type in Python, no output file."""
import json
import math
import os
import struct

import numpy as np
import pytest

from audio_tools import tone, write_wav16


def test_version(cli, a2b_module):
    result = cli("--version")
    assert result.returncode == 0
    assert result.stdout.strip() == f"a2b {a2b_module.__version__}"


def test_features_writes_npy_and_parameters(cli, tmp_path):
    path = write_wav16(tmp_path / "tone.wav", tone(44100, 2.0), 44100)
    out = tmp_path / "tone.npy"
    result = cli("features", path, "-o", out)
    assert result.returncode == 0, result.stderr
    features = np.load(out)
    assert features.dtype == np.float32 and features.shape == (192, 28)
    meta = json.loads((tmp_path / "tone.npy.json").read_text())
    assert meta["frames"] == 192
    assert meta["mfcc"]["frame_rate"] == 96 and meta["mfcc"]["num_ceps"] == 14
    assert meta["loudness"]["target_rms"] == 0.1
    assert [p.name for p in tmp_path.iterdir() if ".tmp-" in p.name] == []


def test_cli_and_python_agree(cli, a2b_module, tmp_path):
    path = write_wav16(tmp_path / "stereo.wav", np.stack([tone(48000, 1.5, 330), tone(48000, 1.5, 550)], 1), 48000)
    out = tmp_path / "f.npy"
    assert cli("features", path, "-o", out).returncode == 0
    samples, rate = a2b_module.load_audio(str(path))
    assert np.array_equal(np.load(out), a2b_module.mfcc(samples, rate))


def test_info(cli, tmp_path):
    path = write_wav16(tmp_path / "s.wav", np.zeros((22050 * 3, 2), np.float32), 22050)
    result = cli("info", path)
    assert result.returncode == 0
    assert "WAV (Microsoft), Signed 16 bit PCM" in result.stdout
    assert "22050 Hz" in result.stdout and "channels  2" in result.stdout
    assert "3.000 s" in result.stdout


def test_threads_option_gives_identical_features(cli, tmp_path):
    path = write_wav16(tmp_path / "t.wav", tone(44100, 3.0), 44100)
    assert cli("features", path, "-o", tmp_path / "one.npy").returncode == 0
    assert cli("features", path, "-o", tmp_path / "two.npy", "--threads", "2").returncode == 0
    assert np.array_equal(np.load(tmp_path / "one.npy"), np.load(tmp_path / "two.npy"))


def test_silence_is_finite_and_warns(cli, tmp_path):
    path = write_wav16(tmp_path / "silence.wav", np.zeros(44100, np.float32), 44100)
    result = cli("features", path, "-o", tmp_path / "s.npy")
    assert result.returncode == 0
    assert "is silent" in result.stderr
    assert np.isfinite(np.load(tmp_path / "s.npy")).all()


# --- bad input -------------------------------------------------------------


def wav_header(channels, rate, data_bytes, bits=16, fmt=1):
    block = channels * bits // 8
    return (b"RIFF" + struct.pack("<I", 36 + data_bytes) + b"WAVEfmt " +
            struct.pack("<IHHIIHH", 16, fmt, channels, rate, rate * block, block, bits) +
            b"data" + struct.pack("<I", data_bytes))


def float_wav(path, samples, rate=44100):
    data = np.asarray(samples, "<f4").tobytes()
    path.write_bytes(wav_header(1, rate, len(data), bits=32, fmt=3) + data)
    return path


def make_bad(kind, folder):
    p = folder / f"{kind}.wav"
    if kind == "missing":
        return p
    if kind == "empty":
        p.write_bytes(b"")
    elif kind == "garbage":
        p.write_bytes(os.urandom(4096))
    elif kind == "text":
        p.write_text("not audio at all\n" * 100)
    elif kind == "truncated":
        write_wav16(p, tone(44100, 2.0), 44100)
        p.write_bytes(p.read_bytes()[: 44 + 30000])
    elif kind == "zero_channels":
        p.write_bytes(wav_header(0, 44100, 8192) + bytes(8192))
    elif kind == "too_many_channels":
        p.write_bytes(wav_header(64, 44100, 64 * 2 * 1000) + bytes(64 * 2 * 1000))
    elif kind == "rate_1hz":
        p.write_bytes(wav_header(1, 1, 20000) + bytes(20000))
    elif kind == "rate_10mhz":
        p.write_bytes(wav_header(1, 10_000_000, 20000) + bytes(20000))
    elif kind == "nan":
        x = tone(44100, 1.0)
        x[30000] = np.nan
        float_wav(p, x)
    elif kind == "inf":
        x = tone(44100, 1.0)
        x[100] = np.inf
        float_wav(p, x)
    elif kind == "shorter_than_a_window":
        write_wav16(p, tone(44100, 0.02), 44100)
    elif kind == "folder":
        p.mkdir()
    return p


BAD = {
    "missing": "no such file",
    "empty": "file is empty (0 bytes)",
    "garbage": "not an audio file a2b can read",
    "text": "not an audio file a2b can read",
    "truncated": "file is truncated",
    "zero_channels": "Channel count is zero",
    "too_many_channels": "has 64 channels; a2b reads at most 32",
    "rate_1hz": "sample rate 1 Hz is outside the supported range",
    "rate_10mhz": "sample rate 10000000 Hz is outside the supported range",
    "nan": "contains a non-finite sample (NaN or Inf) at 0.680 s",
    "inf": "contains a non-finite sample (NaN or Inf) at 0.002 s",
    "shorter_than_a_window": "shorter than one analysis window",
    "folder": "is a folder, expected an audio file",
}


@pytest.mark.parametrize("kind", list(BAD))
def test_bad_input_cli(cli, tmp_path, kind):
    path = make_bad(kind, tmp_path)
    out = tmp_path / "out" / "features.npy"
    out.parent.mkdir()
    result = cli("features", path, "-o", out)
    assert result.returncode == 1, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith(f"a2b: error: {path}: "), lines[0]
    assert BAD[kind] in lines[0]
    assert list(out.parent.iterdir()) == [], "no output, not even a temporary file"


@pytest.mark.parametrize("kind", [k for k in BAD if k != "shorter_than_a_window"])
def test_bad_input_python(a2b_module, tmp_path, kind):
    path = make_bad(kind, tmp_path)
    with pytest.raises(a2b_module.InvalidInput) as info:
        a2b_module.load_audio(str(path))
    assert isinstance(info.value, ValueError)
    assert str(info.value).startswith(f"{path}: ") and BAD[kind] in str(info.value)


def test_short_clip_python(a2b_module):
    with pytest.raises(a2b_module.InvalidInput, match="shorter than one analysis window"):
        a2b_module.mfcc(tone(44100, 0.02), 44100)


@pytest.mark.parametrize("samples, rate, message", [
    (np.zeros((100, 2), np.float32), 44100, "must be a 1-D array"),
    (np.full(44100, np.nan, np.float32), 44100, "NaN or Inf"),
    (np.zeros(44100, np.float32), 1.0, "outside [4000, 768000]"),
])
def test_bad_arrays_python(a2b_module, samples, rate, message):
    with pytest.raises(a2b_module.InvalidInput) as info:
        a2b_module.mfcc(samples, rate)
    assert message in str(info.value)


@pytest.mark.parametrize("args, message", [
    (["features"], "takes one input file, got 0"),
    (["features", "x.wav"], "needs an output file"),
    (["features", "x.wav", "-o", "y.npy", "--threads", "zero"], "--threads: 'zero' is not a number"),
    (["features", "x.wav", "-o", "y.npy", "--threads", "0"], "--threads: 0 is outside [1, 256]"),
    (["features", "x.wav", "-o", "y.npy", "--frobnicate"], "unknown option --frobnicate"),
    (["dance"], "unknown command 'dance'"),
])
def test_bad_options(cli, args, message):
    result = cli(*args)
    assert result.returncode == 1
    assert message in result.stderr and len(result.stderr.strip().splitlines()) == 1


def test_unwritable_output(cli, tmp_path):
    path = write_wav16(tmp_path / "t.wav", tone(44100, 1.0), 44100)
    result = cli("features", path, "-o", tmp_path / "no" / "such" / "folder" / "f.npy")
    assert result.returncode == 1
    assert "does not exist" in result.stderr


def test_existing_output_is_replaced_whole(cli, tmp_path):
    path = write_wav16(tmp_path / "t.wav", tone(44100, 1.0), 44100)
    out = tmp_path / "f.npy"
    out.write_bytes(b"old")
    assert cli("features", path, "-o", out).returncode == 0
    assert np.load(out).shape == (96, 28)
    # A failing run leaves the previous output as it was.
    before = out.read_bytes()
    assert cli("features", tmp_path / "missing.wav", "-o", out).returncode == 1
    assert out.read_bytes() == before
