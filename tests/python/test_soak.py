"""Soak (issue 7, part 3): one `a2b bake` of a 3-hour recording, with its
peak memory measured (getrusage of the child) and held under a stated bound.

The bound, 2.25 GiB for 3 hours of 44.1 kHz audio, and why: the loudness is
normalised over the whole file before the first feature is computed, so the
decoded mono 44.1 kHz signal is held whole (4 bytes × 44100 × 10800 s =
1.78 GiB) together with its features (96 Hz × 28 floats: 0.11 GiB). Every
later buffer is released as soon as the next stage has what it needs: the
signal once the features exist, the features once the model ran, the 96 Hz
keypoint stream once it is resampled to the scene's frames, and the clip
keeps only the local rotations and props of each pose; the GLB is streamed
into its temporary file. So the later stages (keypoints 0.39 GiB, poses
0.44 GiB, GLB buffer 0.18 GiB twice) stay under the decode's peak, and the
peak grows with the duration at 0.66 GiB per hour. Measured here: 1.95 GiB
(it was 4.03 GiB before the buffers were released stage by stage).

The recording is the bundled piano phrase looped for 3 hours, written as
16-bit mono WAV in 10-minute blocks (0.9 GB on disk, a few seconds)."""
import json
import struct
import subprocess
import wave

import numpy as np

from a2b_paths import CLI, ROOT
from model_tools import write_random_model
from test_memory import peak_rss_of

HOURS = 3
RATE = 44100
PEAK_LIMIT_BYTES = int(2.25 * 2**30)


def write_looped_phrase(path, seconds):
    raw = subprocess.run(["sox", str(ROOT / "examples" / "piano_phrase.flac"), "-t", "raw", "-e", "signed", "-b", "16",
                          "-c", "1", "-r", str(RATE), "-"], capture_output=True, check=True).stdout
    phrase = np.frombuffer(raw, "<i2")
    block = np.tile(phrase, 600 * RATE // len(phrase) + 1)[: 600 * RATE]
    with wave.open(str(path), "wb") as w:
        w.setnchannels(1)
        w.setsampwidth(2)
        w.setframerate(RATE)
        left = seconds * RATE
        while left > 0:
            w.writeframes(block[: min(left, len(block))].tobytes())
            left -= len(block)


def glb_json(path):
    with open(path, "rb") as f:
        magic, version, length = struct.unpack("<4sII", f.read(12))
        chunk_length, chunk_type = struct.unpack("<II", f.read(8))
        assert magic == b"glTF" and version == 2 and chunk_type == 0x4E4F534A
        return json.loads(f.read(chunk_length)), length


def test_three_hour_bake_peak_memory(a2b_module, tmp_path):
    audio = tmp_path / "three hours.wav"
    write_looped_phrase(audio, HOURS * 3600)
    model = write_random_model(tmp_path / "m.safetensors", a2b_module, seed=3, hidden=200, k=15)
    out = tmp_path / "three hours.glb"
    code, stderr, peak = peak_rss_of([CLI, "bake", audio, "--instrument", "piano", "--model", model, "-o", out])
    assert code == 0, stderr
    print(f"3-hour bake: peak RSS {peak / 2**30:.2f} GiB (bound {PEAK_LIMIT_BYTES / 2**30:.2f} GiB); "
          f"GLB {out.stat().st_size / 2**20:.0f} MiB")
    assert "10800.00 s" in stderr and "259200 frames" in stderr, stderr

    doc, length = glb_json(out)
    assert length == out.stat().st_size
    sampler_input = doc["accessors"][doc["animations"][0]["samplers"][0]["input"]]
    assert sampler_input["count"] == 259200
    assert abs(sampler_input["max"][0] - 259199 / 24) < 1e-2
    assert peak < PEAK_LIMIT_BYTES, f"peak RSS {peak / 2**30:.2f} GiB"
