// The seeded score generator: musically plausible solo material for the
// training performances (issue 4). A piece is a string of phrases of one or
// two bars; each phrase draws a tempo (changes between phrases, ritardando or
// accelerando inside), a dynamic shape (crescendo, diminuendo, arch, flat,
// subito) and a texture per hand: scale, arpeggio, block chords, melody, run,
// repeated notes, or rest. Keys change every few phrases (major and minor).
// Ranges: piano A0–C8 (21–108) with two hands, the right mostly above middle
// C; violin G3–E7 (55–100), one voice with optional double stops, vibrato on
// the longer notes.
#pragma once

#include <cstdint>

#include "common/splitmix64.h"
#include "synth/score.h"

namespace a2b::synth {

struct GeneratorOptions {
  Instrument instrument = Instrument::piano;
  double seconds = 60;      // the piece ends with the first phrase that passes this
  uint64_t seed = 1;        // same seed, same score, bit for bit
  bool double_stops = true; // violin: a few two-note chords
};

Score generate_score(const GeneratorOptions& options);

// splitmix64-based generator shared by the synth stage (deterministic across
// platforms, unlike std::uniform_*_distribution).
class Rng {
 public:
  // The seed is mixed into the start of the sequence: with a linear start
  // (seed × the increment) seed n + 1's numbers were seed n's shifted by one,
  // so takes of consecutive seeds shared their cameras, phases and scores' draws.
  explicit Rng(uint64_t seed) : state_(splitmix64_mix(seed + 0x632BE59BD9B4E019ull)) {}
  uint64_t next();
  double uniform();                       // [0, 1)
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  int integer(int lo, int hi);            // [lo, hi]
  double normal();                        // N(0, 1), Box–Muller
  bool chance(double p) { return uniform() < p; }

 private:
  uint64_t state_;
};

}  // namespace a2b::synth
