// Fuzzing harness: model files from memory (native/model): the safetensors
// container and every check of load_model on the tensors and metadata.
#include <cstddef>
#include <cstdint>
#include <string>

#include "common/error.h"
#include "model/model.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    a2b::parse_model(std::string(reinterpret_cast<const char*>(data), size), "fuzz.safetensors");
  } catch (const a2b::Error&) {
  }
  return 0;
}
