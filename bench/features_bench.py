#!/usr/bin/env python3
"""Decode + MFCC throughput on a 10-minute 44.1 kHz stereo WAV, as × real
time, for a2b and its references in one run:

  a2b CLI           `a2b features IN -o OUT.npy` end to end (decode, downmix,
                    loudness, MFCC-28 with deltas, .npy write), one thread
  a2b CLI semitone  the same with --features semitone (the pitch-aware set,
                    88 piano / 46 violin semitone bands + flux + loudness)
  a2b CLI mfcc28+semitone piano   both side by side: what the piano pair bakes from
  a2b heard notes   _a2b.hear_notes on the piano semitone set (the pair's second
                    network hears these; templates of harmonics, as learning starts)
  a2b _a2b          load_audio + mfcc in process, one thread (and two)
  torchaudio MFCC   torchaudio.load + mean downmix + transforms.MFCC
                    (n_fft 2048, window 1837, hop 459, 40 mels, 20-7600 Hz)
  Kaldi MFCC        torchaudio.load + torchaudio.compliance.kaldi.mfcc with
                    a2b's options (Kaldi's recipe, which a2b reproduces)

Torch runs with torch.set_num_threads(1). Each figure is the best of 3.
With --before BUILD (a build folder of another commit, e.g. the one before a
change), that build's three CLI rows are printed too, each run alternating
with this build's run of the same row, so that both see the same machine.
Run:  /usr/bin/python3 bench/features_bench.py [--minutes 10] [--before OTHER/build]
"""
import argparse
import os
import pathlib
import subprocess
import sys
import tempfile
import time

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parent.parent
BUILD = pathlib.Path(os.environ.get("A2B_BUILD", ROOT / "build"))
sys.path.insert(0, str(BUILD / "addon" / "a2b_blender"))
sys.path.insert(0, str(ROOT / "tests" / "python"))

from audio_tools import write_long_stereo_wav16  # noqa: E402


def write_test_wav(path, minutes, rate=44100):
    rng = np.random.default_rng(0)

    def minute(m, t):
        notes = 0.2 * np.sin(2 * np.pi * (220 * 2 ** (m % 12 / 12)) * t) * (1 + np.sin(2 * np.pi * 2 * t))
        return np.stack([notes, 0.8 * notes], 1) + 0.01 * rng.standard_normal((len(t), 2))

    write_long_stereo_wav16(path, minutes, rate, minute)


def best_of(fn, repeats=3):
    return best_of_alternating([fn], repeats)[0]


