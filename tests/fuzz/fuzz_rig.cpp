// Fuzzing harness: rig and bone-map files from text (native/rig); each input
// goes through both loaders. A rig that loads must also give its keyboard's
// layout, the first thing the piano IK asks of it.
#include <cstddef>
#include <cstdint>
#include <string>

#include "common/error.h"
#include "rig/rig.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const a2b::rig::Rig rig = a2b::rig::parse_rig(text, "fuzz.json");
    if (rig.keyboard) rig.keyboard->layout();
  } catch (const a2b::Error&) {
  }
  try {
    a2b::rig::parse_bone_map(text, "fuzz.json");
  } catch (const a2b::Error&) {
  }
  return 0;
}
