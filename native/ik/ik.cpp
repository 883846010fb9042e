// Paper §5: 2D keypoints → rig pose (see ik.h for the conventions): the camera,
// forward kinematics, the solver's tables, and Solver::solve as the sequence of
// the chains (torso.cpp, arm.cpp, hand.cpp, fingers.cpp, piano.cpp, props.cpp).
#include "ik/ik.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "common/error.h"
#include "ik/frame_solve.h"
#include "motion/motion.h"

namespace a2b::ik {

Camera rest_camera(const rig::Rig& rig, double scale, double u0, double v0) {
  const Vec3 r = rig.rest_point(rig.keypoints[2].at), l = rig.rest_point(rig.keypoints[5].at);
  Camera c;
  c.scale = c.scale_z = scale;
  c.u0 = u0;
  c.v0 = v0;
  c.x0 = 0.5 * (r.x() + l.x());
  c.z0 = 0.5 * (r.z() + l.z());
  return c;
}

Camera align_camera_to_shoulders(const rig::Rig& rig, const float* k, int64_t frames) {
  Camera c = rest_camera(rig);
  const Vec3 r = rig.rest_point(rig.keypoints[2].at), l = rig.rest_point(rig.keypoints[5].at);
  const double rig_width = std::hypot(l.x() - r.x(), l.z() - r.z());
  double width = 0, mu = 0, mv = 0;
  int64_t n = 0;
  for (int64_t f = 0; f < frames; ++f) {
    const float* p = k + f * 100;
    if (motion::missing(p[4], p[5]) || motion::missing(p[10], p[11])) continue;
    width += std::hypot(p[10] - p[4], p[11] - p[5]);
    mu += 0.5 * (p[4] + p[10]);
    mv += 0.5 * (p[5] + p[11]);
    ++n;
  }
  if (n == 0 || !(width / n > 1e-3) || !(rig_width > 1e-6)) return c;
  c.scale = c.scale_z = width / n / rig_width;
  c.u0 = mu / n;
  c.v0 = mv / n;
  return c;
}

namespace {

// The image height at which the fingertips rest on the keys: the most common
// fingertip v, the middle of the densest `window` px of them. Not a
// percentile: the fingertips lifted (before a stroke, at rest off the keys)
// and the few pressed (one finger of five, below the others) would move it.
double resting_level(std::vector<float> v, double window) {
  std::sort(v.begin(), v.end());
  size_t best = 0, count = 0;
  for (size_t i = 0, j = 0; i < v.size(); ++i) {
    while (v[j] < v[i] - window) ++j;
    if (i - j + 1 > count) count = i - j + 1, best = j;
  }
  return v[best + count / 2];
}

}  // namespace

Camera piano_camera(const rig::Rig& rig, const float* k, int64_t frames) {
  Camera c = align_camera_to_shoulders(rig, k, frames);
  if (!rig.keyboard || rig.keyboard->direction > 0) return c;
  const rig::Keyboard& kb = *rig.keyboard;
  const std::vector<rig::Keyboard::Key> keys = kb.layout();
  const double metres_per_semitone = std::fabs(keys.back().centre.x() - keys.front().centre.x()) / (keys.size() - 1);
  c.scale = kPianoPxPerSemitone / metres_per_semitone;
  c.u0 = kPianoMiddleCu;
  c.x0 = 0;
  for (const rig::Keyboard::Key& key : keys)
    if (key.midi == 60) c.x0 = key.centre.x();
  c.scale_z = c.scale;
  // Up: the shoulders' mean (c.v0 ↔ c.z0) and the resting fingertips' level ↔ the key tops.
  std::vector<float> tips;
  for (int64_t f = 0; f < frames; ++f)
    for (int s = 0; s < 2; ++s)
      for (int j = 0; j < 5; ++j) {
        const int t = (s == 0 ? 8 : 29) + 4 + 4 * j;
        if (!motion::missing(k[f * 100 + 2 * t], k[f * 100 + 2 * t + 1])) tips.push_back(k[f * 100 + 2 * t + 1]);
      }
  const double drop_m = c.z0 - kb.origin.z();
  if (tips.size() < 50 || !(drop_m > 0.05)) return c;
  const double scale_z = (resting_level(tips, 3.0) - c.v0) / drop_m;
  // A clip whose fingertips are not below its shoulders is no pianist's: up as across.
  if (scale_z > 0.5 * c.scale && scale_z < 3 * c.scale) c.scale_z = scale_z;
  return c;
}

Camera align_camera(const rig::Rig& rig, const float* k, int64_t frames) {
  if (rig.instrument == "piano" && rig.keyboard && rig.keyboard->direction < 0) return piano_camera(rig, k, frames);
  return align_camera_to_shoulders(rig, k, frames);
}

Pose rest_pose(const rig::Rig& rig) {
  Pose p;
  p.local.assign(rig.bones.size(), Quat::Identity());
  forward_kinematics(rig, p);
  place_props(rig, p);
  return p;
}

void forward_kinematics(const rig::Rig& rig, Pose& pose) {
  const size_t n = rig.bones.size();
  pose.rot.resize(n);
  pose.head.resize(n);
  for (size_t b = 0; b < n; ++b) {
    const rig::Bone& bone = rig.bones[b];
    if (bone.parent < 0) {
      pose.rot[b] = (bone.local_rest * pose.local[b]).normalized();
      pose.head[b] = bone.local_head;
    } else {
      pose.rot[b] = (pose.rot[bone.parent] * bone.local_rest * pose.local[b]).normalized();
      pose.head[b] = pose.head[bone.parent] + pose.rot[bone.parent] * bone.local_head;
    }
  }
}

Vec3 point(const rig::Rig& rig, const Pose& pose, const rig::BonePoint& p) {
  return pose.head[p.bone] + pose.rot[p.bone] * p.local;
}

Vec3 keypoint(const rig::Rig& rig, const Pose& pose, int k) { return point(rig, pose, rig.keypoints[k].at); }

Vec3 hinge_axis(const rig::Rig& rig, const Pose& pose, int bone) {
  // Recomputed from the rig as the solver does (kept here so that tests check
  // the same axis the solver bends about).
  const rig::Bone& b = rig.bones[bone];
  Vec3 axis_rest = Vec3::Zero();
  const std::string& n = b.name;
  if (n.rfind("forearm.", 0) == 0) {
    const rig::Bone& u = rig.bones[b.parent];
    axis_rest = (u.tail - u.head).cross(b.tail - b.head).normalized();
  } else if (n.rfind("f_", 0) == 0 || n.rfind("thumb.", 0) == 0) {
    const int side = n.back() == 'R' ? 0 : 1;
    const rig::Hand& h = rig.hands[side];
    const Vec3 palm = rig.bones[h.hand].rest * h.palm_normal_local;
    // A finger's three joints share one hinge (a curl turns the finger about
    // it), taken at its first bone: there the bone is less than 90° from the
    // palm's plane, so (bone × palm normal) keeps its sign; further along a
    // curled finger the same product would flip.
    const rig::Bone* first = &b;
    if (n.rfind("f_", 0) == 0)
      while (first->parent >= 0 && rig.bones[first->parent].name.rfind("f_", 0) == 0) first = &rig.bones[first->parent];
    axis_rest = (first->tail - first->head).cross(palm).normalized();
  }
  return pose.rot[bone] * (b.rest.conjugate() * axis_rest);
}

Solver::Solver(const rig::Rig& rig, const Camera& camera, const SolverOptions& options)
    : rig_(rig), camera_(camera), options_(options) {
  const char* sides[2] = {"R", "L"};
  const char* fingers[5] = {"thumb", "f_index", "f_middle", "f_ring", "f_pinky"};
  for (int i = 0; i < 3; ++i) {
    spine_[i] = rig.bone("spine.00" + std::to_string(i + 1));
    neck_[i] = rig.bone("spine.00" + std::to_string(i + 4));
  }
  for (int s = 0; s < 2; ++s) {
    const std::string side = sides[s];
    shoulder_[s] = rig.bone("shoulder." + side);
    upper_[s] = rig.bone("upper_arm." + side);
    fore_[s] = rig.bone("forearm." + side);
    hand_[s] = rig.bone("hand." + side);
    for (int f = 0; f < 5; ++f)
      for (int j = 0; j < 3; ++j)
        finger_[s][f][j] = rig.bone(std::string(fingers[f]) + ".0" + std::to_string(j + 1) + "." + side);
  }
  if (!(camera_.scale > 0) || !std::isfinite(camera_.scale)) throw InvalidInput("camera scale must be positive");
  const Pose rest = rest_pose(rig);
  rest_ = rest;
  limit_cos_.resize(2 * rig.bones.size());
  for (size_t b = 0; b < rig.bones.size(); ++b) {
    limit_cos_[2 * b] = std::cos(0.5 * std::min(M_PI, rig.bones[b].max_swing));
    limit_cos_[2 * b + 1] = std::sin(0.5 * std::min(M_PI, rig.bones[b].max_twist));
  }
  hinge_local_.assign(rig.bones.size(), Vec3::Zero());
  hinge_limits_.resize(rig.bones.size());
  for (size_t b = 0; b < rig.bones.size(); ++b) {
    const rig::Bone& bone = rig.bones[b];
    HingeLimits& l = hinge_limits_[b];
    l.lo = bone.flex_min, l.hi = bone.flex_max, l.smax = bone.max_spread;
    l.clo = std::cos(l.lo), l.slo = std::sin(l.lo), l.chi = std::cos(l.hi), l.shi = std::sin(l.hi);
    l.sin_smax = std::sin(l.smax);
  }
  for (size_t b = 0; b < rig.bones.size(); ++b) {
    const Vec3 h = hinge_axis(rig, rest, static_cast<int>(b));
    if (h.allFinite() && h.norm() > 0.5) hinge_local_[b] = rig.bones[b].rest.conjugate() * h;
  }
  for (int s = 0; s < 2; ++s) {
    const rig::Bone& u = rig.bones[upper_[s]];
    const rig::Bone& f = rig.bones[fore_[s]];
    elbow_hinge_[s] = u.rest.conjugate() * (u.tail - u.head).cross(f.tail - f.head).normalized();
  }
  subtree_.assign(rig.bones.size(), {});
  for (int b = static_cast<int>(rig.bones.size()) - 1; b >= 0; --b) {
    // Parents come before children, so b's subtree in rig order is b, then its
    // children's subtrees merged in order.
    std::vector<int> all = {b};
    for (size_t c = b + 1; c < rig.bones.size(); ++c)
      if (rig.bones[c].parent == b) all.insert(all.end(), subtree_[c].begin(), subtree_[c].end());
    std::sort(all.begin(), all.end());
    subtree_[b] = all;
  }
}

Pose Solver::solve(const float* keypoints, const Pose* previous, SolveLog* log, double planned_bow) const {
  FrameSolve frame(*this, keypoints, previous);
  if (frame.piano() && options_.keyboard_clamp) frame.keep_hands_over_keyboard();
  frame.torso();
  frame.clavicles();
  frame.head();
  int held = 0;
  if (frame.violin_ready()) {
    frame.play_violin(planned_bow);  // the instrument holds the hands (violin.cpp): no continuity hold needed
  } else {
    frame.arms();
    frame.hands();  // each hand's orientation, then its fingers
    if (frame.piano() && options_.keyboard_depth) frame.fingertips_on_keys();
    held = frame.hold_hands_that_jump();  // continuity (frame_solve.cpp)
  }
  if (log) ++log->frames, log->held_hands += held;
  return frame.finish();  // the props placed, the pose checked finite
}

}  // namespace a2b::ik
