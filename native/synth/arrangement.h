// A piano score's left hand played as an accompaniment figure over its own
// harmony (scripts/build_models.sh). The real training scores are chorales,
// motets and quartets split into two hands: their left hand moves a voice at
// a time, a step or two, while real piano music (the test pieces) has Alberti
// basses, stride and waltz basses that leap an octave a beat, and broken
// chords over two octaves. An arranged take keeps the composer's right hand
// and harmony and gives the left hand the pianist's figures, so the model
// hears and sees what those figures sound and look like.
//
//   harmony: a span per onset of the left hand (onsets closer than
//     kMinHarmonySeconds to the last kept one are passing notes, merged),
//     ending at the next span or where the left hand's notes end (a rest);
//   chord of a span: the bass (its lowest left-hand note sounding in the
//     span's first half) and the pitch classes of every note, either hand,
//     sounding then, as tones above the bass within an octave;
//   figure: pulses of about the figure's pulse length filling the span, each
//     a note (or a block chord) from the bass and the tones:
//     alberti  bass, top, middle, top, …                 (Mozart K545)
//     broken   bass up through the tones over two octaves and back
//     stride   bass an octave down, then the chord around middle C, …  (Joplin)
//     waltz    bass, chord, chord, …
//     block    the bass and the tones struck together on every pulse
// An accompaniment is played under the melody: the figure's lowest note at
// kBassVelocity of the span's written velocity, the others at kChordVelocity.
// Pitches beyond the piano (A0–C8) move by octaves into it. The right hand and
// the controls stay.
#pragma once

#include <string>
#include <vector>

#include "synth/score.h"

namespace a2b::synth {

enum class Figure { alberti, broken, stride, waltz, block };

// Onsets of the left hand closer than this to the last kept one belong to its span.
constexpr double kMinHarmonySeconds = 0.3;
constexpr double kBassVelocity = 0.8, kChordVelocity = 0.65;

Figure parse_figure(const std::string& name);  // throws InvalidInput naming the value
const char* figure_name(Figure figure);
std::vector<std::string> figure_names();       // alberti, broken, stride, waltz, block

// The piano score with its left hand played as `figure` (above). Throws
// InvalidInput naming the score's source when it is not a piano score or has
// no left-hand note.
Score arranged(const Score& score, Figure figure);

}  // namespace a2b::synth
