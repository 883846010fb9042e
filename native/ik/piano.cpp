// The piano's chain, paper §5 "piano": the keyboard fixes what the image cannot
// say. Along the keys, a hand beyond the keyboard's ends is brought back over
// it. In depth (free in this camera) the fingertips are held within the keys'
// depth, 5 mm inside the front and back edges: the hand moves in depth (the
// wrist by two-bone IK, the elbow as near its 2D point as the arm allows;
// beyond reach the wrist's 2D gives way); a finger still off the keys takes the
// depths that keep its tip on them; then the wrist pitches, then the knuckle
// bends, within their limits.
#include "ik/frame_solve.h"

namespace a2b::ik {
namespace {

// Piano: how far inside the keys' front and back edges the fingertips are kept (m).
constexpr double kKeyMargin = 0.005;
// The arm's furthest reach toward the keys' depth, of its length: the elbow
// stays bent (at most about 157°) rather than locking straight.
constexpr double kMaxReach = 0.98;
// How much further onto the keys the four fingers go for a thumb in front of them, at most (m).
constexpr double kFingerInset = 0.04;

// Two-bone IK with a 3D end: the elbow on its circle about S→W, at the point
// whose image is nearest to the elbow's 2D target (x, z of `elbow`). W is
// brought within reach first.
Vec3 two_bone_elbow(const Vec3& S, Vec3& W, double l1, double l2, const Vec3& elbow) {
  Vec3 v = W - S;
  double D = v.norm();
  const double dmax = (l1 + l2) * (1 - 1e-6), dmin = std::fabs(l1 - l2) * (1 + 1e-6) + 1e-9;
  if (D < 1e-12) v = Vec3(0, -1, 0), D = 0;
  const Vec3 n = v / std::max(D, 1e-12);
  if (D > dmax || D < dmin) {
    D = std::clamp(D, dmin, dmax);
    W = S + n * D;
  }
  const double a = (l1 * l1 - l2 * l2 + D * D) / (2 * D);
  const double r = std::sqrt(std::max(0.0, l1 * l1 - a * a));
  const Vec3 C = S + n * a;
  const Vec3 t = std::fabs(n.y()) < 0.9 ? Vec3::UnitY() : Vec3::UnitX();
  const Vec3 e1 = n.cross(t).normalized(), e2 = n.cross(e1);
  // The elbow's image: c + A cos φ + B sin φ; the nearest point to the target by
  // 32 samples (a rotation recurrence, no trigonometry) and Newton steps.
  const double Ax = r * e1.x(), Az = r * e1.z(), Bx = r * e2.x(), Bz = r * e2.z();
  const double cx = C.x() - elbow.x(), cz = C.z() - elbow.z();
  auto err2 = [&](double c, double s) {
    const double x = cx + Ax * c + Bx * s, z = cz + Az * c + Bz * s;
    return x * x + z * z;
  };
  constexpr int N = 32;
  const double cs = std::cos(2 * M_PI / N), sn = std::sin(2 * M_PI / N);
  double c = 1, s = 0, be = 1e300, bp = 0;
  for (int i = 0; i < N; ++i) {
    const double e = err2(c, s);
    if (e < be) be = e, bp = 2 * M_PI * i / N;
    const double c2 = c * cs - s * sn;
    s = s * cs + c * sn;
    c = c2;
  }
  for (int it = 0; it < 6; ++it) {  // Newton on f(φ) = |image − target|² / 2
    const double co = std::cos(bp), si = std::sin(bp);
    const double x = cx + Ax * co + Bx * si, z = cz + Az * co + Bz * si;
    const double dx = -Ax * si + Bx * co, dz = -Az * si + Bz * co;
    const double ddx = -Ax * co - Bx * si, ddz = -Az * co - Bz * si;
    const double g = x * dx + z * dz, h = dx * dx + dz * dz + x * ddx + z * ddz;
    if (!(h > 1e-15)) break;
    const double step = std::clamp(-g / h, -M_PI / N, M_PI / N);
    bp += step;
    if (std::fabs(step) < 1e-10) break;
  }
  return C + r * (std::cos(bp) * e1 + std::sin(bp) * e2);
}

}  // namespace

// A thumb stretched to a far key: its tip's 2D target lies beyond what the
// thumb reaches bent (90 % of its length from its base), so each bone aims
// at the tip's target instead of at its own joint's — the straight thumb
// reaches furthest (bone by bone, a curl shortened to the image falls short).
bool FrameSolve::thumb_beyond_reach(int s) const {
  const int tip = (s == 0 ? 8 : 29) + 4, base = sv_.finger_[s][0][0];
  if (!has_[tip]) return false;
  double length = 0;
  for (int j = 0; j < 3; ++j) length += rig_.bones[sv_.finger_[s][0][j]].length;
  return dist2d(pose_.head[base], T_[tip]) > 0.9 * length;
}

// A hand beyond the keyboard's ends (10 cm margin) is brought back over the
// keys: its wrist and hand targets move along x together (its 2D shape is kept).
void FrameSolve::keep_hands_over_keyboard() {
  const double margin = 0.10;
  const double lo = rig_.keyboard->x_min() + margin, hi = rig_.keyboard->x_max() - margin;
  for (int s = 0; s < 2; ++s) {
    const int w = s == 0 ? 4 : 7, base = s == 0 ? 8 : 29;
    if (!has_[w]) continue;
    const double dx = std::clamp(T_[w].x(), lo, hi) - T_[w].x();
    if (dx == 0) continue;
    T_[w].x() += dx;
    for (int k = base; k < base + 21; ++k) T_[k].x() += dx;
  }
}

// The fingertips within the keys' depth, for each solved arm: the hand shifted
// in depth, then pitched, then the knuckles bent.
void FrameSolve::fingertips_on_keys() {
  const rig::Keyboard& kb = *rig_.keyboard;
  const double lo = kb.y_back() + kKeyMargin, hi = kb.y_front() - kKeyMargin;
  for (int s = 0; s < 2; ++s) {
    if (!arm_done_[s] || !hand_done_[s]) continue;  // a hand without keypoints keeps its rest pose
    shift_hand_in_depth(s, lo, hi);
    pitch_hand_onto_keys(s, lo, hi);
    bend_knuckles_onto_keys(s, lo, hi);
  }
}

// Depth is not seen, so the whole hand is moved along Y (the wrist to its new
// depth by two-bone IK, the elbow as near its 2D point as the arm allows; the
// hand keeps its orientation), up to three times.
void FrameSolve::shift_hand_in_depth(int s, double lo, double hi) {
  const int ke = s == 0 ? 3 : 6, base = s == 0 ? 8 : 29;
  int stuck = 0;  // the sign of the depth the arm could not reach
  for (int pass = 0; pass < 3; ++pass) {
    if (pass == 1) {  // after a shift: a finger still off the keys takes the depths that keep its tip on them
      tip_lo_ = lo, tip_hi_ = hi;
      for (int f = 0; f < 5; ++f) {
        const double y = keypoint(rig_, pose_, base + 4 + 4 * f).y();
        if (y < lo - 2e-4 || y > hi + 2e-4) solve_chain(s, f);
      }
      tip_lo_ = -1e300, tip_hi_ = 1e300;
    }
    // The four fingers set the hand's depth; a thumb in front of the keys
    // (it lies a few cm nearer the player) takes them up to kFingerInset
    // further onto the keys, so that it lands on their fronts. The thumb,
    // which may stretch sideways at its base's depth, re-solves its own chain above.
    const double thumb_y = keypoint(rig_, pose_, base + 4).y();
    const double near = hi - std::clamp(thumb_y - hi, 0.0, kFingerInset);
    double ymin = 1e300, ymax = -1e300;
    for (int f = 1; f < 5; ++f) {
      const double y = keypoint(rig_, pose_, base + 4 + 4 * f).y();
      ymin = std::min(ymin, y), ymax = std::max(ymax, y);
    }
    double dy = 0;
    if (ymax - ymin > near - lo) dy = 0.5 * (lo + near) - 0.5 * (ymin + ymax);
    else if (ymin < lo) dy = lo - ymin;
    else if (ymax > near) dy = near - ymax;
    if (std::fabs(dy) < 2e-4) break;  // 0.2 mm: what the margin absorbs
    if (dy * stuck > 0) break;        // the wrist is already as deep as the arm reaches
    const int ub = sv_.upper_[s], fb = sv_.fore_[s], hb = sv_.hand_[s];
    const Quat hand_rot = pose_.rot[hb];
    const Vec3 S = pose_.head[ub];
    Vec3 W = pose_.head[hb] + Vec3(0, dy, 0);
    // Beyond the arm's reach the depth wins: the wrist keeps its new depth
    // and comes toward the shoulder in the image.
    const double R = kMaxReach * (rig_.bones[ub].length + rig_.bones[fb].length);
    const double ys = std::clamp(W.y() - S.y(), -0.999 * R, 0.999 * R);
    stuck = ys != W.y() - S.y() ? (dy > 0 ? 1 : -1) : 0;
    W.y() = S.y() + ys;
    const double rho = std::sqrt(R * R - ys * ys);
    Vec3 xz(W.x() - S.x(), 0, W.z() - S.z());
    if (xz.norm() > rho) xz *= rho / xz.norm();
    W.x() = S.x() + xz.x(), W.z() = S.z() + xz.z();
    const Vec3 E = two_bone_elbow(S, W, rig_.bones[ub].length, rig_.bones[fb].length, T_[ke]);
    place_arm(s, arm_rotation(s, E, W), W);
    set_global(hb, hand_rot);
    fk_subtree(hb);
  }
}

// Last resort (the wrist cannot reach the keys' depth, or the tips spread wider
// than the keys): the hand pitches about the wrist, the smallest turn that
// brings every fingertip over the keys (within the wrist's limits).
void FrameSolve::pitch_hand_onto_keys(int s, double lo, double hi) {
  const int base = s == 0 ? 8 : 29;
  const int hb = sv_.hand_[s];
  const Vec3 W = pose_.head[hb];
  // The four fingers (the thumb turns at its own base in bend_knuckles_onto_keys).
  Vec3 tips[4], c = Vec3::Zero();
  for (int f = 1; f < 5; ++f) tips[f - 1] = keypoint(rig_, pose_, base + 4 + 4 * f) - W, c += tips[f - 1] / 4;
  auto outside = [&](const Quat& R) {
    double o = 0;
    for (const Vec3& t : tips) {
      const double y = W.y() + (R * t).y();
      o = std::max({o, lo - y, y - hi});
    }
    return o;
  };
  if (outside(Quat::Identity()) <= 2e-4) return;  // what the margin absorbs, as above
  Vec3 axis = c.cross(Vec3::UnitY());
  if (axis.norm() < 1e-9) axis = Vec3::UnitX();
  axis.normalize();
  // Turns of k·2.5°, k = ±1 … ±36, smallest first (by a rotation recurrence).
  const Eigen::Matrix3d step = Eigen::AngleAxisd(M_PI / 72, axis).toRotationMatrix();
  double best_o = outside(Quat::Identity());
  int best_k = 0;
  Eigen::Matrix3d Rp = Eigen::Matrix3d::Identity(), Rn = Eigen::Matrix3d::Identity();
  for (int k = 1; k <= 36 && best_o > 0; ++k) {
    Rp = step * Rp;
    Rn = step.transpose() * Rn;
    for (int sg = 1; sg >= -1; sg -= 2) {
      const Eigen::Matrix3d& R = sg > 0 ? Rp : Rn;
      double o = 0;
      for (const Vec3& t : tips) {
        const double y = W.y() + R.row(1).dot(t);
        o = std::max({o, lo - y, y - hi});
      }
      if (o < best_o - 1e-12) best_o = o, best_k = sg * k;
    }
  }
  const Quat best(Eigen::AngleAxisd(best_k * M_PI / 72, axis));
  set_global(hb, best * pose_.rot[hb]);
  fk_subtree(hb);
}

// Then a finger still off the keys bends at its knuckle (within its range; the
// thumb, which has no hinge, turns up to 45° at its base). A thumb stretched
// sideways to its key would leave the key by turning onto the keys' depth, so
// its turn weighs what its tip gains in depth against what it loses in the
// image, 1 : kThumbImageWeight (2: a turn of about 27°, 4.5 cm deeper for 1 cm
// of reach, where a bent thumb that keeps its reach turns all the way).
// Last, a fingertip inside the key under it, deeper than the press its 2D
// shows (a black key's top is 12 mm above the white keys', which the 2D's
// key-top level does not see), takes the smallest knuckle turn, up to 30°,
// that lifts it onto that key without leaving the keys' depth.
void FrameSolve::bend_knuckles_onto_keys(int s, double lo, double hi) {
  constexpr double kThumbImageWeight = 2;
  constexpr double kTol = 2e-4;  // 0.2 mm: what the margin absorbs
  const rig::Keyboard& kb = *rig_.keyboard;
  const int base = s == 0 ? 8 : 29;
  // Finger f's knuckle turned (turns of i·1.875°, smallest first, up to
  // max_steps) to the least cost of its tip's offset from the knuckle; the
  // search stops at the first turn that costs nothing unless to_the_end.
  auto bend = [&](int f, auto cost, bool to_the_end, int max_steps) {
    const int b = sv_.finger_[s][f][0];
    const rig::Bone& bone = rig_.bones[b];
    const Vec3 t = keypoint(rig_, pose_, base + 4 + 4 * f) - pose_.head[b];
    const bool hinge = f > 0 && bone.hinge;
    Vec3 h = hinge ? Vec3(pose_.rot[b] * sv_.hinge_local_[b]) : t.cross(Vec3::UnitY());
    if (h.norm() < 1e-9) return;
    h.normalize();
    const Vec3 pd = dir_of(bone.parent), d = dir_of(b);
    const double flex = std::atan2(pd.cross(d).dot(h), pd.dot(d));
    double best_o = cost(t), best_a = 0;
    const Eigen::Matrix3d step = Eigen::AngleAxisd(M_PI / 96, h).toRotationMatrix();
    Vec3 tp = t, tn = t;
    const int steps = std::min(max_steps, hinge ? 48 : 24);  // the thumb turns at most 45°
    for (int i = 1; i <= steps && (to_the_end || best_o > 0); ++i) {
      tp = step * tp;
      tn = step.transpose() * tn;
      for (int sg = 1; sg >= -1; sg -= 2) {
        const double a = sg * i * (M_PI / 96);
        if (hinge ? (flex + a < bone.flex_min || flex + a > bone.flex_max) : std::fabs(a) > M_PI / 4) continue;
        const double o = cost(sg > 0 ? tp : tn);
        if (o < best_o - 1e-12) best_o = o, best_a = a;
      }
    }
    if (best_a != 0) {
      set_global(b, Quat(Eigen::AngleAxisd(best_a, h)) * pose_.rot[b]);
      fk_subtree(b);
    }
  };
  for (int f = 0; f < 5; ++f) {
    const int b = sv_.finger_[s][f][0], tip = base + 4 + 4 * f;
    auto off_keys = [&](const Vec3& v) {
      const double y = pose_.head[b].y() + v.y();
      return std::max({0.0, lo - y, y - hi});
    };
    const Vec3 t = keypoint(rig_, pose_, tip) - pose_.head[b];
    if (off_keys(t) > kTol) {
      const bool weigh_image = f == 0 && has_[tip];
      const Vec3 H = pose_.head[b];
      auto cost = [&](const Vec3& v) { return off_keys(v) + (weigh_image ? kThumbImageWeight * dist2d(H + v, T_[tip]) : 0.0); };
      bend(f, cost, weigh_image, 48);
    }
    // The press the 2D shows: how far its tip is below the white keys' top, up to the key's travel.
    const double press = has_[tip] ? std::clamp(kb.origin.z() - T_[tip].z(), 0.0, kb.key_travel) : 0.0;
    auto inside = [&](const Vec3& v) {
      const Vec3 p = pose_.head[b] + v;
      return std::max(0.0, kb.surface_height(p.x(), p.y()) - press - p.z());
    };
    const Vec3 t2 = keypoint(rig_, pose_, tip) - pose_.head[b];
    if (inside(t2) > kTol) {
      const double was_off = off_keys(t2);
      bend(f, [&](const Vec3& v) { return std::max(0.0, inside(v) - kTol) + 10 * std::max(0.0, off_keys(v) - was_off); }, false, 16);
    }
  }
}

}  // namespace a2b::ik
