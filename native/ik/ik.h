// 2D keypoints → a posed rig, paper §5: rig alignment from the average
// shoulders; the spine from the fixed hips to the shoulder midpoint; arm IK to
// the wrist with the depth of each segment from its 2D length against its full
// length; hand rotation from the index and pinky roots (the palm rule picks
// palm-down or palm-up); finger joints from their 2D joints; the head from the
// nose; joint limits; the piano's keyboard fixing the hands' depth; on the
// violin, the instrument held on the jaw, the bow across the strings and both
// hands on them (violin.h; with violin_contact off, the paper's look-ats: the
// violin aimed at the left hand, the bow at the bridge). A part whose
// keypoints are missing keeps its rest pose.
//
// Camera model: orthographic (weak perspective), the performer seen from the
// front (from −Y looking toward +Y): image u = u0 + s·(x − x0), v = v0 − s·(z − z0),
// with (x0, z0) the rest pose's shoulder midpoint. Depth (y) is not observed:
// a segment of length L seen with length d has depth offset ±√(L² − d²); the
// sign is chosen per joint, closest to the unposed position (or, on the piano,
// the keyboard's depth for the wrists), among the choices that bend no joint
// the wrong way. All arithmetic is double; outputs are checked finite.
//
// Fingers (not the thumb) bend on hinges with the rig's flexion range (limits
// "flex", measured from the parent bone about the hinge, positive toward the
// palm) and a small sideways "spread": of a bone's two exact depths the one
// within the limits is taken (both: the smaller turn from rest, unless the next
// bone then reprojects worse); neither: the nearest reprojection the limits
// allow. So a joint never bends backwards past its range, whatever the input;
// the 2D error gives way instead. The hand's two mirror images are told apart
// by how well the knuckles reproject within their limits, then the palm rule.
//
// Piano (SolverOptions::keyboard_depth): depth is free in this camera, so the
// fingertips are held within the keys' depth (5 mm inside the front and back
// edges): the hand moves in depth (the wrist by two-bone IK, the elbow as near
// its 2D point as the arm allows; beyond reach the wrist's 2D gives way); a
// finger still off the keys takes the depths that keep its tip on them; then
// the wrist pitches, then the knuckle bends, within their limits. Along the
// keys (keyboard_clamp) the hand is brought back over the keyboard's ends.
// The four fingers set the hand's depth and pitch; the thumb, which a wide
// chord stretches sideways at its base's depth, only turns at its base (and,
// when its key is beyond its bent reach, aims straight at it).
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

#include <Eigen/Dense>

#include "rig/rig.h"

