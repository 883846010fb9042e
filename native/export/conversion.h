// The one home of a2b's coordinate conversions (STYLE.md):
//   image (pixels, x right, y down)  ↔ rig (metres, Blender axes): ik::Camera;
//   Blender (Z up, the performer faces −Y) → glTF (Y up, the performer faces +Z):
//   (x, y, z) ↦ (x, z, −y), a rotation of −90° about X, as glTF-Blender-IO does.
// Rotations relative to a parent are unchanged by a change of basis, so only
// root nodes, mesh vertices and inverse bind matrices are converted.
#pragma once

#include <Eigen/Geometry>

namespace a2b::exporter {

inline Eigen::Vector3d to_gltf(const Eigen::Vector3d& p) { return {p.x(), p.z(), -p.y()}; }
inline Eigen::Quaterniond to_gltf_basis() { return Eigen::Quaterniond(Eigen::AngleAxisd(-M_PI / 2, Eigen::Vector3d::UnitX())); }
// An armature-space (Blender) orientation expressed in glTF's axes.
inline Eigen::Quaterniond to_gltf(const Eigen::Quaterniond& q) { return (to_gltf_basis() * q).normalized(); }

}  // namespace a2b::exporter
