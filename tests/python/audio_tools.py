"""Signals and files for the tests: tones, chirps, noise, clicks, WAV writing
and FluidSynth rendering."""
import pathlib
import subprocess
import wave

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[2]
EXAMPLE_MIDI = ROOT / "examples" / "piano_phrase.mid"
SOUNDFONT = "/usr/share/sounds/sf2/FluidR3_GM.sf2"


def tone(rate, seconds, hz=440.0, amp=0.3):
    t = np.arange(int(rate * seconds)) / rate
    return (amp * np.sin(2 * np.pi * hz * t)).astype(np.float32)


def chirp(rate, seconds, f0=100.0, f1=8000.0, amp=0.3):
    t = np.arange(int(rate * seconds)) / rate
    k = np.log(f1 / f0) / seconds
    return (amp * np.sin(2 * np.pi * f0 * (np.exp(k * t) - 1) / k)).astype(np.float32)


def noise(rate, seconds, amp=0.1, seed=0):
    return (amp * np.random.default_rng(seed).standard_normal(int(rate * seconds))).astype(np.float32)


def write_wav16(path, samples, rate):
    """Mono or [n, channels] float samples in [-1, 1] as 16-bit PCM WAV."""
    samples = np.asarray(samples)
    channels = 1 if samples.ndim == 1 else samples.shape[1]
    pcm = np.clip(np.round(samples * 32767), -32768, 32767).astype("<i2")
    with wave.open(str(path), "wb") as w:
        w.setnchannels(channels)
        w.setsampwidth(2)
        w.setframerate(int(rate))
        w.writeframes(pcm.tobytes())
    return path


def write_long_stereo_wav16(path, minutes, rate, minute):
    """A long 16-bit stereo WAV written a minute at a time, so that making it
    takes little memory: minute(m, t) gives minute m's [n, 2] float samples
    at the times t (seconds within the minute)."""
    with wave.open(str(path), "wb") as w:
        w.setnchannels(2)
        w.setsampwidth(2)
        w.setframerate(int(rate))
        t = np.arange(int(rate) * 60) / rate
        for m in range(minutes):
            w.writeframes((np.clip(minute(m, t), -1, 1) * 32767).astype("<i2").tobytes())
    return path


def render_piano_phrase(path, rate=44100):
    subprocess.run(["fluidsynth", "-ni", "-q", "-g", "0.7", "-r", str(rate), "-F", str(path), SOUNDFONT,
                    str(EXAMPLE_MIDI)], check=True, capture_output=True)
    return path
