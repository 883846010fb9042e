// Fuzzing harness: the JSON of a take (native/dataset): one OpenPose frame
// and the take.json sidecar; each input goes through both parsers.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "common/error.h"
#include "dataset/ingest.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::vector<a2b::dataset::Detection> people;
  std::string why;
  a2b::dataset::parse_openpose(text, people, why);  // false + why for a bad frame: no exception
  try {
    a2b::dataset::parse_sidecar(text, "take");
  } catch (const a2b::Error&) {
  }
  return 0;
}
