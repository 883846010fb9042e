// Fuzzing harness: .npy arrays from memory (native/common/npy), the format of
// `a2b bake --keypoints` and of the dataset's sequences.
#include <cstddef>
#include <cstdint>
#include <string>

#include "common/error.h"
#include "common/npy.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    a2b::parse_npy(std::string(reinterpret_cast<const char*>(data), size), "fuzz.npy");
  } catch (const a2b::Error&) {
  }
  return 0;
}
