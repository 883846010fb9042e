// Fuzzing harness: Standard MIDI Files from memory (native/synth), read as a
// piano score (hands by track or pitch) and as a violin score (vibrato).
#include <cstddef>
#include <cstdint>
#include <string>

#include "common/error.h"
#include "synth/score.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  for (auto instrument : {a2b::synth::Instrument::piano, a2b::synth::Instrument::violin}) {
    try {
      a2b::synth::parse_midi(bytes, "fuzz.mid", instrument);
    } catch (const a2b::Error&) {
    }
  }
  return 0;
}
