// The arm chain, paper §5 "arms": two-bone IK from the shoulder to the wrist.
// Each segment's depth comes from its 2D length against its full length (two
// signs per segment); of the four arms, the one nearest the unposed arm (on the
// piano: the wrist nearest the keyboard's depth) that does not bend the elbow
// beyond 150°. The upper arm is twisted so that the elbow's hinge lies across
// the bend: the forearm then bends only forward (no flipped elbow).
#include "ik/frame_solve.h"

namespace a2b::ik {

// The upper arm's orientation for elbow E and wrist W: along S→E, twisted so
// that the elbow's hinge is the bend's normal.
Quat FrameSolve::arm_rotation(int s, const Vec3& E, const Vec3& W) {
  const int ub = sv_.upper_[s], fb = sv_.fore_[s];
  const Vec3 S = pose_.head[ub];
  const Quat Uu = unposed_rot(ub);
  const Vec3 u = E - S, f = W - E;
  Quat qu = swing(Uu * Vec3::UnitY(), u) * Uu;
  const Vec3 bend = u.cross(f);
  if (bend.norm() > 1e-6 * rig_.bones[ub].length * rig_.bones[fb].length) {
    const Vec3 h = qu * sv_.elbow_hinge_[s];
    const Vec3 un = u.normalized();
    // The turn about the upper arm taking h onto the bend's normal, from its
    // cosine and sine by the half-angle formulas (no trigonometry).
    const Vec3 bn = bend.normalized();
    const double y = h.cross(bn).dot(un), x = h.dot(bn), r = std::sqrt(x * x + y * y);
    if (r > 1e-12) {
      const double c = x / r, ch = std::sqrt(std::max(0.0, 0.5 * (1 + c))),
                   sh = std::copysign(std::sqrt(std::max(0.0, 0.5 * (1 - c))), y);
      qu = (Quat(ch, sh * un.x(), sh * un.y(), sh * un.z()) * qu).normalized();
    }
  }
  return qu;
}

// The upper arm set to qu, the forearm aimed at the wrist W.
void FrameSolve::place_arm(int s, const Quat& qu, const Vec3& W) {
  const int ub = sv_.upper_[s], fb = sv_.fore_[s], hb = sv_.hand_[s];
  pose_.local[ub] = Quat::Identity();
  pose_.local[fb] = Quat::Identity();
  fk_bone(ub);
  set_global(ub, qu);
  fk_bone(ub);
  fk_bone(fb);
  set_global(fb, swing(dir_of(fb), W - pose_.head[fb]) * pose_.rot[fb]);
  fk_bone(fb);
  fk_bone(hb);
}

void FrameSolve::arms() {
  for (int s = 0; s < 2; ++s) arm(s);
}

void FrameSolve::arm(int s) {
  const int ke = s == 0 ? 3 : 6, kw = s == 0 ? 4 : 7;
  if (!has_[ke] || !has_[kw]) return;
  const int ub = sv_.upper_[s], fb = sv_.fore_[s], hb = sv_.hand_[s];
  fk_bone(ub), fk_bone(fb), fk_bone(hb);  // unposed under the solved torso
  const Vec3 S = pose_.head[ub];
  const Vec3 E0 = pose_.head[fb], W0 = pose_.head[hb];
  const double l1 = (E0 - S).norm(), l2 = (W0 - E0).norm();
  const double wrist_prior = piano_ && sv_.options_.keyboard_depth ? rig_.bones[hb].head.y() : W0.y();
  const Quat Uu = pose_.rot[ub];  // unposed (local still identity)
  double best = 1e300;
  Quat best_u = Uu;
  Vec3 bestW = W0;
  for (int se = 0; se < 2; ++se)
    for (int sw = 0; sw < 2; ++sw) {
      Vec3 E = reach(S, T_[ke], l1, se ? -1e9 : 1e9);
      Vec3 W = reach(E, T_[kw], l2, sw ? -1e9 : 1e9);
      const Vec3 u = E - S, f = W - E;
      const Quat qu = arm_rotation(s, E, W);
      const double cos_flex = u.normalized().dot(f.normalized());
      double cost = std::fabs(E.y() - E0.y()) / l1 + (piano_ ? 3.0 : 1.0) * std::fabs(W.y() - wrist_prior) / l2 +
                    0.3 * angle_of(Uu.conjugate() * qu) / M_PI;
      if (cos_flex < -0.8660254037844386) cost += 2;  // bent beyond 150°
      if (cost < best) best = cost, best_u = qu, bestW = W;
    }
  place_arm(s, best_u, bestW);
  arm_done_[s] = true;
}

}  // namespace a2b::ik
