// Scores for the synthetic performer (DESIGN.md, "The synthetic performer"):
// notes in seconds with the hand that plays them, read from Standard MIDI
// Files (type 0 and 1) or made by the seeded score generator (generator.h).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace a2b::synth {

enum class Instrument { piano, violin };
Instrument parse_instrument(const std::string& name);  // throws InvalidInput naming the value
const char* instrument_name(Instrument instrument);

enum Hand : int { kRightHand = 0, kLeftHand = 1 };

struct Note {
  double start = 0, end = 0;  // seconds
  int pitch = 60;             // MIDI note number
  int velocity = 64;          // 1..127
  int hand = kRightHand;      // piano: the hand that plays it; violin: always right (one voice)
  double vibrato = 0;         // violin: 0..1, rendered as modulation (CC1) and played by the left hand
  bool slurred = false;       // slurred to the hand's previous note (interpretation.h): violin, in the same bow
  int channel = 0, track = 0; // where a MIDI file had it (0-based)
};

// A controller change kept for the rendering (sustain pedal, modulation, expression).
struct Control {
  double time = 0;
  int controller = 64;
  int value = 0;
};

struct Score {
  Instrument instrument = Instrument::piano;
  std::vector<Note> notes;       // sorted by start, then pitch
  std::vector<Control> controls; // sorted by time
  std::string source;            // file name, or "generator seed N", then what was changed
  // What the notes were taken from, kept through transposition and arrangement
  // (the file name, or "generator seed N"): a take's renders of one piece are
  // held out together when training validates (train/chunks.h).
  std::string piece;
  double duration() const;       // end of the last note (0 for none)
  double first_onset() const;    // start of the first note (0 for none)
  void sort();
  void delay(double seconds);    // every note and control later by `seconds`
};

// `pitch` moved by octaves into the instrument's range (piano A0–C8, 21–108;
// violin G3–E7, 55–100); a pitch inside it is returned as it is.
int into_range(int pitch, Instrument instrument);

// The score `semitones` higher (lower when negative): a training take's
// register moved, so the hands and the sound reach places the written piece
// does not (scripts/build_models.sh). A note pushed outside the instrument's
// range (piano A0–C8, violin G3–E7) moves by octaves back into it, and is
// dropped if that lands it on a note of its pitch and onset; the score's own
// unisons stay. Controls stay. 0 semitones is the score exactly as written.
Score transposed(const Score& score, int semitones);

struct MidiOptions {
  int track = -1;    // 0-based track index; -1: every track
  int channel = -1;  // 0-based channel; -1: every channel but the GM drum channel (9)
};

// Reads a Standard MIDI File of type 0 or 1 (tempo map from every track,
// running status, SysEx and meta events skipped, note-on with velocity 0 as
// note-off, overlapping notes of one pitch ended first-in first-out).
// Piano hands: when the chosen notes come from two or more tracks (or
// channels), the track (or channel) with the highest mean pitch is the right
// hand and the others the left; with one source, notes at or above middle C
// (60) are the right hand's. Throws InvalidInput naming the file for a file
// that is not MIDI, is truncated, is of type 2, uses SMPTE time, or has no
// notes on the chosen track/channel (the message lists where notes are).
Score read_midi(const std::string& path, Instrument instrument, const MidiOptions& options = {});
Score parse_midi(const std::string& bytes, const std::string& name, Instrument instrument,
                 const MidiOptions& options = {});

// Writes a type-1 file (one track per hand, 480 ticks per quarter at 120 bpm,
// so 960 ticks per second) atomically; program 0 (piano) or 40 (violin).
void write_midi(const std::string& path, const Score& score);
std::string encode_midi(const Score& score);

}  // namespace a2b::synth
