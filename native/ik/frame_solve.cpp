// One frame's solve: the targets, and the steps every chain uses (see frame_solve.h).
#include "ik/frame_solve.h"

#include "common/error.h"
#include "motion/motion.h"

namespace a2b::ik {

FrameSolve::FrameSolve(const Solver& solver, const float* kp, const Pose* previous)
    : sv_(solver),
      rig_(solver.rig_),
      piano_(rig_.instrument == "piano" && rig_.keyboard.has_value()),
      prev_(previous && previous->rot.size() == rig_.bones.size() ? previous : nullptr) {
  pose_.local.assign(rig_.bones.size(), Quat::Identity());
  pose_.rot = sv_.rest_.rot;  // the rest pose's FK, computed once
  pose_.head = sv_.rest_.head;
  for (int k = 0; k < 50; ++k) {
    has_[k] = !motion::missing(kp[2 * k], kp[2 * k + 1]);
    T_[k] = has_[k] ? sv_.camera_.unproject(kp[2 * k], kp[2 * k + 1], 0.0) : Vec3::Zero();
  }
}

// Sets bone b's armature orientation to q (through its local rotation, clamped
// to the bone's limits); true when the bone's orientation is q itself. Its FK
// is left to the caller.
bool FrameSolve::set_global(int b, const Quat& q) {
  const rig::Bone& bone = rig_.bones[b];
  const Quat parent = bone.parent >= 0 ? pose_.rot[bone.parent] : Quat::Identity();
  // local = local_rest⁻¹ · parent⁻¹ · q: unit quaternions, renormalised once.
  const Quat local = (bone.local_rest.conjugate() * (parent.conjugate() * q)).normalized();
  // Within the limits (no trigonometry): the twist about Y is (w, 0, y, 0)/t with
  // t = √(w² + y²), and the remaining swing's w is t.
  const double t = std::sqrt(local.w() * local.w() + local.y() * local.y());
  const bool within = t >= sv_.limit_cos_[2 * b] && std::fabs(local.y()) <= sv_.limit_cos_[2 * b + 1] * t;
  pose_.local[b] = within ? local : clamp_rotation(local, bone.max_swing, bone.max_twist);
  return within;
}

// Bone b's orientation and head from its parent's and its local rotation.
void FrameSolve::fk_bone(int b) {
  const rig::Bone& bone = rig_.bones[b];
  if (bone.parent < 0) {
    pose_.rot[b] = (bone.local_rest * pose_.local[b]).normalized();
    pose_.head[b] = bone.local_head;
  } else {
    // Products of unit quaternions: no renormalising (forward_kinematics() does, once, at the end).
    pose_.rot[b] = pose_.rot[bone.parent] * (bone.local_rest * pose_.local[b]);
    pose_.head[b] = pose_.head[bone.parent] + pose_.rot[bone.parent] * bone.local_head;
  }
}

// Recomputes bone b and everything under it.
void FrameSolve::fk_subtree(int b) {
  for (int c : sv_.subtree_[b]) fk_bone(c);
}

void FrameSolve::all_fk() { forward_kinematics(rig_, pose_); }

// Bone b's orientation with its local rotation identity, under its posed parent.
Quat FrameSolve::unposed_rot(int b) const {
  const rig::Bone& bone = rig_.bones[b];
  return bone.parent >= 0 ? Quat((pose_.rot[bone.parent] * bone.local_rest).normalized()) : bone.local_rest;
}

// A point at the 2D target's (x, z), at distance L from `from`, depth chosen
// closest to `prior_y`; the 2D offset is shortened to L when it is longer.
Vec3 FrameSolve::reach(const Vec3& from, Vec3 target, double L, double prior_y) const {
  Vec3 d(target.x() - from.x(), 0, target.z() - from.z());
  const double n = d.norm();
  if (n > L) d *= L / n;
  const double off = depth_offset(L, std::min(n, L));
  const double y = std::fabs(from.y() + off - prior_y) <= std::fabs(from.y() - off - prior_y) ? off : -off;
  return Vec3(from.x() + d.x(), from.y() + y, from.z() + d.z());
}

// Continuity (issue "A performer who plays": no pose the neighbours do not
// support). A hand whose fresh solve puts one of its 21 points more than
// kJump from where the previous frame had it, while its 2D points lie within
// kStill of the previous pose's image, has popped to another of the 2D's
// depth solutions (a mirror image, a finger's other depth, a last-resort pitch
// onto the keys): it keeps the previous frame's hand and finger rotations
// under its freshly solved forearm. When the 2D moves on, the fresh solve is
// taken again. Returns the number of hands held.
int FrameSolve::hold_hands_that_jump() {
  if (!prev_) return 0;
  constexpr double kJump = 0.08, kStill = 0.04;
  int held = 0;
  for (int s = 0; s < 2; ++s) {
    const int base = s == 0 ? 8 : 29;
    double jump = 0, moved = 0;
    for (int k = base; k < base + 21; ++k) {
      const Vec3 was = keypoint(rig_, *prev_, k);
      jump = std::max(jump, (keypoint(rig_, pose_, k) - was).norm());
      if (has_[k]) moved = std::max(moved, dist2d(was, T_[k]));
    }
    if (jump <= kJump || moved >= kStill) continue;
    for (int b : sv_.subtree_[sv_.hand_[s]]) pose_.local[b] = prev_->local[b];
    all_fk();
    ++held;
  }
  return held;
}

// The props placed for the solved body (props.cpp; play_violin places its own), and the pose checked finite.
Pose FrameSolve::finish() {
  if (!props_placed_) place_props(rig_, pose_);
  for (const Quat& q : pose_.local)
    if (!std::isfinite(q.w()) || !std::isfinite(q.x()) || !std::isfinite(q.y()) || !std::isfinite(q.z()))
      throw Error("IK produced a non-finite rotation (rig " + rig_.path + ")");
  return pose_;
}

}  // namespace a2b::ik
