// The hand orientation, paper §5 "hands": the palm from the index and pinky
// roots around the wrist. Each root's depth has two signs; of the mirror
// images, the fingers' limits make the wrong one reproject badly, so the 2D
// residual of the knuckles decides, then the palm rule (palm down or up, as the
// rig's palm hint says). The fingers follow (fingers.cpp).
#include "ik/frame_solve.h"

namespace a2b::ik {

void FrameSolve::hands() {
  for (int s = 0; s < 2; ++s)
    if ((hand_done_[s] = orient_hand(s))) solve_fingers(s);
  all_fk();
}

// Hand s turned from its index and pinky roots; false (hand unposed) when the
// wrist or either root is missing.
bool FrameSolve::orient_hand(int s) {
  const int base = s == 0 ? 8 : 29;
  if (!has_[base] || !has_[base + 5] || !has_[base + 17]) return false;
  const int hb = sv_.hand_[s];
  fk_subtree(sv_.fore_[s]);
  const Vec3 W = pose_.head[hb];
  const Vec3 a0 = pose_.head[sv_.finger_[s][1][0]] - W, b0 = pose_.head[sv_.finger_[s][4][0]] - W;
  const Vec3 a2 = T_[base + 5] - T_[base], b2 = T_[base + 17] - T_[base];
  const double ya = depth_offset(a0.norm(), a2.norm()), yb = depth_offset(b0.norm(), b2.norm());
  auto scaled = [](Vec3 v, double L) {
    const double n = v.norm();
    return n > L ? Vec3(v * (L / n)) : v;
  };
  const Vec3 ax = scaled(a2, a0.norm()), bx = scaled(b2, b0.norm());
  const Vec3 palm_hint = rig_.hands[s].palm_hint;
  const Quat unposed = pose_.rot[hb];
  const double hand_len = rig_.bones[hb].length;
  // Each depth choice of the two roots, costed by how far it bends the angle
  // between them, the palm rule and the size of the turn.
  struct Candidate {
    double cost;
    Quat R;
  } cand[4];
  int nc = 0;
  for (int sa = -1; sa <= 1; sa += 2)
    for (int sb = -1; sb <= 1; sb += 2) {
      if ((ya < 1e-12 && sa > 0) || (yb < 1e-12 && sb > 0)) continue;  // the same candidate twice
      const Vec3 at(ax.x(), sa * ya, ax.z()), bt(bx.x(), sb * yb, bx.z());
      const double dot_err = std::fabs(at.dot(bt) - a0.dot(b0)) / (a0.norm() * b0.norm());
      const Quat R = frame_rotation(a0, b0, at, bt);
      const Vec3 palm = R * (unposed * rig_.hands[s].palm_normal_local);
      cand[nc++] = {dot_err * 4 - 0.5 * palm.dot(palm_hint) + 0.1 * angle_of(R) / M_PI, R};
    }
  for (int i = 1; i < nc; ++i)  // insertion sort of ≤ 4
    for (int k = i; k > 0 && cand[k].cost < cand[k - 1].cost; --k) std::swap(cand[k], cand[k - 1]);
  // The two most plausible are tried with their fingers (a mirror pair has equal costs).
  double best = 1e300;
  Quat bestR = cand[0].R;
  for (int i = 0; i < std::min(nc, 2); ++i) {
    pose_.local[hb] = Quat::Identity();
    set_global(hb, cand[i].R * unposed);
    fk_bone(hb);  // the knuckles' frames follow in finger_candidates
    // The knuckles' reach within their limits (first bones only) tells the mirror images apart.
    double r = 0;
    for (int f = 0; f < 5; ++f) {
      Vec3 d[2];
      if (finger_candidates(s, f, 0, d) > 0) r += finger_residual(s, f, 0, d[0]);
      const int kr = base + 1 + 4 * f;
      if (has_[kr]) r += dist2d(pose_.head[sv_.finger_[s][f][0]], T_[kr]);
    }
    double cost = cand[i].cost + 4 * r / hand_len;
    // Continuity: the turn from the previous frame's hand costs as much as a
    // quarter of the hand's length of 2D error per 90°.
    if (prev_) cost += 2 * angle_of(prev_->rot[hb].conjugate() * (cand[i].R * unposed)) / M_PI;
    if (cost < best) best = cost, bestR = cand[i].R;
  }
  pose_.local[hb] = Quat::Identity();
  set_global(hb, bestR * unposed);
  fk_subtree(hb);
  return true;
}

}  // namespace a2b::ik
