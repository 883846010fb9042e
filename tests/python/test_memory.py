"""Long files are read in blocks: a 60-minute stereo 48 kHz recording is
turned into features with peak memory under 1 GB (the mono 44.1 kHz signal
it keeps is 635 MB; the decoded stereo 48 kHz file would be 1.4 GB)."""
import subprocess
import sys
import wave

import numpy as np

from audio_tools import write_wav16  # noqa: F401  (same helpers as the other suites)

PEAK_LIMIT_BYTES = 1 << 30


def write_long_stereo(path, minutes, rate=48000):
    with wave.open(str(path), "wb") as w:
        w.setnchannels(2)
        w.setsampwidth(2)
        w.setframerate(rate)
        t = np.arange(rate * 60) / rate
        for minute in range(minutes):
            left = 0.3 * np.sin(2 * np.pi * (220 + 10 * minute) * t)
            right = 0.3 * np.sin(2 * np.pi * (330 + 10 * minute) * t)
            pcm = (np.stack([left, right], 1) * 32767).astype("<i2")
            w.writeframes(pcm.tobytes())


def peak_rss_of(command):
    """Runs command in a fresh child; returns (returncode, stderr, peak RSS in bytes)."""
    probe = ("import resource, subprocess, sys;"
             "r = subprocess.run(sys.argv[1:], capture_output=True, text=True);"
             "sys.stderr.write(r.stderr);"
             "print(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss);"
             "sys.exit(r.returncode)")
    result = subprocess.run([sys.executable, "-c", probe, *map(str, command)], capture_output=True, text=True)
    return result.returncode, result.stderr, int(result.stdout.strip() or 0) * 1024


def test_sixty_minutes_of_stereo_48k_under_1_gb(cli, tmp_path):
    path = tmp_path / "hour.wav"
    write_long_stereo(path, 60)
    out = tmp_path / "hour.npy"
    from a2b_paths import CLI

    code, stderr, peak = peak_rss_of([CLI, "features", path, "-o", out])
    assert code == 0, stderr
    features = np.load(out, mmap_mode="r")
    assert features.shape == (96 * 3600, 28)
    print(f"peak RSS {peak / 2**20:.0f} MiB for 60 min of stereo 48 kHz")
    assert peak < PEAK_LIMIT_BYTES, f"peak RSS {peak / 2**20:.0f} MiB"
