#!/usr/bin/env python3
"""Writes the bundled example: examples/piano_phrase.mid, a short two-hand
piano phrase written out by hand, and examples/piano_phrase.flac, its
rendering by FluidSynth with Debian's FluidR3 General MIDI soundfont.

    /usr/bin/python3 scripts/make_example.py
"""
import pathlib
import struct
import subprocess
import tempfile

ROOT = pathlib.Path(__file__).resolve().parent.parent
SOUNDFONT = "/usr/share/sounds/sf2/FluidR3_GM.sf2"
TICKS = 480  # per quarter note

# (start in quarters, length in quarters, MIDI note, velocity)
RIGHT = [(0, 1, 72, 80), (1, 1, 76, 84), (2, 1, 79, 88), (3, 1, 84, 96),
         (4, 0.5, 83, 90), (4.5, 0.5, 81, 86), (5, 0.5, 79, 82), (5.5, 0.5, 77, 78),
         (6, 2, 76, 70), (8, 0.25, 72, 100), (8.25, 0.25, 74, 100), (8.5, 0.25, 76, 100),
         (8.75, 0.25, 77, 100), (9, 0.25, 79, 104), (9.25, 0.25, 81, 106), (9.5, 0.25, 83, 108),
         (9.75, 0.25, 84, 110), (10, 1, 88, 112), (11, 1, 84, 90), (12, 3, 79, 64)]
LEFT = [(0, 2, 48, 70), (0, 2, 55, 66), (2, 2, 52, 70), (2, 2, 57, 66), (4, 2, 53, 72),
        (4, 2, 57, 68), (6, 2, 55, 72), (6, 2, 59, 68), (8, 2, 45, 80), (8, 2, 52, 76),
        (10, 2, 41, 84), (10, 2, 48, 80), (12, 3, 36, 70), (12, 3, 43, 66)]


def var_len(value):
    out = [value & 0x7F]
    value >>= 7
    while value:
        out.insert(0, (value & 0x7F) | 0x80)
        value >>= 7
    return bytes(out)


def track(notes, channel, name):
    events = []
    for start, length, note, velocity in notes:
        events.append((round(start * TICKS), 1, bytes([0x90 | channel, note, velocity])))
        events.append((round((start + length) * TICKS), 0, bytes([0x80 | channel, note, 0])))
    events.sort()
    data = b"\x00\xff\x03" + var_len(len(name)) + name.encode()
    data += b"\x00" + bytes([0xC0 | channel, 0])  # program 0: acoustic grand piano
    now = 0
    for tick, _, message in events:
        data += var_len(tick - now) + message
        now = tick
    data += b"\x00\xff\x2f\x00"
    return b"MTrk" + struct.pack(">I", len(data)) + data


def main():
    tempo = b"\x00\xff\x51\x03" + (600000).to_bytes(3, "big") + b"\x00\xff\x2f\x00"  # 100 bpm
    midi = b"MThd" + struct.pack(">IHHH", 6, 1, 3, TICKS)
    midi += b"MTrk" + struct.pack(">I", len(tempo)) + tempo
    midi += track(RIGHT, 0, "right hand") + track(LEFT, 0, "left hand")
    mid_path = ROOT / "examples" / "piano_phrase.mid"
    mid_path.write_bytes(midi)
    with tempfile.TemporaryDirectory() as tmp:
        wav = pathlib.Path(tmp) / "phrase.wav"
        subprocess.run(["fluidsynth", "-ni", "-q", "-g", "0.7", "-r", "44100", "-F", str(wav),
                        SOUNDFONT, str(mid_path)], check=True)
        subprocess.run(["sox", str(wav), "-b", "16", str(ROOT / "examples" / "piano_phrase.flac"),
                        "trim", "0", "10.5", "fade", "0", "10.5", "0.5"], check=True)


if __name__ == "__main__":
    main()
