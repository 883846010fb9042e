"""_a2b.mfcc against Kaldi's MFCC recipe as torchaudio ships it
(torchaudio.compliance.kaldi.mfcc), configured the same way, on the same
frames; and the deltas against a plain numpy regression over ±2 frames.

"The same frames": a2b centres frame t at exactly t/96 s, which no integer
hop does, so the test cuts a2b's windows out of the signal (mirrored at the
ends, as a2b does), lays them end to end and lets Kaldi frame that with
frame_shift = frame_length = one window. Kaldi computes in float64 here, so
the comparison measures a2b's own float32 error.
"""
import numpy as np
import pytest

from audio_tools import chirp, noise, render_piano_phrase, tone

torch = pytest.importorskip("torch")
kaldi = pytest.importorskip("torchaudio.compliance.kaldi")

TOLERANCE = 1e-3  # absolute, on every coefficient


def a2b_windows(x, options):
    """The samples of each of a2b's analysis windows, [T, N]."""
    rate = options["sample_rate"]
    n_window = int(np.floor(rate * options["window_seconds"]))
    hop = rate / options["frame_rate"]
    frames = int(np.ceil(len(x) / hop - 1e-9))
    starts = np.floor(np.arange(frames) * hop - 0.5 * (n_window - 1) + 0.5).astype(np.int64)
    idx = starts[:, None] + np.arange(n_window)[None, :]
    n = len(x)
    idx = np.where(idx < 0, -idx - 1, idx)
    idx = np.where(idx >= n, 2 * n - 1 - idx, idx)
    return x[idx], n_window


def splitmix64(k):
    with np.errstate(over="ignore"):
        z = k.astype(np.uint64) + np.uint64(0x9E3779B97F4A7C15)
        z = (z ^ (z >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
        z = (z ^ (z >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
        return z ^ (z >> np.uint64(31))


def dither(frames, n_window, options):
    """a2b's deterministic dither, rebuilt from its documented recipe."""
    period, stride = 65536, 7919
    z = splitmix64(np.arange(period + options["fft_size"]))
    u1 = (z >> np.uint64(40)).astype(np.float64) / 16777216.0
    u2 = ((z >> np.uint64(16)) & np.uint64(0xFFFFFF)).astype(np.float64) / 16777216.0
    table = (u1 + u2 - 1.0).astype(np.float32) * np.float32(options["dither"])
    offsets = (np.arange(frames) * stride) % period
    return table[offsets[:, None] + np.arange(n_window)[None, :]]


def kaldi_static(x, options):
    windows, n_window = a2b_windows(np.asarray(x, np.float32) * np.float32(options["input_scale"]), options)
    windows = (windows + dither(len(windows), n_window, options)).astype(np.float64)
    rate = options["sample_rate"]
    length_ms = (n_window + 0.5) / rate * 1000.0  # int(rate * ms / 1000) == n_window
    return kaldi.mfcc(
        torch.from_numpy(windows.reshape(1, -1)),
        sample_frequency=rate, frame_length=length_ms, frame_shift=length_ms, snip_edges=True,
        num_ceps=options["num_ceps"], num_mel_bins=options["num_mel_bins"],
        low_freq=options["low_freq"], high_freq=options["high_freq"],
        use_energy=True, raw_energy=True, energy_floor=options["energy_floor"],
        cepstral_lifter=options["cepstral_lifter"], preemphasis_coefficient=options["preemphasis"],
        remove_dc_offset=options["remove_dc_offset"], window_type="hamming", dither=0.0,
        round_to_power_of_two=True,
    ).numpy()


def numpy_deltas(c, window=2):
    padded = np.concatenate([np.repeat(c[:1], window, 0), c, np.repeat(c[-1:], window, 0)])
    t = len(c)
    num = sum(k * (padded[window + k: window + k + t] - padded[window - k: window - k + t])
              for k in range(1, window + 1))
    return num / (2 * sum(k * k for k in range(1, window + 1)))


def report(ours, ref):
    diff = np.abs(ours - ref)
    frame, coef = np.unravel_index(diff.argmax(), diff.shape)
    bad = np.argwhere(diff > TOLERANCE)
    first = f"; first frame over: {bad[0][0]} coefficient {bad[0][1]}" if len(bad) else ""
    return f"max |a2b - kaldi| = {diff.max():.2e} at frame {frame}, coefficient {coef}{first}"


def signals():
    rate = 44100
    mix = tone(rate, 2, 220, 0.2) + tone(rate, 2, 1375, 0.05) + tone(rate, 2, 3520, 0.02)
    return {
        "sine 440 Hz": tone(rate, 2, 440),
        "sine 97 Hz, quiet": tone(rate, 2, 97, 0.003),
        "three partials": mix,
        "chirp 100-8000 Hz": chirp(rate, 3),
        "white noise": noise(rate, 2),
        "sine then silence": np.concatenate([tone(rate, 1, 660), np.zeros(rate, np.float32)]),
    }


@pytest.mark.parametrize("name", list(signals()))
def test_static_coefficients_equal_kaldi(a2b_module, name):
    x = signals()[name]
    options = a2b_module.feature_options()
    ours = a2b_module.mfcc(x, 44100, normalize=False)
    ref = kaldi_static(x, options)
    assert ours.shape == (ref.shape[0], 28)
    assert np.abs(ours[:, :14] - ref).max() <= TOLERANCE, report(ours[:, :14], ref)


def test_rendered_piano_phrase_equals_kaldi(a2b_module, tmp_path):
    import wave

    path = render_piano_phrase(tmp_path / "phrase.wav")
    with wave.open(str(path)) as w:
        pcm = np.frombuffer(w.readframes(w.getnframes()), "<i2").reshape(-1, w.getnchannels())
    x = (pcm.astype(np.float32) / 32768.0).mean(axis=1).astype(np.float32)
    options = a2b_module.feature_options()
    ours = a2b_module.mfcc(x, 44100, normalize=False)
    ref = kaldi_static(x, options)
    assert np.abs(ours[:, :14] - ref).max() <= TOLERANCE, report(ours[:, :14], ref)


@pytest.mark.parametrize("name", ["chirp 100-8000 Hz", "white noise"])
def test_deltas_are_a_regression_over_two_frames(a2b_module, name):
    ours = a2b_module.mfcc(signals()[name], 44100, normalize=False)
    expected = numpy_deltas(ours[:, :14].astype(np.float64))
    assert np.abs(ours[:, 14:] - expected).max() <= 1e-4


def test_feature_order_is_energy_first(a2b_module):
    options = a2b_module.feature_options()
    assert options["order"] == "logE, c1..c13, dlogE, dc1..dc13"
    loud = a2b_module.mfcc(tone(44100, 1, 440, 0.5), 44100, normalize=False)
    quiet = a2b_module.mfcc(tone(44100, 1, 440, 0.25), 44100, normalize=False)
    # 6 dB quieter: the log energy, column 0, drops by ln 4.
    assert np.allclose(loud[10:-10, 0] - quiet[10:-10, 0], np.log(4.0), atol=1e-3)