def best_of_alternating(fns, repeats=3):
    """The best time of each function, the functions run in turn each repeat."""
    times = [[] for _ in fns]
    for _ in range(repeats):
        for fn, own in zip(fns, times):
            start = time.perf_counter()
            fn()
            own.append(time.perf_counter() - start)
    return [min(own) for own in times]


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--minutes", type=int, default=10)
    parser.add_argument("--before", type=pathlib.Path,
                        help="a build folder of another commit, its CLI rows measured alternately with this build's")
    args = parser.parse_args()
    import _a2b
    import torch
    import torchaudio

    torch.set_num_threads(1)
    duration = 60.0 * args.minutes
    options = _a2b.feature_options()
    with tempfile.TemporaryDirectory() as tmp:
        wav = pathlib.Path(tmp) / "bench.wav"
        write_test_wav(wav, args.minutes)
        # Written back now, so that the kernel's writeback of its 106 MB does
        # not run during (and slow the fsync of) the first rows' outputs.
        os.sync()
        out = pathlib.Path(tmp) / "f.npy"
        rows = []

        # MFCC-28 and the pitch-aware set (features/semitone.h), end to end the same way.
        cli_rows = [("a2b CLI, 1 thread", [])] + [
            (f"a2b CLI semitone {instrument}, 1 thread", ["--features", "semitone", "--instrument", instrument])
            for instrument in ("piano", "violin")] + [
            ("a2b CLI mfcc28+semitone piano, 1 thread", ["--features", "mfcc28+semitone", "--instrument", "piano"])]
        builds = [("", BUILD)] + ([(" (before)", args.before)] if args.before else [])
        for name, flags in cli_rows:
            runs = [lambda build=build, flags=flags: subprocess.run(
                [str(build / "a2b"), "features", str(wav), "-o", str(out)] + flags, check=True, capture_output=True)
                for _, build in builds]
            for (tag, _), seconds in zip(builds, best_of_alternating(runs)):
                rows.append((name + tag, seconds))

        # The notes the piano pair's second network hears, from the semitone set just written.
        subprocess.run([str(BUILD / "a2b"), "features", str(wav), "-o", str(out), "--features", "semitone",
                        "--instrument", "piano"], check=True, capture_output=True)
        semitone = np.load(out)
        sys.path.insert(0, str(ROOT / "scripts"))
        import nmf_probe
        templates = nmf_probe.harmonic_templates().astype(np.float32)
        rows.append(("a2b heard notes (hear_notes), 1 thread", best_of(lambda: _a2b.hear_notes(semitone, templates))))

        def a2b_in_process(threads):
            samples, rate = _a2b.load_audio(str(wav))
            return _a2b.mfcc(samples, rate, threads=threads)

        rows.append(("a2b _a2b, 1 thread", best_of(lambda: a2b_in_process(1))))
        rows.append(("a2b _a2b, 2 threads", best_of(lambda: a2b_in_process(2))))

        mfcc = torchaudio.transforms.MFCC(
            sample_rate=44100, n_mfcc=14,
            melkwargs=dict(n_fft=2048, win_length=1837, hop_length=459, n_mels=40, f_min=20.0, f_max=7600.0,
                           window_fn=torch.hamming_window))

        def torchaudio_mfcc():
            waveform, _ = torchaudio.load(str(wav))
            with torch.no_grad():
                return mfcc(waveform.mean(0, keepdim=True))

        rows.append(("torchaudio MFCC, 1 thread", best_of(torchaudio_mfcc)))

        def kaldi_mfcc():
            waveform, rate = torchaudio.load(str(wav))
            window_ms = 1000.0 * (1837 + 0.5) / rate
            return torchaudio.compliance.kaldi.mfcc(
                waveform.mean(0, keepdim=True) * 32768, sample_frequency=rate, frame_length=window_ms,
                frame_shift=1000.0 * 459.375 / rate, num_ceps=14, num_mel_bins=40, low_freq=20,
                high_freq=options["high_freq"], use_energy=True, window_type="hamming", snip_edges=False,
                dither=0.0, energy_floor=1.0)

        rows.append(("Kaldi MFCC (torchaudio), 1 thread", best_of(kaldi_mfcc)))

    torch_time = dict(rows)["torchaudio MFCC, 1 thread"]
    print(f"\ndecode + features of {args.minutes} min of 44.1 kHz stereo 16-bit WAV (best of 3)\n")
    print(f"{'':45s} {'seconds':>8s} {'x real time':>12s} {'vs torchaudio':>14s}")
    for name, seconds in rows:
        print(f"{name:45s} {seconds:8.3f} {duration / seconds:12.0f} {torch_time / seconds:13.1f}x")
    one = dict(rows)["a2b CLI, 1 thread"]
    print(f"\ntargets: >= 2000x real time on one thread (a2b CLI: {duration / one:.0f}x), "
          f">= 8x torchaudio (a2b CLI: {torch_time / one:.1f}x)")
    for instrument in ("piano", "violin"):
        semi = dict(rows)[f"a2b CLI semitone {instrument}, 1 thread"]
        print(f"semitone {instrument}: {duration / semi:.0f}x real time (target >= 2000x; MFCC-28 {duration / one:.0f}x)")
    both = dict(rows)["a2b CLI mfcc28+semitone piano, 1 thread"]
    heard = dict(rows)["a2b heard notes (hear_notes), 1 thread"]
    print(f"the piano pair: features {duration / both:.0f}x real time (target >= 2000x; MFCC-28 {duration / one:.0f}x), "
          f"then its notes heard {duration / heard:.0f}x (inside the bake's model stage)")
    if args.before:
        before = dict(rows)
        print(f"before ({args.before}): MFCC-28 {duration / before['a2b CLI, 1 thread (before)']:.0f}x, " + ", ".join(
            f"semitone {i} {duration / before[f'a2b CLI semitone {i}, 1 thread (before)']:.0f}x" for i in ("piano", "violin"))
            + f", mfcc28+semitone {duration / before['a2b CLI mfcc28+semitone piano, 1 thread (before)']:.0f}x")


if __name__ == "__main__":
    main()
