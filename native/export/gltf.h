// glTF 2.0 export of a bake (binary .glb or .gltf with the buffer embedded),
// through tinygltf. Layout:
//   scene nodes: the root bone "spine" (the skeleton, bone nodes named as the
//   rig's bones), "mannequin" (the skinned mesh: shapes per bone, each skinned
//   rigidly to its bone), one node per prop ("piano", "bench", "violin", "bow").
//   One animation named after the recording: a rotation channel per IK-driven
//   bone and translation + rotation channels for the violin and the bow, LINEAR,
//   keyed at every frame f at time f/fps (time 0 = the recording's first sample),
//   or with the keys reduced (keys.h: CUBICSPLINE or LINEAR, constant channels
//   dropped).
// Every value is checked finite before anything is written; the file is
// written atomically.
#pragma once

#include <string>
#include <vector>

#include "export/keys.h"
#include "ik/ik.h"
#include "motion/motion.h"
#include "rig/rig.h"

namespace a2b::exporter {

struct Clip {
  std::string name;  // the animation's name (the recording's stem)
  motion::FrameRate fps;
  std::vector<ik::Pose> frames;
};

// Builds the file's bytes (GLB when binary, else glTF JSON with a data URI).
// Throws Error naming the frame, bone and value when one is not finite.
// `keys`: how the channels are keyed; `report`, when given, receives what that made.
std::string encode_gltf(const rig::Rig& rig, const Clip& clip, bool binary, const ClipKeys& keys = {},
                        KeyReport* report = nullptr);
// Writes `path` (.glb → binary, .gltf → JSON) atomically.
void write_gltf(const std::string& path, const rig::Rig& rig, const Clip& clip, const ClipKeys& keys = {},
                KeyReport* report = nullptr);

// The bones a bake animates (the IK-driven ones), in rig order.
std::vector<int> animated_bones(const rig::Rig& rig);

}  // namespace a2b::exporter