namespace a2b::ik {

using rig::Quat;
using rig::Vec3;
using Vec2 = Eigen::Vector2d;

struct Camera {
  double scale = 750;        // pixels per metre across (u), and up above the shoulders' level z0
  double scale_z = 750;      // pixels per metre up below z0 (the arms' drop); equal to scale but for the piano's camera
  double u0 = 960, v0 = 420;  // the pixel of (x0, z0)
  double x0 = 0, z0 = 0;
  Vec2 project(const Vec3& p) const {
    const double dz = p.z() - z0;
    return {u0 + scale * (p.x() - x0), v0 - (dz >= 0 ? scale : scale_z) * dz};
  }
  // The point at depth y seen at pixel (u, v).
  Vec3 unproject(double u, double v, double y) const {
    return {x0 + (u - u0) / scale, y, z0 + (v0 - v) / (v <= v0 ? scale : scale_z)};
  }
};

// A camera that frames the rig's rest shoulders at (u0, v0) with `scale` px/m.
Camera rest_camera(const rig::Rig& rig, double scale = 750, double u0 = 960, double v0 = 420);
// Paper §5 "alignment": the scale from the clip's average shoulder width over the
// rig's, the average shoulder midpoint onto the rig's. Falls back to rest_camera
// when no frame shows both shoulders. `keypoints` is [frames × 100] pixels.
Camera align_camera_to_shoulders(const rig::Rig& rig, const float* keypoints, int64_t frames);

// a2b's image frame for the piano (DESIGN.md "Keypoints", synth/performer.cpp):
// middle C under u = 960, 10.5 px per semitone, the pitch rising toward the
// image's left (the performer faces the camera).
constexpr double kPianoMiddleCu = 960, kPianoPxPerSemitone = 10.5;

// The piano's camera: across, the keyboard of the image frame onto the rig's
// keys (a hand over a note in the image is over its key); up, two levels the
// clip shows — the shoulders' mean onto the rig's shoulders and the resting
// fingertips' (the most common fingertip v) onto the key tops —
// so that the arm's drop from the shoulder to the keys is the rig's own (the
// head and shoulders, above that level, keep the across scale).
// Without fingertips, up is scaled as across. Needs a keyboard rising along −X.
Camera piano_camera(const rig::Rig& rig, const float* keypoints, int64_t frames);

// The camera a bake uses: piano_camera for a piano rig whose keys rise along −X,
// else align_camera_to_shoulders.
Camera align_camera(const rig::Rig& rig, const float* keypoints, int64_t frames);

struct PropPose {
  Vec3 location = Vec3::Zero();
  Quat rotation = Quat::Identity();
};

struct Pose {
  std::vector<Quat> local;  // per bone: rotation from the rest pose, in the bone's rest frame (Blender's pose basis)
  std::vector<Quat> rot;    // per bone: orientation in armature space
  std::vector<Vec3> head;   // per bone: head in armature space
  std::vector<PropPose> props;  // per rig prop, armature space
};

Pose rest_pose(const rig::Rig& rig);
void forward_kinematics(const rig::Rig& rig, Pose& pose);  // rot, head from local
Vec3 point(const rig::Rig& rig, const Pose& pose, const rig::BonePoint& p);
Vec3 keypoint(const rig::Rig& rig, const Pose& pose, int k);
Vec3 prop_point(const rig::Rig& rig, const Pose& pose, int prop, const Vec3& local);
// Places the rig's props for `pose` (static props at rest, look-at props aimed).
void place_props(const rig::Rig& rig, Pose& pose);

// The elbow's hinge axis and the fingers' flexion axes, for checks: the axis of
// bone b in armature space for `pose` (unit; bending toward the palm or the
// front of the arm is a positive rotation about it).
Vec3 hinge_axis(const rig::Rig& rig, const Pose& pose, int bone);

class FrameSolve;

// What the solver did that a reader of its output should know.
struct SolveLog {
  int64_t frames = 0;
  int64_t held_hands = 0;  // a hand kept from the previous frame: its fresh solve jumped where its 2D points did not
};

struct SolverOptions {
  bool keyboard_depth = true;   // piano rigs: fingertips held within the keys' depth (see above)
  bool keyboard_clamp = true;   // piano rigs: keep the hands over the keyboard's extent
  bool violin_contact = true;   // violin rigs: the violin, bow and hands as the instrument dictates (violin.h)
};

// A finger hinge's limits (rig::Bone's flex range and spread) with their sines
// and cosines, so that the solver checks exact solutions without trigonometry
// (a flexion range is under 180°).
struct HingeLimits {
  double lo = -M_PI, hi = M_PI, smax = M_PI / 2;
  double clo = -1, slo = 0, chi = -1, shi = 0, sin_smax = 1;
};

class Solver {
 public:
  Solver(const rig::Rig& rig, const Camera& camera, const SolverOptions& options = {});
  // One frame: 100 floats (x, y pixels per keypoint; NaN or (0, 0) = missing).
  // `previous`, the pose solved for the frame before (with its FK), holds
  // continuity: where the 2D allows two depths (a hand's mirror image, a
  // finger bone's two exact solutions), the one nearer the previous frame's
  // wins unless the other reprojects clearly better, so a joint does not pop.
  // A hand whose solve jumps more than 8 cm from the previous frame where its
  // 2D points moved less than 4 cm from the previous pose's keeps the previous
  // frame's hand and finger rotations (counted in `log`). A violin rig's bow
  // is at `planned_bow` (0 frog … 1 tip of the part the arm reaches) when it
  // is finite (pipeline.h: planned from the sound), else where the 2D right
  // hand puts it.
  Pose solve(const float* keypoints, const Pose* previous = nullptr, SolveLog* log = nullptr,
             double planned_bow = NAN) const;
  const Camera& camera() const { return camera_; }

 private:
  friend class FrameSolve;  // one frame's solve, chain by chain (frame_solve.h)
  const rig::Rig& rig_;
  Camera camera_;
  SolverOptions options_;
  std::vector<Vec3> hinge_local_;  // per bone, the flexion axis in its rest frame (zero when none)
  Vec3 elbow_hinge_[2];            // per side, the elbow's hinge in the upper arm's rest frame
  std::vector<std::vector<int>> subtree_;  // per bone, itself and its descendants in rig order
  Pose rest_;                      // the rest pose (its FK), the start of every solve
  std::vector<HingeLimits> hinge_limits_;  // per bone, its flexion range with sines and cosines
  std::vector<double> limit_cos_;  // per bone, cos(½ max swing) and sin(½ max twist): the limits without trigonometry
  int spine_[3], neck_[3], shoulder_[2], upper_[2], fore_[2], hand_[2];
  int finger_[2][5][3];
};

}  // namespace a2b::ik
