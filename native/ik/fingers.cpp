// The finger chains, paper §5 "fingers": each bone toward its next joint. The
// four fingers bend on hinges: flexion within the rig's range (never backwards
// past it), a little spread out of the hinge's plane. Each bone has up to two
// depths that reproject exactly; the chain takes, bone by bone, the choice
// nearest the rest pose that lets the next bone reproject too, else the nearest
// reprojection the limits allow. The thumb takes the smaller rotation.
#include "ik/frame_solve.h"

namespace a2b::ik {
namespace {

// The keypoint at the tail of finger bone j (0–2) of finger f (0 = thumb) of hand s.
int tail_keypoint(int s, int f, int j) { return (s == 0 ? 8 : 29) + 1 + 4 * f + j + 1; }

// A hinge bone's direction: flexion `a` from the parent's direction p (unit,
// ⟂ h) about the hinge h, and spread `phi` out of the hinge's plane:
// d = cos φ (p cos a + q sin a) + sin φ h, with q = h × p.
struct HingeFrame {
  Vec3 p, q, h;
  Vec3 dir(double a, double phi) const { return std::cos(phi) * (p * std::cos(a) + q * std::sin(a)) + std::sin(phi) * h; }
};

// The (flexion, spread) candidates for a bone seen at 2D offset (ax, az) (in
// bone lengths, x and z) from its head, within [lo, hi] × [−smax, smax]: the
// exact solutions (depth ±) that are feasible, the smaller turn from the unposed
// direction u0 first; when neither is, one feasible direction whose projection
// is near (ax, az) (see below). Returns the count.
int solve_hinge(const HingeFrame& F, double ax, double az, const HingeLimits& lim, const Vec3& u0, Vec3 d_out[2]) {
  const double n2 = ax * ax + az * az;
  const double tol = 1e-9;
  Vec3 exact[2];
  int ne = 0, n = 0;
  double cost[2];
  if (n2 <= 1.0) {
    const double dy = std::sqrt(1.0 - n2);
    exact[ne++] = Vec3(ax, dy, az);
    if (dy > 1e-12) exact[ne++] = Vec3(ax, -dy, az);
  } else {
    const double r = std::sqrt(n2);
    exact[ne++] = Vec3(ax / r, 0, az / r);
  }
  for (int i = 0; i < ne; ++i) {
    const Vec3& d = exact[i];
    // Flexion within [lo, hi]: (c, s) = the direction in the hinge's plane lies
    // counter-clockwise of lo's direction and clockwise of hi's.
    const double c = d.dot(F.p), sn = d.dot(F.q);
    if (std::fabs(d.dot(F.h)) > lim.sin_smax + tol) continue;
    if (lim.clo * sn - lim.slo * c < -tol || c * lim.shi - sn * lim.chi < -tol) continue;
    d_out[n] = d;
    cost[n] = -d.dot(u0);  // the smaller turn from the unposed direction first
    ++n;
  }
  if (n == 2 && cost[1] < cost[0]) std::swap(d_out[0], d_out[1]);
  if (n > 0) return n;
  // Neither is feasible: each exact solution brought into the feasible set (its
  // spread clamped, its flexion to the nearer end of the range), and the range's
  // ends in the hinge's plane; the one whose image is nearest. No trigonometry.
  const double ce = std::sqrt(std::max(0.0, 1 - lim.sin_smax * lim.sin_smax));
  auto err = [&](const Vec3& d) { return (d.x() - ax) * (d.x() - ax) + (d.z() - az) * (d.z() - az); };
  Vec3 best_d = F.p * lim.clo + F.q * lim.slo;
  double be = err(best_d);
  {
    const Vec3 d = F.p * lim.chi + F.q * lim.shi;
    const double e = err(d);
    if (e < be) be = e, best_d = d;
  }
  for (int i = 0; i < ne; ++i) {
    const Vec3& d = exact[i];
    double c = d.dot(F.p), sn = d.dot(F.q), z = d.dot(F.h);
    const double r = std::hypot(c, sn);
    if (r < 1e-12) continue;
    c /= r, sn /= r;
    if (lim.clo * sn - lim.slo * c < 0 || c * lim.shi - sn * lim.chi < 0) {
      // Outside the arc: the nearer end (by the cosine of the angle to each).
      if (c * lim.clo + sn * lim.slo >= c * lim.chi + sn * lim.shi) c = lim.clo, sn = lim.slo;
      else c = lim.chi, sn = lim.shi;
    }
    double rp = r;
    if (std::fabs(z) > lim.sin_smax) z = std::copysign(lim.sin_smax, z), rp = ce;
    const Vec3 q = (F.p * c + F.q * sn) * rp + F.h * z;
    const double e = err(q);
    if (e < be) be = e, best_d = q;
  }
  d_out[0] = best_d.normalized();
  return 1;
}

}  // namespace

// The candidate directions of finger bone b (keypoint kt at its tail) from its
// head H and unposed orientation U, its parent pointing along pd: up to two,
// best first.
int FrameSolve::candidates_at(int f, int b, int kt, const Vec3& H, const Quat& U, const Vec3& pd, Vec3 cand[2]) const {
  const rig::Bone& bone = rig_.bones[b];
  const double L = bone.length;
  const Vec3 u = U * Vec3::UnitY();
  if (f == 0 || !bone.hinge) {  // the thumb: the smaller rotation
    const Vec3 t1 = reach(H, T_[kt], L, 1e9), t2 = reach(H, T_[kt], L, -1e9);
    const Vec3 d1 = (t1 - H) / L, d2 = (t2 - H) / L;
    cand[0] = u.dot(d1) >= u.dot(d2) ? d1 : d2;
    return 1;
  }
  const Vec3 h = U * sv_.hinge_local_[b];  // unit: U and the rest hinge are
  Vec3 pp = pd - h * pd.dot(h);
  if (pp.norm() < 1e-9) pp = u - h * u.dot(h);
  HingeFrame F;
  F.h = h;
  F.p = pp.normalized();
  F.q = h.cross(F.p);
  return solve_hinge(F, (T_[kt].x() - H.x()) / L, (T_[kt].z() - H.z()) / L, sv_.hinge_limits_[b], u, cand);
}

// The same for finger bone (s, f, j) as posed now (its local rotation is
// reset); 0 when its joint is missing.
int FrameSolve::finger_candidates(int s, int f, int j, Vec3 cand[2]) {
  const int b = sv_.finger_[s][f][j];
  const int kt = f == 0 && thumb_straight_ ? tail_keypoint(s, 0, 2) : tail_keypoint(s, f, j);
  pose_.local[b] = Quat::Identity();
  fk_bone(b);
  if (!has_[kt]) return 0;
  return candidates_at(f, b, kt, pose_.head[b], pose_.rot[b], dir_of(rig_.bones[b].parent), cand);
}

// How far direction d of bone (s, f, j) lands from its target (m, in the
// image), plus the piano's penalty for a fingertip off the keys.
double FrameSolve::finger_residual(int s, int f, int j, const Vec3& d) const {
  const int b = sv_.finger_[s][f][j];
  const int kt = tail_keypoint(s, f, j);
  const Vec3 tip = pose_.head[b] + d * rig_.bones[b].length;
  double r = dist2d(tip, T_[kt]);
  if (j == 2) r += 10 * std::max({0.0, tip_lo_ - tip.y(), tip.y() - tip_hi_});
  return r;
}

// Bone (s, f, j), just reset to its unposed frame, turned to direction d; its
// head is already right, and within the limits its orientation is the target.
void FrameSolve::set_finger(int s, int f, int j, const Vec3& d) {
  const int b = sv_.finger_[s][f][j];
  const Quat R = (swing(dir_of(b), d) * pose_.rot[b]).normalized();
  if (set_global(b, R))
    pose_.rot[b] = R;
  else
    fk_bone(b);
}

// One finger, bone by bone; where two depths reproject exactly, the one
// whose next bone reprojects better (ties: nearest the rest pose).
void FrameSolve::solve_chain(int s, int f) {
  thumb_straight_ = f == 0 && piano_ && thumb_beyond_reach(s);
  for (int j = 0; j < 3; ++j) {
    Vec3 cand[2];
    const int n = finger_candidates(s, f, j, cand);
    if (n == 0) continue;
    int pick = 0;
    if (n == 2) {
      double r[2];
      for (int i = 0; i < 2; ++i) {
        if (j == 2) {
          r[i] = finger_residual(s, f, j, cand[i]);
          continue;
        }
        // The next bone as it would hang from this choice (the limits do not
        // bind on an exact, feasible choice).
        const int b = sv_.finger_[s][f][j], nb = sv_.finger_[s][f][j + 1];
        const int kn = tail_keypoint(s, f, j + 1);
        r[i] = 0;
        if (!has_[kn]) continue;
        const Quat R = swing(dir_of(b), cand[i]) * pose_.rot[b];
        const Vec3 Hn = pose_.head[b] + R * rig_.bones[nb].local_head;
        Vec3 next[2];
        const int m = candidates_at(f, nb, kn, Hn, R * rig_.bones[nb].local_rest, cand[i], next);
        const double L = rig_.bones[nb].length;
        auto res = [&](const Vec3& d) {
          const Vec3 tip = Hn + d * L;
          double e = dist2d(tip, T_[kn]);
          if (j + 1 == 2) e += 10 * std::max({0.0, tip_lo_ - tip.y(), tip.y() - tip_hi_});
          return e;
        };
        r[i] = res(next[0]);
        if (m == 2) r[i] = std::min(r[i], res(next[1]));
      }
      if (prev_) {  // continuity: 2 cm of 2D error per unit of (1 − cos) from the previous frame's direction
        const Vec3 was = prev_->rot[sv_.finger_[s][f][j]] * Vec3::UnitY();
        for (int i = 0; i < 2; ++i) r[i] += 0.02 * (1 - cand[i].dot(was));
      }
      pick = r[1] < r[0] - 1e-4 ? 1 : 0;  // 0.1 mm
    }
    set_finger(s, f, j, cand[pick]);
  }
}

void FrameSolve::solve_fingers(int s) {
  for (int f = 0; f < 5; ++f) solve_chain(s, f);
}

}  // namespace a2b::ik
