// Fuzzing harness: audio decoding from memory (native/audio), the same decode
// as load_audio of a path, through libsndfile's virtual I/O as libsndfile's own
// fuzzer reads (README.md here). Refusals (a2b::Error) are expected; anything
// else — a crash, a sanitizer report, another exception, an input slower than
// 1 s — is a bug.
#include <cstddef>
#include <cstdint>

#include "audio/audio.h"
#include "common/error.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  a2b::AudioOptions options;
  // A few bytes of FLAC can decode to minutes of audio, which takes a2b more
  // than a second to resample, as it would for a real recording that long.
  // Lower the duration limit so that the decoders' code, not their output
  // length, is what gets explored.
  options.limits.max_seconds = 30;
  try {
    a2b::load_audio_from_memory(data, size, "fuzz input", options);
  } catch (const a2b::Error&) {
  }
  return 0;
}
