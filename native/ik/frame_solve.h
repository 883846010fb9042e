// One frame's solve in progress (paper §5): the 2D targets lifted into the
// rig's frame, the pose being built, and the chains that build it, each in its
// own file — torso.cpp (spine, clavicles, head), arm.cpp, hand.cpp (hand
// orientation), fingers.cpp, piano.cpp (the keyboard's extent and depth) and
// props.cpp (violin and bow). Solver::solve runs them in that order.
#pragma once

#include "ik/geometry.h"

namespace a2b::ik {

class FrameSolve {
 public:
  FrameSolve(const Solver& solver, const float* keypoints, const Pose* previous);

  // The chains, in the order Solver::solve runs them.
  void keep_hands_over_keyboard();  // piano.cpp
  void torso();                     // torso.cpp: spine.001–003
  void clavicles();                 // torso.cpp
  void head();                      // torso.cpp: spine.004–006
  void arms();                      // arm.cpp
  void hands();                     // hand.cpp, then fingers.cpp per hand
  void fingertips_on_keys();        // piano.cpp
  void play_violin(double planned_bow);  // violin.cpp: the violin, the bow and both hands on them (instead of hands());
                                        // planned_bow: the bow's position (0 frog … 1 tip), NaN: from the 2D
  int hold_hands_that_jump();       // frame_solve.cpp: continuity with the previous frame; the hands held
  Pose finish();                    // the props placed (props.cpp), the pose checked finite

  bool piano() const { return piano_; }
  bool violin_ready() const;  // violin.cpp: a violin rig with the points play_violin needs, contact on

 private:
  // Shared steps (frame_solve.cpp).
  bool set_global(int b, const Quat& q);
  void fk_bone(int b);
  void fk_subtree(int b);
  void all_fk();
  Quat unposed_rot(int b) const;
  Vec3 dir_of(int b) const { return Vec3(pose_.rot[b] * Vec3::UnitY()); }
  Vec3 reach(const Vec3& from, Vec3 target, double L, double prior_y) const;

  // Arm (arm.cpp).
  Quat arm_rotation(int s, const Vec3& E, const Vec3& W);
  void place_arm(int s, const Quat& qu, const Vec3& W);
  void arm(int s);

  // Hand orientation (hand.cpp).
  bool orient_hand(int s);

  // Fingers (fingers.cpp).
  int candidates_at(int f, int b, int kt, const Vec3& H, const Quat& U, const Vec3& pd, Vec3 cand[2]) const;
  int finger_candidates(int s, int f, int j, Vec3 cand[2]);
  double finger_residual(int s, int f, int j, const Vec3& d) const;
  void set_finger(int s, int f, int j, const Vec3& d);
  void solve_chain(int s, int f);
  void solve_fingers(int s);

  // Piano depth and reach (piano.cpp).
  bool thumb_beyond_reach(int s) const;
  void shift_hand_in_depth(int s, double lo, double hi);
  void pitch_hand_onto_keys(int s, double lo, double hi);
  void bend_knuckles_onto_keys(int s, double lo, double hi);

  // Violin (violin.cpp).
  void arm_to(int s, Vec3 W, int elbow_keypoint);
  void finger_to(int s, int f, const Vec3& target);

  const Solver& sv_;
  const rig::Rig& rig_;
  const bool piano_;
  const Pose* prev_;  // the previous frame's pose (FK included), or null
  Pose pose_;
  Vec3 T_[50];   // targets in the rig's frame (y unknown, set to 0)
  bool has_[50];  // and their presence
  bool arm_done_[2] = {false, false};
  bool hand_done_[2] = {false, false};  // the hand was turned from its keypoints (hand.cpp)
  bool props_placed_ = false;  // play_violin placed the props itself
  double tip_lo_ = -1e300, tip_hi_ = 1e300;  // the fingertips' depth band while it is enforced
  bool thumb_straight_ = false;  // the thumb being solved aims every bone at its tip's target (piano.cpp)
};

}  // namespace a2b::ik
