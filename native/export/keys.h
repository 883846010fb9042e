// How a clip's channels are keyed in the glTF (gltf.h): a LINEAR key on every
// frame (the default), or thinned by the core's key reduction
// (motion/key_reduction.h, the one the Blender add-on uses through
// _a2b.reduce_keys) to a tolerance, Bezier (glTF CUBICSPLINE) or linear (glTF
// LINEAR, slerp for rotations), on ones or twos, a channel that never moves
// dropped (the node's static pose, the first frame's, holds its value).
#pragma once

#include <cstdint>
#include <vector>

#include "motion/key_reduction.h"
#include "motion/motion.h"

namespace a2b::exporter {

struct ClipKeys {
  bool reduce = false;                    // false: a LINEAR key on every frame
  motion::KeyReductionOptions reduction;  // used when `reduce`
};

// What the keying made of a clip: keys are counted per component (a rotation
// key is 4), as the add-on counts them.
struct KeyReport {
  int64_t keys_before = 0, keys_after = 0;
  int channels_before = 0, channels_after = 0;
  double max_degrees = 0;   // largest turn of a reduced rotation from the bake, any frame
  double max_distance = 0;  // largest distance of a reduced location, metres
};

// One animation channel as the glTF sampler holds it.
struct ChannelKeys {
  bool dropped = false;                 // constant: no channel is written
  std::vector<int64_t> frames;          // the frames that hold a key
  std::vector<float> output;            // LINEAR: the values; CUBICSPLINE: in-tangent, value, out-tangent per key
  const char* interpolation = "LINEAR";  // or "CUBICSPLINE"
};

// Keys one channel: `values` [F × n] in glTF order, a rotation (n = 4,
// x y z w, sign-continuous) or a translation; tangents are per second at
// `fps`. Adds to `report`.
ChannelKeys key_channel(const std::vector<double>& values, int64_t F, int n, bool rotation, motion::FrameRate fps,
                        const ClipKeys& keys, KeyReport& report);

}  // namespace a2b::exporter
