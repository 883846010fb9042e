// How the synthetic performer interprets a score (issue 13: real scores played
// with varied tempo, dynamics, articulation and rubato). A written score, from
// a MIDI file of a real composition, is played:
//   - at a tempo of `tempo` × the written one, bent by rubato: the local speed
//     is tempo · (1 + rubato · sin(2π s / rubato_period + rubato_phase)) at
//     score time s, so performance time is ∫ ds / speed(s);
//   - louder or softer (velocity × loudness) with a slow swell (velocity ×
//     (1 + swell · sin(2π s / swell_period + swell_phase)), clamped to 1..127);
//   - staccato (each note held `staccato` of its length, at least 60 ms),
//     as written, or legato (each note held to the next onset of its hand:
//     piano overlapping it by 30 ms, violin meeting it).
#pragma once

#include "synth/generator.h"
#include "synth/score.h"

namespace a2b::synth {

enum class Articulation { written, staccato, legato };

struct Interpretation {
  double tempo = 1;
  double rubato = 0, rubato_period = 8, rubato_phase = 0;
  double loudness = 1;
  double swell = 0, swell_period = 12, swell_phase = 0;
  Articulation articulation = Articulation::written;
  double staccato = 0.45;
  int slur = 0;  // onsets per slur, 0 or 1: none

  // A random interpretation: tempo 0.8–1.25, rubato 0–12 % over 4–12 s,
  // loudness 0.7–1.25, swell 0–30 % over 6–20 s, articulation written 50 %,
  // staccato (held 30–60 %) 25 %, legato 25 %; unless staccato, slurs of
  // 2–4 onsets half the time.
  static Interpretation random(Rng& rng);
};

// The score as performed; controls (pedal, expression) move with the notes.
Score interpret(const Score& score, const Interpretation& how);

}  // namespace a2b::synth
