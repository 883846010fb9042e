// A bone map proposed from a rig's own bone names, for rigs a2b has no map
// for: the animator corrects it in the add-on's panel and saves it as a
// bone-map JSON (rigs/README.md). The names are read by convention —
// Rigify (metarig names, or a generated rig's FK controls), Mixamo, the Unreal
// mannequin, Character Creator / iClone, VRM, 3D-package exports like
// assimp's "B_UpperArm_Left" — with the side written as .L/_R/.l/_r, L_/R_,
// Left/Right; the hierarchy, when given, orders the spine and neck chains and
// finds the hips (the bone above both thighs and the spine).
#pragma once

#include <string>
#include <vector>

#include "rig/rig.h"

namespace a2b::rig {

// The a2b bones a bone map places: required_bones() and the legs (thigh,
// shin, foot), which the retarget keys in a2b's rest pose.
const std::vector<std::string>& mappable_bones();

// A map from every mappable a2b bone to one of `names` ("" where no bone fits).
// `parents[i]` is the parent of names[i] ("" for a root); `parents` may be
// empty, then chains are ordered by the numbers in their names. No prefixes:
// the proposal names the rig's bones exactly as they are.
BoneMap propose_bone_map(const std::vector<std::string>& names, const std::vector<std::string>& parents,
                         const std::string& target);

// The map as bone-map JSON text, which parse_bone_map reads back.
std::string bone_map_json(const BoneMap& map);

}  // namespace a2b::rig
