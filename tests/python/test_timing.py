"""Frame times: no drift over an hour, and the same features and onsets
whatever the file's sample rate."""
import numpy as np

from audio_tools import write_wav16


def run_length_centres(mask):
    """Centres of the runs of True in a boolean array."""
    edges = np.diff(np.concatenate([[0], mask.astype(np.int8), [0]]))
    starts, ends = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)
    return (starts + ends - 1) / 2.0


def test_clicks_over_sixty_minutes_land_on_their_frames(cli, tmp_path):
    """A click every second for 60 minutes: the k-th click's frame is
    round(96 k) ± 1 for every k. A rounded hop (459 instead of 459.375
    samples) would be 2.9 s late by the end."""
    rate, minutes = 44100, 60
    x = np.zeros(rate * 60 * minutes, np.float32)
    clicks = np.arange(1, 60 * minutes)
    for offset, value in enumerate([0.9, -0.6, 0.3]):  # a 3-sample click
        x[clicks * rate + offset] = value
    path = write_wav16(tmp_path / "clicks.wav", x, rate)
    del x
    out = tmp_path / "clicks.npy"
    result = cli("features", path, "-o", out)
    assert result.returncode == 0, result.stderr
    log_energy = np.load(out)[:, 0]
    # Silence reads as the dither floor, log(1837 · 64/6) ≈ 9.9; frames whose
    # window holds a click read ≈ 21.
    centres = run_length_centres(log_energy > 15.0)
    assert len(centres) == len(clicks), f"found {len(centres)} clicks, expected {len(clicks)}"
    error = centres - np.round(96 * clicks)
    worst = int(np.abs(error).argmax())
    assert np.abs(error).max() <= 1.0, f"click {clicks[worst]} is {error[worst]:+.1f} frames off"


def test_the_same_tone_at_every_sample_rate(a2b_module, tmp_path):
    """A 440 Hz tone with a 1 kHz note from 1.0 s to 1.2 s (10 ms raised-cosine
    attack and release, as an instrument's onset is band-limited), written as
    16-bit WAV at 16, 22.05, 44.1, 48 and 96 kHz. Against the 44.1 kHz file:
    log energy within 0.01, cepstra c1..c13 within 1.0 (their magnitudes are
    ~30 here, so 3 %; what remains is the 16-bit quantisation noise, whose
    density differs with the rate), and the note's onset on the same frame ± 1."""
    def signal(rate):
        t = np.arange(int(rate * 2.0)) / rate
        ramp = np.clip((t - 1.0) / 0.01, 0, 1) * np.clip((1.2 - t) / 0.01, 0, 1)
        envelope = 0.5 - 0.5 * np.cos(np.pi * ramp)
        return (0.2 * np.sin(2 * np.pi * 440 * t) + 0.4 * envelope * np.sin(2 * np.pi * 1000 * t)).astype(np.float32)

    features = {}
    for rate in (16000, 22050, 44100, 48000, 96000):
        path = write_wav16(tmp_path / f"tone{rate}.wav", signal(rate), rate)
        samples, out_rate = a2b_module.load_audio(str(path))
        assert out_rate == 44100
        features[rate] = a2b_module.mfcc(samples, out_rate)
    reference = features[44100]
    onset = lambda f: int(np.argmax(np.diff(f[:, 0]) > 0.05)) + 1  # noqa: E731
    for rate, f in features.items():
        frames = min(len(f), len(reference))
        inner = slice(5, frames - 5)  # the file ends differ by a resampler's delay
        assert np.abs(f[inner, 0] - reference[inner, 0]).max() <= 0.01, rate
        assert np.abs(f[inner, 1:14] - reference[inner, 1:14]).max() <= 1.0, rate
        assert abs(onset(f) - onset(reference)) <= 1, (rate, onset(f), onset(reference))
    assert abs(onset(reference) - 96) <= 2  # the attack starts at 1.0 s = frame 96
