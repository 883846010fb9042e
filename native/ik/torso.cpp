// The torso chain, paper §5 "spine": the hips stay fixed; spine.001–003 bend as
// one arc so that the shoulder midpoint and the shoulder line meet their
// keypoints; the clavicles put the shoulders on theirs; spine.004–006 (neck and
// head) turn so that the nose lands on its keypoint. Depth is not seen: each
// segment keeps its length and takes the depth nearest its rest pose.
#include "ik/frame_solve.h"

namespace a2b::ik {

// Spine.001–003 from the fixed hips, the shoulder midpoint and line.
void FrameSolve::torso() {
  if (!has_[2] || !has_[5]) return;
  const int* spine = sv_.spine_;
  const Vec3 c = pose_.head[spine[0]];
  const Vec3 sr0 = keypoint(rig_, pose_, 2), sl0 = keypoint(rig_, pose_, 5);
  const Vec3 m0 = 0.5 * (sr0 + sl0), v0 = m0 - c, d0 = sl0 - sr0;
  const Vec3 mt = reach(c, 0.5 * (T_[2] + T_[5]), v0.norm(), m0.y());
  Vec3 dt(T_[5].x() - T_[2].x(), 0, T_[5].z() - T_[2].z());
  // Yaw sign (unobservable in an orthographic view): the shoulder of the arm
  // that reaches further in the image comes forward.
  double yaw = depth_offset(d0.norm(), dt.norm());
  if (has_[4] && has_[7]) {
    const double reach_r = std::hypot(T_[4].x() - T_[2].x(), T_[4].z() - T_[2].z());
    const double reach_l = std::hypot(T_[7].x() - T_[5].x(), T_[7].z() - T_[5].z());
    if (reach_l > reach_r) yaw = -yaw;
  }
  dt.y() = yaw;
  const Quat R = frame_rotation(v0, d0, mt - c, dt);
  const Quat r = fraction(R, 1.0 / 3.0);  // a third at each vertebra
  for (int i = 0; i < 3; ++i) {
    set_global(spine[i], r * unposed_rot(spine[i]));
    fk_bone(spine[i]);
  }
  for (int s = 0; s < 2; ++s) fk_bone(sv_.shoulder_[s]), fk_bone(sv_.upper_[s]);
  // The chain bends as an arc: one swing of the whole chain about the hips
  // puts the shoulder midpoint on its target.
  const Vec3 m1 = 0.5 * (keypoint(rig_, pose_, 2) + keypoint(rig_, pose_, 5));
  const Vec3 mt1 = reach(c, 0.5 * (T_[2] + T_[5]), (m1 - c).norm(), m1.y());
  set_global(spine[0], swing(m1 - c, mt1 - c) * pose_.rot[spine[0]]);
  for (int i = 0; i < 3; ++i) fk_bone(spine[i]);
  for (int s = 0; s < 2; ++s) fk_bone(sv_.shoulder_[s]), fk_bone(sv_.upper_[s]);
}

// The clavicles: their tails onto the shoulder keypoints.
void FrameSolve::clavicles() {
  for (int s = 0; s < 2; ++s) {
    const int k = s == 0 ? 2 : 5;
    if (!has_[k]) continue;
    const int b = sv_.shoulder_[s];
    const Vec3 h = pose_.head[b], cur = keypoint(rig_, pose_, k);
    const Vec3 tgt = reach(h, T_[k], (cur - h).norm(), cur.y());
    set_global(b, swing(cur - h, tgt - h) * pose_.rot[b]);
  }
  for (int s = 0; s < 2; ++s) fk_bone(sv_.shoulder_[s]), fk_bone(sv_.upper_[s]);
  for (int i = 0; i < 3; ++i) fk_bone(sv_.neck_[i]);
}

// Spine.004–006 so that the nose lands on its keypoint (a third at each bone,
// then one swing of the chain about its base).
void FrameSolve::head() {
  if (!has_[0]) return;
  const int* neck = sv_.neck_;
  const Vec3 c = pose_.head[neck[0]];
  const Vec3 n0 = keypoint(rig_, pose_, 0);
  const Vec3 nt = reach(c, T_[0], (n0 - c).norm(), n0.y());
  const Quat r = fraction(swing(n0 - c, nt - c), 1.0 / 3.0);
  for (int i = 0; i < 3; ++i) {
    set_global(neck[i], r * unposed_rot(neck[i]));
    fk_bone(neck[i]);
  }
  const Vec3 n1 = keypoint(rig_, pose_, 0);
  const Vec3 nt1 = reach(c, T_[0], (n1 - c).norm(), n1.y());
  set_global(neck[0], swing(n1 - c, nt1 - c) * pose_.rot[neck[0]]);
  for (int i = 0; i < 3; ++i) fk_bone(neck[i]);
}

}  // namespace a2b::ik
