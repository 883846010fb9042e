// Paper §5: 2D keypoints → rig pose (see ik.h for the conventions).
#include "ik/ik.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "common/error.h"
#include "motion/motion.h"

namespace a2b::ik {
namespace {

constexpr double kEps = 1e-9;

// The smallest rotation taking direction `from` to `to`; identity when either is ~0.
Quat swing(const Vec3& from, const Vec3& to) {
  if (from.squaredNorm() < kEps * kEps || to.squaredNorm() < kEps * kEps) return Quat::Identity();
  return Quat::FromTwoVectors(from, to).normalized();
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

// Depth offset of a segment of length L whose 2D (x, z) offset is d: √(L² − |d|²) ≥ 0.
double depth_offset(double L, double d) { return std::sqrt(std::max(0.0, L * L - d * d)); }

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
    axis_rest = (b.tail - b.head).cross(palm).normalized();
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
}

Pose Solver::solve(const float* kp) const {
  const rig::Rig& rig = rig_;
  Pose pose;
  pose.local.assign(rig.bones.size(), Quat::Identity());
  forward_kinematics(rig, pose);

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
    const Quat unposed = (parent * bone.local_rest).normalized();
    pose.local[b] = clamp_rotation((unposed.conjugate() * q).normalized(), bone.max_swing, bone.max_twist);
  };
  auto fk_bone = [&](int b) {
    const rig::Bone& bone = rig.bones[b];
    if (bone.parent < 0) {
      pose.rot[b] = (bone.local_rest * pose.local[b]).normalized();
      pose.head[b] = bone.local_head;
    } else {
      pose.rot[b] = (pose.rot[bone.parent] * bone.local_rest * pose.local[b]).normalized();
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
    all_fk();
    // The chain bends as an arc: one swing of the whole chain about the hips
    // puts the shoulder midpoint on its target.
    const Vec3 m1 = 0.5 * (keypoint(rig, pose, 2) + keypoint(rig, pose, 5));
    const Vec3 mt1 = reach(c, 0.5 * (T[2] + T[5]), (m1 - c).norm(), m1.y());
    set_global(spine_[0], swing(m1 - c, mt1 - c) * pose.rot[spine_[0]]);
    all_fk();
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
  all_fk();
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
    all_fk();
    const Vec3 n1 = keypoint(rig, pose, 0);
    const Vec3 nt1 = reach(c, T[0], (n1 - c).norm(), n1.y());
    set_global(neck_[0], swing(n1 - c, nt1 - c) * pose.rot[neck_[0]]);
    all_fk();
  }
  // 4. Arms.
  for (int s = 0; s < 2; ++s) {
    const int ke = s == 0 ? 3 : 6, kw = s == 0 ? 4 : 7;
    if (!has[ke] || !has[kw]) continue;
    const int ub = upper_[s], fb = fore_[s], hb = hand_[s];
    const Vec3 S = pose.head[ub];
    const Vec3 E0 = pose.head[fb], W0 = pose.head[hb];
    const double l1 = (E0 - S).norm(), l2 = (W0 - E0).norm();
    const double wrist_prior = piano && options_.keyboard_depth ? rig.bones[hb].head.y() : W0.y();
    const Quat Uu = pose.rot[ub];  // unposed (local still identity)
    const Quat Uf_local = rig.bones[fb].local_rest;
    const Vec3 hinge_rest = rig.bones[ub].rest.conjugate() *
                            (rig.bones[ub].tail - rig.bones[ub].head).cross(rig.bones[fb].tail - rig.bones[fb].head).normalized();
    double best = 1e300;
    Quat best_u = Uu;
    Vec3 bestE = E0, bestW = W0;
    for (int se = 0; se < 2; ++se)
      for (int sw = 0; sw < 2; ++sw) {
        Vec3 E = reach(S, T[ke], l1, se ? -1e9 : 1e9);
        Vec3 W = reach(E, T[kw], l2, sw ? -1e9 : 1e9);
        const Vec3 u = E - S, f = W - E;
        Quat qu = swing(Uu * Vec3::UnitY(), u) * Uu;
        // Twist the upper arm about itself so the elbow's hinge lies across the
        // bend: the forearm then bends only forward (no flipped elbow).
        const Vec3 bend = u.cross(f);
        if (bend.norm() > 1e-6 * l1 * l2) {
          const Vec3 h = qu * hinge_rest;
          const Vec3 un = u.normalized();
          const double tw = std::atan2(h.cross(bend.normalized()).dot(un), h.dot(bend.normalized()));
          qu = Quat(Eigen::AngleAxisd(tw, un)) * qu;
        }
        const double flex = std::acos(std::clamp(u.normalized().dot(f.normalized()), -1.0, 1.0));
        double cost = std::fabs(E.y() - E0.y()) / l1 + (piano ? 3.0 : 1.0) * std::fabs(W.y() - wrist_prior) / l2 +
                      0.3 * angle_of(Uu.conjugate() * qu) / M_PI;
        if (flex > 150 * M_PI / 180) cost += 2;
        if (cost < best) best = cost, best_u = qu, bestE = E, bestW = W;
      }
    (void)Uf_local;
    set_global(ub, best_u);
    fk_bone(ub);
    fk_bone(fb);
    set_global(fb, swing(dir_of(fb), bestW - pose.head[fb]) * pose.rot[fb]);
    fk_bone(fb);
    fk_bone(hb);
  }
  all_fk();
  // 5. Hands: the palm from the index and pinky roots; the palm rule picks the
  // mirror solution (palm down or up) whose palm faces the rig's hint.
  for (int s = 0; s < 2; ++s) {
    const int base = s == 0 ? 8 : 29;
    if (!has[base] || !has[base + 5] || !has[base + 17]) continue;
    const int hb = hand_[s];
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
    double best = 1e300;
    Quat bestR = Quat::Identity();
    for (int sa = -1; sa <= 1; sa += 2)
      for (int sb = -1; sb <= 1; sb += 2) {
        const Vec3 at(ax.x(), sa * ya, ax.z()), bt(bx.x(), sb * yb, bx.z());
        const double dot_err = std::fabs(at.dot(bt) - a0.dot(b0)) / (a0.norm() * b0.norm());
        const Quat R = frame_rotation(a0, b0, at, bt);
        const Vec3 palm = R * (pose.rot[hb] * rig.hands[s].palm_normal_local);
        const double cost = dot_err * 4 - 0.5 * palm.dot(palm_hint) + 0.1 * angle_of(R) / M_PI;
        if (cost < best) best = cost, bestR = R;
      }
    set_global(hb, bestR * pose.rot[hb]);
    fk_bone(hb);
    for (int f = 0; f < 5; ++f)
      for (int j = 0; j < 3; ++j) fk_bone(finger_[s][f][j]);
    // 6. Fingers: each bone aimed at its next joint; the depth choice bends it
    // toward the palm (thumb: the smaller rotation).
    for (int f = 0; f < 5; ++f)
      for (int j = 0; j < 3; ++j) {
        const int b = finger_[s][f][j];
        const int kt = base + 1 + 4 * f + j + 1;
        fk_bone(b);
        if (!has[kt]) continue;
        const Vec3 H = pose.head[b];
        const double L = rig.bones[b].length;
        const Vec3 u = dir_of(b);
        // The bone's own flexion axis, carried by its parent (stays defined in a fist).
        const Vec3 hinge = f == 0 ? Vec3::Zero() : hinge_axis(rig, pose, b);
        Vec3 best_t = H + u * L;
        double best_c = 1e300;
        for (int sg = 0; sg < 2; ++sg) {
          const Vec3 t = reach(H, T[kt], L, sg ? -1e9 : 1e9);
          const Vec3 d = (t - H).normalized();
          double c;
          if (f == 0 || hinge.isZero()) {
            c = std::acos(std::clamp(u.dot(d), -1.0, 1.0));
          } else {
            const double flex = std::atan2(u.cross(d).dot(hinge), u.dot(d));
            const double off_plane = std::asin(std::clamp(d.dot(hinge), -1.0, 1.0));
            c = std::fabs(flex) / M_PI + std::fabs(off_plane) / M_PI;
            if (flex < -20 * M_PI / 180 || flex > 110 * M_PI / 180) c += 10;
          }
          if (c < best_c) best_c = c, best_t = t;
        }
        set_global(b, swing(u, best_t - H) * pose.rot[b]);
        fk_bone(b);
      }
  }
  all_fk();
  place_props(rig, pose);
  for (const Quat& q : pose.local)
    if (!std::isfinite(q.w()) || !std::isfinite(q.x()) || !std::isfinite(q.y()) || !std::isfinite(q.z()))
      throw Error("IK produced a non-finite rotation (rig " + rig.path + ")");
  return pose;
}

}  // namespace a2b::ik
