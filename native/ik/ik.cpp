// Paper §5: 2D keypoints → rig pose (see ik.h for the conventions).
#include "ik/ik.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <string>

#include "common/error.h"
#include "motion/motion.h"

namespace a2b::ik {
namespace {

constexpr double kEps = 1e-9;
// Piano: how far inside the keys' front and back edges the fingertips are kept (m).
constexpr double kKeyMargin = 0.005;

// The smallest rotation taking direction `from` to `to`; identity when either is ~0.
Quat swing(const Vec3& from, const Vec3& to) {
  const double nf = from.squaredNorm(), nt = to.squaredNorm();
  if (nf < kEps * kEps || nt < kEps * kEps) return Quat::Identity();
  // q = (|a||b| + a·b, a × b), normalised: the half-angle rotation, no trigonometry.
  const double w = std::sqrt(nf * nt) + from.dot(to);
  if (w < 1e-9 * std::sqrt(nf * nt)) return Quat::FromTwoVectors(from, to).normalized();  // opposite: any axis
  const Vec3 c = from.cross(to);
  return Quat(w, c.x(), c.y(), c.z()).normalized();
}

double angle_of(const Quat& q) { return 2 * std::acos(std::min(1.0, std::fabs(q.w()))); }

// q^t, 0 ≤ t ≤ 1, along the shortest arc.
Quat fraction(const Quat& q, double t) { return Quat::Identity().slerp(t, q).normalized(); }

// Limits a pose rotation: its twist about the bone's Y axis to max_twist and
// the remaining swing to max_swing.
Quat clamp_rotation(const Quat& q_in, double max_swing, double max_twist) {
  Quat q = q_in.w() < 0 ? Quat(-q_in.w(), -q_in.x(), -q_in.y(), -q_in.z()) : q_in;
  const double tn = std::sqrt(q.w() * q.w() + q.y() * q.y());
  Quat twist = tn > 1e-12 ? Quat(q.w() / tn, 0, q.y() / tn, 0) : Quat::Identity();
  Quat sw = (q * twist.conjugate()).normalized();
  const double ta = angle_of(twist), sa = angle_of(sw);
  if (ta > max_twist) twist = fraction(twist, max_twist / ta);
  if (sa > max_swing) sw = fraction(sw, max_swing / sa);
  return (sw * twist).normalized();
}

// The rotation taking the frame of (v0, d0) onto that of (v1, d1): v exactly, d
// as close as it can. Falls back to a swing of v when a pair is degenerate.
Quat frame_rotation(const Vec3& v0, const Vec3& d0, const Vec3& v1, const Vec3& d1) {
  auto frame = [](const Vec3& v, const Vec3& d, Eigen::Matrix3d& f) {
    const double n = v.norm();
    if (n < kEps) return false;
    const Vec3 e1 = v / n;
    Vec3 e2 = d - e1 * d.dot(e1);
    if (e2.norm() < 1e-6 * std::max(1.0, d.norm())) return false;
    e2.normalize();
    f.col(0) = e1;
    f.col(1) = e2;
    f.col(2) = e1.cross(e2);
    return true;
  };
  Eigen::Matrix3d f0, f1;
  if (!frame(v0, d0, f0) || !frame(v1, d1, f1)) return swing(v0, v1);
  return Quat(Eigen::Matrix3d(f1 * f0.transpose())).normalized();
}

// The distance of two points in the image plane (x, z).
inline double dist2d(const Vec3& a, const Vec3& b) {
  const double x = a.x() - b.x(), z = a.z() - b.z();
  return std::sqrt(x * x + z * z);
}

// Depth offset of a segment of length L whose 2D (x, z) offset is d: √(L² − |d|²) ≥ 0.
double depth_offset(double L, double d) { return std::sqrt(std::max(0.0, L * L - d * d)); }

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

Camera rest_camera(const rig::Rig& rig, double scale, double u0, double v0) {
  const Vec3 r = rig.rest_point(rig.keypoints[2].at), l = rig.rest_point(rig.keypoints[5].at);
  Camera c;
  c.scale = scale;
  c.u0 = u0;
  c.v0 = v0;
  c.x0 = 0.5 * (r.x() + l.x());
  c.z0 = 0.5 * (r.z() + l.z());
  return c;
}

Camera align_camera(const rig::Rig& rig, const float* k, int64_t frames) {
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
  c.scale = width / n / rig_width;
  c.u0 = mu / n;
  c.v0 = mv / n;
  return c;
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

Vec3 prop_point(const rig::Rig& rig, const Pose& pose, int prop, const Vec3& local) {
  const PropPose& pp = pose.props[prop];
  return pp.location + pp.rotation * local;
}

void place_props(const rig::Rig& rig, Pose& pose) {
  pose.props.assign(rig.props.size(), PropPose{});
  for (size_t i = 0; i < rig.props.size(); ++i) {
    const rig::Prop& p = rig.props[i];
    if (!p.animated) continue;
    const Vec3 origin = point(rig, pose, p.attach);
    const Vec3 target = p.aim_prop >= 0 ? prop_point(rig, pose, p.aim_prop, rig.props[p.aim_prop].points.at(p.aim_prop_point))
                                        : point(rig, pose, p.aim_bone);
    const Vec3 up_hint = pose.rot[p.up_bone] * p.up_local;
    Vec3 dir = target - origin;
    PropPose& out = pose.props[i];
    out.location = origin;
    if (dir.norm() < 1e-6) {  // degenerate: keep the bone-carried orientation
      out.rotation = frame_rotation(p.axis, p.up, pose.rot[p.up_bone] * (rig.bones[p.up_bone].rest.conjugate() * Vec3::UnitY()), up_hint);
      continue;
    }
    out.rotation = frame_rotation(p.axis, p.up, dir, up_hint);
  }
}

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

Pose Solver::solve(const float* kp) const {
  const rig::Rig& rig = rig_;
  Pose pose;
  pose.local.assign(rig.bones.size(), Quat::Identity());
  pose.rot = rest_.rot;  // the rest pose's FK, computed once
  pose.head = rest_.head;

  // Targets in the rig's frame (y unknown, set to 0) and their presence.
  Vec3 T[50];
  bool has[50];
  for (int k = 0; k < 50; ++k) {
    has[k] = !motion::missing(kp[2 * k], kp[2 * k + 1]);
    T[k] = has[k] ? camera_.unproject(kp[2 * k], kp[2 * k + 1], 0.0) : Vec3::Zero();
  }
  const bool piano = rig.instrument == "piano" && rig.keyboard.has_value();
  // Piano: a hand beyond the keyboard's ends is brought back over the keys
  // (the whole hand moves; its 2D shape is kept).
  if (piano && options_.keyboard_clamp) {
    const double margin = 0.10;
    const double lo = rig.keyboard->x_min() + margin, hi = rig.keyboard->x_max() - margin;
    for (int s = 0; s < 2; ++s) {
      const int w = s == 0 ? 4 : 7, base = s == 0 ? 8 : 29;
      if (!has[w]) continue;
      const double dx = std::clamp(T[w].x(), lo, hi) - T[w].x();
      if (dx == 0) continue;
      T[w].x() += dx;
      for (int k = base; k < base + 21; ++k) T[k].x() += dx;
    }
  }

  // Sets bone b's armature orientation to q (through its local rotation,
  // clamped to the bone's limits) and updates its FK from its parent.
  auto set_global = [&](int b, const Quat& q) {
    const rig::Bone& bone = rig.bones[b];
    const Quat parent = bone.parent >= 0 ? pose.rot[bone.parent] : Quat::Identity();
    // local = local_rest⁻¹ · parent⁻¹ · q: unit quaternions, renormalised once.
    const Quat local = (bone.local_rest.conjugate() * (parent.conjugate() * q)).normalized();
    // Within the limits (no trigonometry): the twist about Y is (w, 0, y, 0)/t with
    // t = √(w² + y²), and the remaining swing's w is t.
    const double t = std::sqrt(local.w() * local.w() + local.y() * local.y());
    const bool within = t >= limit_cos_[2 * b] && std::fabs(local.y()) <= limit_cos_[2 * b + 1] * t;
    pose.local[b] = within ? local : clamp_rotation(local, bone.max_swing, bone.max_twist);
    return within;  // true: the bone's orientation is q itself
  };
  auto fk_bone = [&](int b) {
    const rig::Bone& bone = rig.bones[b];
    if (bone.parent < 0) {
      pose.rot[b] = (bone.local_rest * pose.local[b]).normalized();
      pose.head[b] = bone.local_head;
    } else {
      // Products of unit quaternions: no renormalising (forward_kinematics() does, once, at the end).
      pose.rot[b] = pose.rot[bone.parent] * (bone.local_rest * pose.local[b]);
      pose.head[b] = pose.head[bone.parent] + pose.rot[bone.parent] * bone.local_head;
    }
  };
  auto unposed_rot = [&](int b) {
    const rig::Bone& bone = rig.bones[b];
    return bone.parent >= 0 ? Quat((pose.rot[bone.parent] * bone.local_rest).normalized()) : bone.local_rest;
  };
  auto dir_of = [&](int b) { return Vec3(pose.rot[b] * Vec3::UnitY()); };
  auto all_fk = [&]() { forward_kinematics(rig, pose); };
  // A point at the 2D target's (x, z), at distance L from `from`, depth chosen
  // closest to `prior_y`; the 2D offset is shortened to L when it is longer.
  auto reach = [&](const Vec3& from, Vec3 target, double L, double prior_y) {
    Vec3 d(target.x() - from.x(), 0, target.z() - from.z());
    const double n = d.norm();
    if (n > L) d *= L / n;
    const double off = depth_offset(L, std::min(n, L));
    const double y = std::fabs(from.y() + off - prior_y) <= std::fabs(from.y() - off - prior_y) ? off : -off;
    return Vec3(from.x() + d.x(), from.y() + y, from.z() + d.z());
  };

  // 1. Torso: spine.001–003 from the fixed hips, the shoulder midpoint and line.
  if (has[2] && has[5]) {
    const Vec3 c = pose.head[spine_[0]];
    const Vec3 sr0 = keypoint(rig, pose, 2), sl0 = keypoint(rig, pose, 5);
    const Vec3 m0 = 0.5 * (sr0 + sl0), v0 = m0 - c, d0 = sl0 - sr0;
    const Vec3 mt = reach(c, 0.5 * (T[2] + T[5]), v0.norm(), m0.y());
    Vec3 dt(T[5].x() - T[2].x(), 0, T[5].z() - T[2].z());
    // Yaw sign (unobservable in an orthographic view): the shoulder of the arm
    // that reaches further in the image comes forward.
    double yaw = depth_offset(d0.norm(), dt.norm());
    if (has[4] && has[7]) {
      const double reach_r = std::hypot(T[4].x() - T[2].x(), T[4].z() - T[2].z());
      const double reach_l = std::hypot(T[7].x() - T[5].x(), T[7].z() - T[5].z());
      if (reach_l > reach_r) yaw = -yaw;
    }
    dt.y() = yaw;
    Quat R = frame_rotation(v0, d0, mt - c, dt);
    const double limit = 0;
    (void)limit;
    const Quat r = fraction(R, 1.0 / 3.0);
    for (int i = 0; i < 3; ++i) {
      set_global(spine_[i], r * unposed_rot(spine_[i]));
      fk_bone(spine_[i]);
    }
    for (int s = 0; s < 2; ++s) fk_bone(shoulder_[s]), fk_bone(upper_[s]);
    // The chain bends as an arc: one swing of the whole chain about the hips
    // puts the shoulder midpoint on its target.
    const Vec3 m1 = 0.5 * (keypoint(rig, pose, 2) + keypoint(rig, pose, 5));
    const Vec3 mt1 = reach(c, 0.5 * (T[2] + T[5]), (m1 - c).norm(), m1.y());
    set_global(spine_[0], swing(m1 - c, mt1 - c) * pose.rot[spine_[0]]);
    for (int i = 0; i < 3; ++i) fk_bone(spine_[i]);
    for (int s = 0; s < 2; ++s) fk_bone(shoulder_[s]), fk_bone(upper_[s]);
  }
  // 2. Shoulders (clavicles): their tails onto the shoulder keypoints.
  for (int s = 0; s < 2; ++s) {
    const int k = s == 0 ? 2 : 5;
    if (!has[k]) continue;
    const int b = shoulder_[s];
    const Vec3 h = pose.head[b], cur = keypoint(rig, pose, k);
    const Vec3 tgt = reach(h, T[k], (cur - h).norm(), cur.y());
    set_global(b, swing(cur - h, tgt - h) * pose.rot[b]);
  }
  for (int s = 0; s < 2; ++s) fk_bone(shoulder_[s]), fk_bone(upper_[s]);
  for (int i = 0; i < 3; ++i) fk_bone(neck_[i]);
  // 3. Head: spine.004–006 so that the nose lands on its keypoint.
  if (has[0]) {
    const Vec3 c = pose.head[neck_[0]];
    const Vec3 n0 = keypoint(rig, pose, 0);
    const Vec3 nt = reach(c, T[0], (n0 - c).norm(), n0.y());
    const Quat r = fraction(swing(n0 - c, nt - c), 1.0 / 3.0);
    for (int i = 0; i < 3; ++i) {
      set_global(neck_[i], r * unposed_rot(neck_[i]));
      fk_bone(neck_[i]);
    }
    const Vec3 n1 = keypoint(rig, pose, 0);
    const Vec3 nt1 = reach(c, T[0], (n1 - c).norm(), n1.y());
    set_global(neck_[0], swing(n1 - c, nt1 - c) * pose.rot[neck_[0]]);
    for (int i = 0; i < 3; ++i) fk_bone(neck_[i]);
  }
  // 4. Arms. The upper arm is twisted about itself so that the elbow's hinge
  // lies across the bend: the forearm then bends only forward (no flipped elbow).
  auto arm_rotation = [&](int s, const Vec3& E, const Vec3& W) {
    const int ub = upper_[s], fb = fore_[s];
    const Vec3 S = pose.head[ub];
    const Quat Uu = unposed_rot(ub);
    const Vec3 u = E - S, f = W - E;
    Quat qu = swing(Uu * Vec3::UnitY(), u) * Uu;
    const Vec3 bend = u.cross(f);
    if (bend.norm() > 1e-6 * rig.bones[ub].length * rig.bones[fb].length) {
      const Vec3 h = qu * elbow_hinge_[s];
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
  };
  auto place_arm = [&](int s, const Quat& qu, const Vec3& W) {
    const int ub = upper_[s], fb = fore_[s], hb = hand_[s];
    pose.local[ub] = Quat::Identity();
    pose.local[fb] = Quat::Identity();
    fk_bone(ub);
    set_global(ub, qu);
    fk_bone(ub);
    fk_bone(fb);
    set_global(fb, swing(dir_of(fb), W - pose.head[fb]) * pose.rot[fb]);
    fk_bone(fb);
    fk_bone(hb);
  };
  bool arm_done[2] = {false, false};
  for (int s = 0; s < 2; ++s) {
    const int ke = s == 0 ? 3 : 6, kw = s == 0 ? 4 : 7;
    if (!has[ke] || !has[kw]) continue;
    const int ub = upper_[s], fb = fore_[s], hb = hand_[s];
    fk_bone(ub), fk_bone(fb), fk_bone(hb);  // unposed under the solved torso
    const Vec3 S = pose.head[ub];
    const Vec3 E0 = pose.head[fb], W0 = pose.head[hb];
    const double l1 = (E0 - S).norm(), l2 = (W0 - E0).norm();
    const double wrist_prior = piano && options_.keyboard_depth ? rig.bones[hb].head.y() : W0.y();
    const Quat Uu = pose.rot[ub];  // unposed (local still identity)
    double best = 1e300;
    Quat best_u = Uu;
    Vec3 bestW = W0;
    for (int se = 0; se < 2; ++se)
      for (int sw = 0; sw < 2; ++sw) {
        Vec3 E = reach(S, T[ke], l1, se ? -1e9 : 1e9);
        Vec3 W = reach(E, T[kw], l2, sw ? -1e9 : 1e9);
        const Vec3 u = E - S, f = W - E;
        const Quat qu = arm_rotation(s, E, W);
        const double cos_flex = u.normalized().dot(f.normalized());
        double cost = std::fabs(E.y() - E0.y()) / l1 + (piano ? 3.0 : 1.0) * std::fabs(W.y() - wrist_prior) / l2 +
                      0.3 * angle_of(Uu.conjugate() * qu) / M_PI;
        if (cos_flex < -0.8660254037844386) cost += 2;  // bent beyond 150°
        if (cost < best) best = cost, best_u = qu, bestW = W;
      }
    place_arm(s, best_u, bestW);
    arm_done[s] = true;
  }
  // Recomputes bone b and everything under it.
  auto fk_subtree = [&](int b) {
    for (int c : subtree_[b]) fk_bone(c);
  };
  // 6. Fingers, each bone toward its next joint. The four fingers bend on
  // hinges: flexion within the rig's range (never backwards past it), a little
  // spread out of the hinge's plane. Each bone has up to two depths that
  // reproject exactly; the chain takes, depth-first, the choices nearest the
  // rest pose that let the rest of the finger reproject too, else the nearest
  // reprojection the limits allow. The thumb takes the smaller rotation.
  double tip_lo = -1e300, tip_hi = 1e300;  // the fingertips' depth band while it is enforced
  // The candidate directions of finger bone (s, f, j) from its unposed frame
  // (its local rotation is reset): up to two, best first; 0 when its joint is missing.
  // The candidate directions of finger bone b (keypoint kt at its tail) from
  // its head H and unposed orientation U, its parent pointing along pd: up to
  // two, best first.
  auto candidates_at = [&](int f, int b, int kt, const Vec3& H, const Quat& U, const Vec3& pd, Vec3 cand[2]) -> int {
    const rig::Bone& bone = rig.bones[b];
    const double L = bone.length;
    const Vec3 u = U * Vec3::UnitY();
    if (f == 0 || !bone.hinge) {  // the thumb: the smaller rotation
      const Vec3 t1 = reach(H, T[kt], L, 1e9), t2 = reach(H, T[kt], L, -1e9);
      const Vec3 d1 = (t1 - H) / L, d2 = (t2 - H) / L;
      cand[0] = u.dot(d1) >= u.dot(d2) ? d1 : d2;
      return 1;
    }
    const Vec3 h = U * hinge_local_[b];  // unit: U and the rest hinge are
    Vec3 pp = pd - h * pd.dot(h);
    if (pp.norm() < 1e-9) pp = u - h * u.dot(h);
    HingeFrame F;
    F.h = h;
    F.p = pp.normalized();
    F.q = h.cross(F.p);
    return solve_hinge(F, (T[kt].x() - H.x()) / L, (T[kt].z() - H.z()) / L, hinge_limits_[b], u, cand);
  };
  // The same for finger bone (s, f, j) as posed now (its local rotation is
  // reset); 0 when its joint is missing.
  auto finger_candidates = [&](int s, int f, int j, Vec3 cand[2]) -> int {
    const int b = finger_[s][f][j];
    const int kt = (s == 0 ? 8 : 29) + 1 + 4 * f + j + 1;
    pose.local[b] = Quat::Identity();
    fk_bone(b);
    if (!has[kt]) return 0;
    return candidates_at(f, b, kt, pose.head[b], pose.rot[b], dir_of(rig.bones[b].parent), cand);
  };
  // How far direction d of bone (s, f, j) lands from its target (m, in the
  // image), plus the piano's penalty for a fingertip off the keys.
  auto finger_residual = [&](int s, int f, int j, const Vec3& d) {
    const int b = finger_[s][f][j];
    const int kt = (s == 0 ? 8 : 29) + 1 + 4 * f + j + 1;
    const Vec3 tip = pose.head[b] + d * rig.bones[b].length;
    double r = dist2d(tip, T[kt]);
    if (j == 2) r += 10 * std::max({0.0, tip_lo - tip.y(), tip.y() - tip_hi});
    return r;
  };
  // Bone (s, f, j), just reset to its unposed frame, turned to direction d; its
  // head is already right, and within the limits its orientation is the target.
  auto set_finger = [&](int s, int f, int j, const Vec3& d) {
    const int b = finger_[s][f][j];
    const Quat R = (swing(dir_of(b), d) * pose.rot[b]).normalized();
    if (set_global(b, R))
      pose.rot[b] = R;
    else
      fk_bone(b);
  };
  // One finger, bone by bone; where two depths reproject exactly, the one
  // whose next bone reprojects better (ties: nearest the rest pose).
  auto solve_chain = [&](int s, int f) {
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
          const int b = finger_[s][f][j], nb = finger_[s][f][j + 1];
          const int kn = (s == 0 ? 8 : 29) + 1 + 4 * f + j + 2;
          r[i] = 0;
          if (!has[kn]) continue;
          const Quat R = swing(dir_of(b), cand[i]) * pose.rot[b];
          const Vec3 Hn = pose.head[b] + R * rig.bones[nb].local_head;
          Vec3 next[2];
          const int m = candidates_at(f, nb, kn, Hn, R * rig.bones[nb].local_rest, cand[i], next);
          const double L = rig.bones[nb].length;
          auto res = [&](const Vec3& d) {
            const Vec3 tip = Hn + d * L;
            double e = dist2d(tip, T[kn]);
            if (j + 1 == 2) e += 10 * std::max({0.0, tip_lo - tip.y(), tip.y() - tip_hi});
            return e;
          };
          r[i] = res(next[0]);
          if (m == 2) r[i] = std::min(r[i], res(next[1]));
        }
        pick = r[1] < r[0] - 1e-4 ? 1 : 0;  // 0.1 mm
      }
      set_finger(s, f, j, cand[pick]);
    }
  };
  auto solve_fingers = [&](int s) {
    for (int f = 0; f < 5; ++f) solve_chain(s, f);
  };

