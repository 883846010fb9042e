// Fig. 7's inputs that no model heard in training (paper §4, Fig. 7): noises
// of three colours, a tone sweep, a drum loop and silence, made here at
// 44.1 kHz and deterministic by seed. Speech comes from a recording the
// caller gives (scripts/eval_report.sh makes one with espeak-ng).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace a2b::eval {

struct UntrainedInput {
  std::string name;            // "white noise", …
  std::vector<float> samples;  // mono 44.1 kHz
  bool is_noise = false;       // the Fig. 7 target applies to the noises
};

// White (flat spectrum), pink (1/f power, Voss–McCartney with 16 rows) and
// brown (1/f², integrated white noise with a slow leak) noise; a logarithmic
// sine sweep 40 Hz → 8 kHz; a 120 bpm rock beat of synthesized kick (a
// falling sine), snare (a noise burst with a tone) and closed hi-hat (short
// bright noise); and silence. Each `seconds` long.
std::vector<UntrainedInput> untrained_inputs(double seconds, uint64_t seed);

}  // namespace a2b::eval
