"""Long files are read in blocks: a 60-minute stereo 48 kHz recording is
turned into features with peak memory under 1 GB (the mono 44.1 kHz signal
it keeps is 635 MB; the decoded stereo 48 kHz file would be 1.4 GB)."""
import subprocess
import sys

import numpy as np

from audio_tools import write_long_stereo_wav16

PEAK_LIMIT_BYTES = 1 << 30


def write_long_stereo(path, minutes, rate=48000):
    def minute(m, t):
        return 0.3 * np.stack([np.sin(2 * np.pi * (220 + 10 * m) * t), np.sin(2 * np.pi * (330 + 10 * m) * t)], 1)
    return write_long_stereo_wav16(path, minutes, rate, minute)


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
