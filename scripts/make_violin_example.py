#!/usr/bin/env python3
"""Writes examples/violin_phrase.mid: a short violin phrase written out by hand
(not by a2b's generator) for the held-out evaluation: a rising G-major line
over the four strings, a slurred turn, détaché repeated notes, a long note
with vibrato (modulation, CC1) and a high ending.

    /usr/bin/python3 scripts/make_violin_example.py
"""
import pathlib
import struct

ROOT = pathlib.Path(__file__).resolve().parent.parent
TICKS = 480

# (start in quarters, length in quarters, MIDI note, velocity, vibrato 0..127)
NOTES = [(0, 1, 55, 70, 40), (1, 1, 59, 74, 40), (2, 1, 62, 78, 50), (3, 1, 67, 82, 60),
         (4, 2, 71, 88, 90), (6, 0.5, 74, 80, 0), (6.5, 0.5, 72, 78, 0), (7, 0.5, 71, 76, 0),
         (7.5, 0.5, 69, 74, 0), (8, 0.25, 67, 96, 0), (8.25, 0.25, 67, 92, 0), (8.5, 0.25, 67, 96, 0),
         (8.75, 0.25, 67, 92, 0), (9, 0.25, 69, 98, 0), (9.25, 0.25, 69, 94, 0), (9.5, 0.25, 71, 100, 0),
         (9.75, 0.25, 72, 102, 0), (10, 3, 76, 108, 110), (13, 1, 79, 90, 70), (14, 1, 83, 86, 70),
         (15, 1, 86, 80, 80), (16, 4, 91, 70, 120)]


def var_len(value):
    out = [value & 0x7F]
    value >>= 7
    while value:
        out.insert(0, (value & 0x7F) | 0x80)
        value >>= 7
    return bytes(out)


def main():
    events = []
    for start, length, note, velocity, vibrato in NOTES:
        t0, t1 = round(start * TICKS), round((start + length) * TICKS * 0.98)
        events.append((t0, 1, bytes([0xB0, 1, vibrato])))
        events.append((t0, 2, bytes([0x90, note, velocity])))
        events.append((t1, 0, bytes([0x80, note, 0])))
    events.sort()
    data = b"\x00\xff\x51\x03" + (666667).to_bytes(3, "big")  # 90 bpm
    data += b"\x00\xff\x03\x06violin" + b"\x00\xc0\x28"  # program 40: violin
    now = 0
    for tick, _, message in events:
        data += var_len(tick - now) + message
        now = tick
    data += b"\x00\xff\x2f\x00"
    midi = b"MThd" + struct.pack(">IHHH", 6, 0, 1, TICKS) + b"MTrk" + struct.pack(">I", len(data)) + data
    (ROOT / "examples" / "violin_phrase.mid").write_bytes(midi)


if __name__ == "__main__":
    main()
