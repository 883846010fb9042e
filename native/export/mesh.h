// Triangle meshes of the mannequin and the props, built from the rig's
// shapes (capsules, ellipsoids, boxes, cylinders, the 88 keys), in Blender
// axes and metres. Shared by the glTF export and the Blender add-on (through
// _a2b.rig_meshes), so that both show the same performer.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "rig/rig.h"

namespace a2b::exporter {

// Triangle mesh in construction: positions, per-vertex normals, one joint per vertex.
struct MeshData {
  std::vector<float> pos, nrm;
  std::vector<uint8_t> joints;
  std::vector<uint32_t> idx;
  uint32_t base() const { return static_cast<uint32_t>(pos.size() / 3); }
  void vertex(const rig::Vec3& p, const rig::Vec3& n, int joint);
};

// Appends shape `s` to the part of its material, each vertex bound to `joint`.
void add_shape(std::map<std::string, MeshData>& by_material, const rig::Rig& rig, const rig::Shape& s, int joint);

// The mannequin by material, each vertex rigid to its shape's bone (joint = bone index).
std::map<std::string, MeshData> mannequin_mesh(const rig::Rig& rig);
// Prop `prop` by material (in the prop's own frame when animated, else in armature space).
std::map<std::string, MeshData> prop_mesh(const rig::Rig& rig, int prop);

}  // namespace a2b::exporter
