// Rotations and distances the IK chains share (paper §5 works in 3D rotations
// of the rig's bones, from 2D image offsets): the smallest rotation between two
// directions, the rotation between two frames, joint-limit clamping, and the
// depth a segment needs to have its full length when seen at a 2D length.
#pragma once

#include <algorithm>
#include <cmath>

#include "ik/ik.h"

namespace a2b::ik {

constexpr double kEps = 1e-9;

// The smallest rotation taking direction `from` to `to`; identity when either is ~0.
Quat swing(const Vec3& from, const Vec3& to);

inline double angle_of(const Quat& q) { return 2 * std::acos(std::min(1.0, std::fabs(q.w()))); }

// q^t, 0 ≤ t ≤ 1, along the shortest arc.
inline Quat fraction(const Quat& q, double t) { return Quat::Identity().slerp(t, q).normalized(); }

// Limits a pose rotation: its twist about the bone's Y axis to max_twist and
// the remaining swing to max_swing.
Quat clamp_rotation(const Quat& q_in, double max_swing, double max_twist);

// The rotation taking the frame of (v0, d0) onto that of (v1, d1): v exactly, d
// as close as it can. Falls back to a swing of v when a pair is degenerate.
Quat frame_rotation(const Vec3& v0, const Vec3& d0, const Vec3& v1, const Vec3& d1);

// The distance of two points in the image plane (x, z).
inline double dist2d(const Vec3& a, const Vec3& b) {
  const double x = a.x() - b.x(), z = a.z() - b.z();
  return std::sqrt(x * x + z * z);
}

// Depth offset of a segment of length L whose 2D (x, z) offset is d: √(L² − |d|²) ≥ 0.
inline double depth_offset(double L, double d) { return std::sqrt(std::max(0.0, L * L - d * d)); }

}  // namespace a2b::ik