  // 5. Hands: the palm from the index and pinky roots; the palm rule picks the
  // mirror solution (palm down or up) whose palm faces the rig's hint.
  for (int s = 0; s < 2; ++s) {
    const int base = s == 0 ? 8 : 29;
    if (!has[base] || !has[base + 5] || !has[base + 17]) continue;
    const int hb = hand_[s];
    fk_subtree(fore_[s]);
    const Vec3 W = pose.head[hb];
    const Vec3 a0 = pose.head[finger_[s][1][0]] - W, b0 = pose.head[finger_[s][4][0]] - W;
    const Vec3 a2 = T[base + 5] - T[base], b2 = T[base + 17] - T[base];
    const double ya = depth_offset(a0.norm(), a2.norm()), yb = depth_offset(b0.norm(), b2.norm());
    auto scaled = [](Vec3 v, double L) {
      const double n = v.norm();
      return n > L ? Vec3(v * (L / n)) : v;
    };
    const Vec3 ax = scaled(a2, a0.norm()), bx = scaled(b2, b0.norm());
    const Vec3 palm_hint = rig.hands[s].palm_hint;
    const Quat unposed = pose.rot[hb];
    const double hand_len = rig.bones[hb].length;
    // Each depth choice of the two roots is tried with its fingers solved: the
    // fingers' limits make the wrong mirror image reproject badly, so the 2D
    // residual of the hand's keypoints decides, then the palm rule.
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
        const Vec3 palm = R * (unposed * rig.hands[s].palm_normal_local);
        cand[nc++] = {dot_err * 4 - 0.5 * palm.dot(palm_hint) + 0.1 * angle_of(R) / M_PI, R};
      }
    for (int i = 1; i < nc; ++i)  // insertion sort of ≤ 4
      for (int k = i; k > 0 && cand[k].cost < cand[k - 1].cost; --k) std::swap(cand[k], cand[k - 1]);
    // The two most plausible are tried with their fingers (a mirror pair has equal costs).
    double best = 1e300;
    Quat bestR = cand[0].R;
    for (int i = 0; i < std::min(nc, 2); ++i) {
      pose.local[hb] = Quat::Identity();
      set_global(hb, cand[i].R * unposed);
      fk_bone(hb);  // the knuckles' frames follow in finger_candidates
      // The knuckles' reach within their limits (first bones only) tells the mirror images apart.
      double r = 0;
      for (int f = 0; f < 5; ++f) {
        Vec3 d[2];
        if (finger_candidates(s, f, 0, d) > 0) r += finger_residual(s, f, 0, d[0]);
        const int kr = base + 1 + 4 * f;
        if (has[kr]) r += dist2d(pose.head[finger_[s][f][0]], T[kr]);
      }
      const double cost = cand[i].cost + 4 * r / hand_len;
      if (cost < best) best = cost, bestR = cand[i].R;
    }
    pose.local[hb] = Quat::Identity();
    set_global(hb, bestR * unposed);
    fk_subtree(hb);
    solve_fingers(s);
  }
  all_fk();
  // 7. Piano: the fingertips within the keys' depth. Depth is not seen, so the
  // whole hand is moved along Y (the wrist to its new depth by two-bone IK, the
  // elbow as near its 2D point as the arm allows; the hand keeps its orientation).
  if (piano && options_.keyboard_depth) {
    const rig::Keyboard& kb = *rig.keyboard;
    const double lo = kb.y_back() + kKeyMargin, hi = kb.y_front() - kKeyMargin;
    for (int s = 0; s < 2; ++s) {
      const int ke = s == 0 ? 3 : 6, base = s == 0 ? 8 : 29;
      if (!arm_done[s]) continue;
      int stuck = 0;  // the sign of the depth the arm could not reach
      for (int pass = 0; pass < 3; ++pass) {
        if (pass == 1) {  // after a shift: a finger still off the keys takes the depths that keep its tip on them
          tip_lo = lo, tip_hi = hi;
          for (int f = 0; f < 5; ++f) {
            const double y = keypoint(rig, pose, base + 4 + 4 * f).y();
            if (y < lo - 2e-4 || y > hi + 2e-4) solve_chain(s, f);
          }
          tip_lo = -1e300, tip_hi = 1e300;
        }
        double ymin = 1e300, ymax = -1e300;
        for (int f = 0; f < 5; ++f) {
          const double y = keypoint(rig, pose, base + 4 + 4 * f).y();
          ymin = std::min(ymin, y), ymax = std::max(ymax, y);
        }
        double dy = 0;
        if (ymax - ymin > hi - lo) dy = 0.5 * (lo + hi) - 0.5 * (ymin + ymax);
        else if (ymin < lo) dy = lo - ymin;
        else if (ymax > hi) dy = hi - ymax;
        if (std::fabs(dy) < 2e-4) break;  // 0.2 mm: what the margin absorbs
        if (dy * stuck > 0) break;        // the wrist is already as deep as the arm reaches
        const int ub = upper_[s], fb = fore_[s], hb = hand_[s];
        const Quat hand_rot = pose.rot[hb];
        const Vec3 S = pose.head[ub];
        Vec3 W = pose.head[hb] + Vec3(0, dy, 0);
        // Beyond the arm's reach the depth wins: the wrist keeps its new depth
        // and comes toward the shoulder in the image.
        const double R = (rig.bones[ub].length + rig.bones[fb].length) * (1 - 1e-6);
        const double ys = std::clamp(W.y() - S.y(), -0.999 * R, 0.999 * R);
        stuck = ys != W.y() - S.y() ? (dy > 0 ? 1 : -1) : 0;
        W.y() = S.y() + ys;
        const double rho = std::sqrt(R * R - ys * ys);
        Vec3 xz(W.x() - S.x(), 0, W.z() - S.z());
        if (xz.norm() > rho) xz *= rho / xz.norm();
        W.x() = S.x() + xz.x(), W.z() = S.z() + xz.z();
        const Vec3 E = two_bone_elbow(S, W, rig.bones[ub].length, rig.bones[fb].length, T[ke]);
        place_arm(s, arm_rotation(s, E, W), W);
        set_global(hb, hand_rot);
        fk_subtree(hb);
      }
      // Last resort (the wrist cannot reach the keys' depth, or the tips spread
      // wider than the keys): the hand pitches about the wrist, the smallest
      // turn that brings every fingertip over the keys (within the wrist's
      // limits), then the fingers take the depths that keep their tips there.
      for (int pass = 0; pass < 1; ++pass) {
        const int hb = hand_[s];
        const Vec3 W = pose.head[hb];
        Vec3 tips[5], c = Vec3::Zero();
        for (int f = 0; f < 5; ++f) tips[f] = keypoint(rig, pose, base + 4 + 4 * f) - W, c += tips[f] / 5;
        auto outside = [&](const Quat& R) {
          double o = 0;
          for (const Vec3& t : tips) {
            const double y = W.y() + (R * t).y();
            o = std::max({o, lo - y, y - hi});
          }
          return o;
        };
        if (outside(Quat::Identity()) <= 2e-4) break;  // what the margin absorbs, as above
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
        set_global(hb, best * pose.rot[hb]);
        fk_subtree(hb);
      }
      // Then a finger still off the keys bends at its knuckle (within its
      // range; the thumb, which has no hinge, turns up to 45° at its base).
      for (int f = 0; f < 5; ++f) {
        const int b = finger_[s][f][0];
        const rig::Bone& bone = rig.bones[b];
        const Vec3 H = pose.head[b], t = keypoint(rig, pose, base + 4 + 4 * f) - H;
        auto off = [&](const Vec3& v) { return std::max({0.0, lo - (H.y() + v.y()), (H.y() + v.y()) - hi}); };
        if (off(t) <= 2e-4) continue;
        const bool hinge = f > 0 && bone.hinge;
        Vec3 h = hinge ? Vec3(pose.rot[b] * hinge_local_[b]) : t.cross(Vec3::UnitY());
        if (h.norm() < 1e-9) continue;
        h.normalize();
        const Vec3 pd = dir_of(bone.parent), d = dir_of(b);
        const double flex = std::atan2(pd.cross(d).dot(h), pd.dot(d));
        double best_o = off(t), best_a = 0;
        const Eigen::Matrix3d step = Eigen::AngleAxisd(M_PI / 96, h).toRotationMatrix();
        Vec3 tp = t, tn = t;
        for (int i = 1; i <= 48 && best_o > 0; ++i) {  // turns of i·1.875°, smallest first
          tp = step * tp;
          tn = step.transpose() * tn;
          for (int sg = 1; sg >= -1; sg -= 2) {
            const double a = sg * i * (M_PI / 96);
            if (hinge ? (flex + a < bone.flex_min || flex + a > bone.flex_max) : std::fabs(a) > M_PI / 4) continue;
            const double o = off(sg > 0 ? tp : tn);
            if (o < best_o - 1e-12) best_o = o, best_a = a;
          }
        }
        if (best_a != 0) {
          set_global(b, Quat(Eigen::AngleAxisd(best_a, h)) * pose.rot[b]);
          fk_subtree(b);
        }
      }
    }
  }
  place_props(rig, pose);
  for (const Quat& q : pose.local)
    if (!std::isfinite(q.w()) || !std::isfinite(q.x()) || !std::isfinite(q.y()) || !std::isfinite(q.z()))
      throw Error("IK produced a non-finite rotation (rig " + rig.path + ")");
  return pose;
}

}  // namespace a2b::ik
