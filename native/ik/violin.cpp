// The violinist's solve (see violin.h), paper §5 "violin and bow": the 2D
// keypoints say where the hands are in the image; the instrument says the rest.
//  - The violin: its chin rest under the jaw, held in the chest's frame (level,
//    45° left, its top turned 22° toward the bow).
//  - The bow: its hair on the string at the sounding point, perpendicular to
//    the strings and tangent to the bridge's arc (so it stays on one string).
//    The 2D says which string (the bow's tilt, from the direction of the right
//    hand's grip from the strings in the image) and where along the bow the
//    string is (the grip's distance from the strings in the image over the
//    bow's own image length).
//  - The right hand holds the frog as the rig's rest pose holds the bow (the
//    bow grip); the arm reaches it by two-bone IK, the elbow where the 2D shows it.
//  - The left hand: its crook (between thumb and index) under the neck, the
//    palm toward the neck, the fingers curled over the fingerboard: the index
//    stops the bowed string where the 2D knuckles are along the string, the
//    other fingers hover over the next stops of the position.
#include "ik/violin.h"

#include <cmath>

#include "common/error.h"
#include "ik/frame_solve.h"

namespace a2b::ik {
namespace {

constexpr double kDeg = M_PI / 180;
constexpr double kSoundingPoint = 0.08;   // where the bow plays: this fraction of the string from the bridge
constexpr double kHairBelowStick = -0.016;  // the hair in the bow's frame (z), below the stick
constexpr double kMaxTiltPerFrame = 5 * kDeg;  // the bow's tilt change per frame (see play_violin)
constexpr double kMaxReach = 0.98;  // the bow arm's furthest reach, of its length (the elbow at most ≈ 157°)
constexpr double kMaxProtraction = 20 * kDeg;  // the right clavicle's forward turn toward the tip, at most
constexpr double kFingerLift = 0.008;     // fingers not stopping hover this far over their stop
// The left hand's knuckles (their mean) from the stopped string in the
// violin's frame, x and z: toward the E-string side and 2 cm above the string,
// where the curled fingers (3–5 cm from knuckle to tip) come down on it; the
// crook is then beside the neck on its E side, the thumb on its G side.
const Vec3 kKnucklesFromString(0.03, 0, 0.02);
constexpr int kSemitonesAbove[5] = {0, 0, 2, 4, 5};  // each finger's stop above the index's (a major-second position)

const char* const kStringNames[4] = {"G", "D", "A", "E"};

// The violin's held orientation in armature space for the rest chest: columns
// X (across, toward the E string), Y (to the scroll), Z (out of the top).
Quat held_violin(void) {
  const double a = kViolinAzimuthDeg * kDeg, p = kViolinPitchDeg * kDeg, r = kViolinRollDeg * kDeg;
  const Vec3 Y(std::sin(a) * std::cos(p), -std::cos(a) * std::cos(p), std::sin(p));
  const Vec3 X0 = Y.cross(Vec3::UnitZ()).normalized(), Z0 = X0.cross(Y);
  Eigen::Matrix3d m;
  m.col(0) = std::cos(r) * X0 - std::sin(r) * Z0;  // the E-string side turned down
  m.col(1) = Y;
  m.col(2) = std::sin(r) * X0 + std::cos(r) * Z0;
  return Quat(m).normalized();
}

// The bow in the violin's frame at tilt phi: its length (Y) across the
// strings, the frog toward +X, its up (Z) the bridge arc's outward normal.
Quat bow_in_violin(double phi) {
  Eigen::Matrix3d m;
  m.col(0) = Vec3(0, 1, 0);
  m.col(1) = Vec3(-std::cos(phi), 0, std::sin(phi));
  m.col(2) = Vec3(std::sin(phi), 0, std::cos(phi));
  return Quat(m).normalized();
}

double cross_xz(const Vec3& a, const Vec3& b) { return a.x() * b.z() - a.z() * b.x(); }
double dot_xz(const Vec3& a, const Vec3& b) { return a.x() * b.x() + a.z() * b.z(); }

}  // namespace

Vec3 ViolinStrings::at(double k, double t) const {
  k = std::clamp(k, 0.0, 3.0);
  const int i = std::min(2, static_cast<int>(k));
  const double w = k - i;
  const Vec3 b = (1 - w) * bridge[i] + w * bridge[i + 1], n = (1 - w) * nut[i] + w * nut[i + 1];
  return b + t * (n - b);
}

double ViolinStrings::stop_fraction(int semitones) { return std::pow(2.0, -semitones / 12.0); }

// The chord between strings k and k+1 on the bridge runs along the bow's
// frog-side direction (cos φ, −sin φ) in the violin's (x, z): its angle is the
// bow's tilt halfway between them; the tilt is linear in the string index.
double ViolinStrings::tilt(double k) const { return middle_tilt + (k - 1.5) * tilt_per_string; }

double ViolinStrings::string_of_tilt(double phi) const {
  return std::fabs(tilt_per_string) > 1e-9 ? 1.5 + (phi - middle_tilt) / tilt_per_string : 1.5;
}

ViolinStrings violin_strings(const rig::Rig& rig) {
  const int vi = rig.prop("violin");
  if (vi < 0) throw InvalidInput(rig.path + ": a violin rig needs the prop 'violin'");
  ViolinStrings s;
  for (int k = 0; k < 4; ++k) {
    const auto& pts = rig.props[vi].points;
    const auto b = pts.find(std::string(kStringNames[k]) + "_bridge"), n = pts.find(std::string(kStringNames[k]) + "_nut");
    if (b == pts.end() || n == pts.end())
      throw InvalidInput(rig.path + ": the violin has no points '" + kStringNames[k] + "_bridge' and '" + kStringNames[k] +
                         "_nut' (rigs/make_rigs.py writes them)");
    s.bridge[k] = b->second, s.nut[k] = n->second;
  }
  auto chord = [&](int i) {
    const Vec3 d = s.bridge[i + 1] - s.bridge[i];
    return std::atan2(-d.z(), d.x());
  };
  s.middle_tilt = chord(1);
  s.tilt_per_string = 0.5 * (chord(2) - chord(0));
  return s;
}

int violin_string_of(int pitch) {
  int s = 0;
  for (int k = 0; k < 4; ++k)
    if (kViolinOpen[k] <= pitch) s = k;
  return s;
}

Vec3 jaw_point(const rig::Rig& rig, const Pose& pose) {
  const auto it = rig.points.find("jaw");
  if (it != rig.points.end()) return point(rig, pose, it->second);
  // A rig without one: 7 cm below and 3 cm behind the nose, carried by the head.
  const rig::BonePoint& nose = rig.keypoints[0].at;
  return point(rig, pose, {nose.bone, nose.local + rig.bones[nose.bone].rest.conjugate() * Vec3(0, 0.03, -0.07)});
}

double bow_tilt(const rig::Rig& rig, const Pose& pose) {
  const int vi = rig.prop("violin"), bi = rig.prop("bow");
  const Vec3 up = pose.props[vi].rotation.conjugate() * (pose.props[bi].rotation * Vec3::UnitZ());
  return std::atan2(up.x(), up.z());
}

bool FrameSolve::violin_ready() const {
  if (rig_.instrument != "violin" || !sv_.options_.violin_contact || rig_.prop("violin") < 0 || rig_.prop("bow") < 0 ||
      !rig_.points.count("jaw") || !rig_.points.count("violin_grip") || !rig_.points.count("bow_grip"))
    return false;
  const auto& pts = rig_.props[rig_.prop("violin")].points;
  for (const char* k : kStringNames)
    if (!pts.count(std::string(k) + "_bridge") || !pts.count(std::string(k) + "_nut")) return false;
  return true;
}

// Arm s reaching wrist W (as far as it can): the elbow on the circle the two
// bones allow, near where the 2D shows it (keypoint ke) and, twice as much,
// near the previous frame's elbow: a 2D elbow off the rig's circle (the
// synthetic violinist draws its arms shorter than the rig's) would otherwise
// swing the forearm more than 10 cm a frame.
namespace {

// An angle as its cosine and sine; `then` adds another.
struct Rotation2 {
  double cos, sin;
  Rotation2 then(const Rotation2& o) const { return {cos * o.cos - sin * o.sin, sin * o.cos + cos * o.sin}; }
  Rotation2 inverse() const { return {cos, -sin}; }
};

// arm_to's search: 36 angles around the elbow's circle, then steps of 5°
// halving while above 1e-3 rad (seven of them).
const std::vector<Rotation2> kElbowRing = [] {
  std::vector<Rotation2> ring;
  for (int i = 0; i < 36; ++i) ring.push_back({std::cos(i * (2 * M_PI / 36)), std::sin(i * (2 * M_PI / 36))});
  return ring;
}();
const std::vector<Rotation2> kElbowSteps = [] {
  std::vector<Rotation2> steps;
  for (double step = M_PI / 36; step > 1e-3; step *= 0.5) steps.push_back({std::cos(step), std::sin(step)});
  return steps;
}();

}  // namespace

void FrameSolve::arm_to(int s, Vec3 W, int ke) {
  const int ub = sv_.upper_[s], fb = sv_.fore_[s], hb = sv_.hand_[s];
  pose_.local[ub] = pose_.local[fb] = pose_.local[hb] = Quat::Identity();
  fk_bone(ub), fk_bone(fb), fk_bone(hb);
  const Vec3 S = pose_.head[ub], E0 = pose_.head[fb], W0 = pose_.head[hb];
  const double l1 = (E0 - S).norm(), l2 = (W0 - E0).norm();
  Vec3 d = W - S;
  if (d.norm() < 1e-9) d = W0 - S;
  const Vec3 u = d.normalized();
  const double n = std::clamp(d.norm(), std::fabs(l1 - l2) + 1e-4, l1 + l2 - 1e-4);
  W = S + n * u;
  const double a = (l1 * l1 - l2 * l2 + n * n) / (2 * n), r = std::sqrt(std::max(0.0, l1 * l1 - a * a));
  const Vec3 c = S + a * u;
  Vec3 e1 = u.cross(Vec3::UnitZ());
  if (e1.norm() < 1e-6) e1 = u.cross(Vec3::UnitX());
  e1.normalize();
  const Vec3 e2 = u.cross(e1);
  const Vec3 prevE = prev_ ? prev_->head[fb] : E0;
  // The elbow on its circle at angle θ, given as (cos θ, sin θ): the search's
  // angles are fixed (36 around the circle, then steps halving from 5°), so
  // their sines and cosines are tabled once and the refinement turns by angle
  // sums, instead of two libm calls for each of the 50 candidates.
  auto elbow_at = [&](const Rotation2& t) { return Vec3(c + r * (t.cos * e1 + t.sin * e2)); };
  auto cost = [&](const Rotation2& t) {
    const Vec3 E = elbow_at(t);
    return (has_[ke] ? dist2d(E, T_[ke]) : 0.0) + 0.1 * (E - E0).norm() + 2.0 * (E - prevE).norm();
  };
  Rotation2 best{1, 0};
  double bc = 1e300;
  for (const Rotation2& t : kElbowRing) {
    const double v = cost(t);
    if (v < bc) bc = v, best = t;
  }
  for (const Rotation2& step : kElbowSteps)
    for (const Rotation2& t : {best.then(step.inverse()), best.then(step)}) {
      const double v = cost(t);
      if (v < bc) bc = v, best = t;
    }
  const Vec3 E = elbow_at(best);
  place_arm(s, arm_rotation(s, E, W), W);
  arm_done_[s] = true;
}

// Finger f of hand s onto a target: its three joints curled together about
// their hinges until the tip is as far from the knuckle as the target, then the
// knuckle flexed and spread (the two turns about the knuckle that keep that
// distance) to bring the tip onto it, the spread within the rig's limit.
void FrameSolve::finger_to(int s, int f, const Vec3& target) {
  const int* b = sv_.finger_[s][f];
  const int tip = (s == 0 ? 8 : 29) + 4 + 4 * f;
  static const double share[3] = {1.0, 1.1, 0.8};
  // Each joint's flexion at rest (from its parent about its hinge), so that
  // the curl keeps the rig's flexion range.
  double rest_flex[3];
  for (int j = 0; j < 3; ++j) {
    const int parent = rig_.bones[b[j]].parent;
    const Vec3 pd = sv_.rest_.rot[parent] * Vec3::UnitY(), d = sv_.rest_.rot[b[j]] * Vec3::UnitY();
    rest_flex[j] = std::atan2(pd.cross(d).dot(sv_.rest_.rot[b[j]] * sv_.hinge_local_[b[j]]), pd.dot(d));
  }
  auto curl = [&](double c, double knuckle) {
    for (int j = 0; j < 3; ++j) {
      const HingeLimits& lim = sv_.hinge_limits_[b[j]];
      const double flex = std::clamp(rest_flex[j] + c * share[j] + (j == 0 ? knuckle : 0), lim.lo, lim.hi);
      pose_.local[b[j]] = Quat(Eigen::AngleAxisd(flex - rest_flex[j], sv_.hinge_local_[b[j]]));
    }
    fk_subtree(b[0]);
  };
  // The signed angle about unit axis n from a to b, both seen in the plane ⟂ n.
  auto angle_about = [](const Vec3& n, Vec3 a, Vec3 b) {
    a -= n * n.dot(a), b -= n * n.dot(b);
    return std::atan2(a.cross(b).dot(n), a.dot(b));
  };
  const Vec3 K = pose_.head[b[0]];
  const double want = (target - K).norm();
  // The curl (radians from the rest curl, −0.7 straighter … 0.8 more curled)
  // that puts the tip `want` from the knuckle. The tip comes closer as the
  // finger curls, so the root is bracketed; regula falsi (the Illinois
  // variant) reaches the precision of 12 bisection steps in about half the
  // forward kinematics (the curl's fingers were the costliest part of the
  // violinist's IK: 29 % of a bake's instructions from keypoints).
  auto gap = [&](double c) {
    curl(c, 0);
    return (keypoint(rig_, pose_, tip) - K).norm() - want;
  };
  double lo = -0.7, hi = 0.8, g_lo = gap(lo), g_hi = gap(hi), c = lo;
  if (g_lo <= 0) {
    c = lo;  // even straight the finger does not reach
  } else if (g_hi >= 0) {
    c = hi;  // even curled it is too long
  } else {
    int moved = 0;  // the end the last step moved: +1 lo, −1 hi
    for (int i = 0; i < 12 && hi - lo > 3.7e-4; ++i) {
      c = (lo * g_hi - hi * g_lo) / (g_hi - g_lo);
      const double g = gap(c);
      if (std::abs(g) < 1e-7) break;  // 0.1 µm
      if (g > 0) {
        lo = c, g_lo = g;
        if (moved == 1) g_hi *= 0.5;  // Illinois: an end left twice halves its weight
        moved = 1;
      } else {
        hi = c, g_hi = g;
        if (moved == -1) g_lo *= 0.5;
        moved = -1;
      }
    }
  }
  curl(c, 0);
  const Vec3 hinge = pose_.rot[b[0]] * sv_.hinge_local_[b[0]];
  curl(c, angle_about(hinge, keypoint(rig_, pose_, tip) - K, target - K));
  const Vec3 spread_axis = dir_of(b[0]).cross(pose_.rot[b[0]] * sv_.hinge_local_[b[0]]).normalized();
  const double spread = std::clamp(angle_about(spread_axis, keypoint(rig_, pose_, tip) - K, target - K),
                                   -rig_.bones[b[0]].max_spread, rig_.bones[b[0]].max_spread);
  set_global(b[0], Quat(Eigen::AngleAxisd(spread, spread_axis)) * pose_.rot[b[0]]);
  fk_subtree(b[0]);
}

void FrameSolve::play_violin(double planned_bow) {
  const int vi = rig_.prop("violin"), bi = rig_.prop("bow");
  const ViolinStrings strings = violin_strings(rig_);
  const int chest = sv_.spine_[2];
  // The violin: on the jaw, held in the chest's frame.
  const Quat Rv = (pose_.rot[chest] * sv_.rest_.rot[chest].conjugate() * held_violin()).normalized();
  const Vec3 V0 = jaw_point(rig_, pose_);
  auto on_violin = [&](const Vec3& local) { return Vec3(V0 + Rv * local); };
  const bool had_bow = prev_ && prev_->props.size() == rig_.props.size();

  // The bow's tilt (the string): the frog seen from the strings. The frog's
  // image is the right wrist's plus the bow grip's offset from the wrist (the
  // hand holds the bow as the rest pose does, so the offset follows the tilt).
  const int hr = sv_.hand_[0];
  const Quat grip_turn = (sv_.rest_.props[bi].rotation.conjugate() * sv_.rest_.rot[hr]).normalized();  // bow → hand
  const Vec3 grip_local = rig_.points.at("bow_grip").local;
  auto frog_image = [&](double tilt) { return Vec3(T_[4] + Rv * bow_in_violin(tilt) * grip_turn * grip_local); };
  const double bow_length = rig_.props[bi].points.count("tip") ? rig_.props[bi].points.at("tip").norm() : 0.73;
  double phi = had_bow ? bow_tilt(rig_, *prev_) : strings.tilt(1.5);
  if (has_[4]) {
    const Vec3 X = Rv * Vec3::UnitX(), Z = Rv * Vec3::UnitZ();
    for (int pass = 0; pass < 2; ++pass) {
      const Vec3 d = frog_image(phi) - on_violin(strings.at(strings.string_of_tilt(phi), kSoundingPoint));
      // The frog side cos φ·X − sin φ·Z seen along d: cos φ (X × d) = sin φ (Z × d).
      double cand = std::atan2(cross_xz(X, d), cross_xz(Z, d));
      if (cand > M_PI / 2) cand -= M_PI;
      if (cand < -M_PI / 2) cand += M_PI;
      const Vec3 frog_side = std::cos(cand) * X - std::sin(cand) * Z;
      // Near the frog the direction says little: the previous tilt is kept.
      if (dot_xz(frog_side, d) > 0.2 * bow_length * std::hypot(frog_side.x(), frog_side.z()))
        phi = std::clamp(cand, strings.tilt(-0.25), strings.tilt(3.25));
    }
    // No snapping: a string crossing turns the bow at most kMaxTiltPerFrame a
    // frame (a string in under two frames), so the arm's frog-end moves
    // under 10 cm a frame even at the tip.
    if (had_bow) {
      const double was = bow_tilt(rig_, *prev_);
      phi = std::clamp(phi, was - kMaxTiltPerFrame, was + kMaxTiltPerFrame);
    }
  }
  const Quat Rb = (Rv * bow_in_violin(phi)).normalized();
  const Vec3 contact = on_violin(strings.at(strings.string_of_tilt(phi), kSoundingPoint));
  // Where along the bow: the grip's image distance from the contact over the bow's image per metre.
  const Vec3 along = Rb * Vec3::UnitY();
  double s = had_bow ? (contact - prev_->props[bi].location).dot(prev_->props[bi].rotation * Vec3::UnitY()) : 0.36;
  if (has_[4] && dot_xz(along, along) > 1e-6) s = dot_xz(contact - frog_image(phi), along) / dot_xz(along, along);
  s = std::clamp(s, 0.02, bow_length - 0.03);
  // Toward the tip the frog goes no further than the arm reaches with the
  // elbow still bent a little (kMaxReach of the arm's length): the hand keeps
  // the bow, and the elbow does not swing about a locked arm. Before that the
  // right shoulder comes forward, as a violinist's does toward the tip: the
  // clavicle turns forward about the vertical, the least turn (up to
  // kMaxProtraction) that reaches the contact.
  {
    const int ub = sv_.upper_[0], cb = sv_.shoulder_[0];
    const Quat clavicle = pose_.rot[cb];
    const double arm = (sv_.rest_.head[sv_.fore_[0]] - sv_.rest_.head[ub]).norm() +
                       (sv_.rest_.head[hr] - sv_.rest_.head[sv_.fore_[0]]).norm();
    const Vec3 grip_offset = Rb * grip_turn * grip_local;
    // The wrist holding the bow with the contact x along it from the frog: a line in x.
    const Vec3 wrist_at_frog = contact - Rb * Vec3(0, 0, kHairBelowStick) - grip_offset, bow_axis = Rb * Vec3::UnitY();
    auto wrist_at = [&](double x) { return Vec3(wrist_at_frog - x * bow_axis); };
    const double nearest = 0.02;
    // The furthest contact from the frog the arm reaches, the clavicle turned
    // forward by `turn` (about the vertical through its head, so the shoulder
    // joint swings about that axis: no forward kinematics until one is chosen).
    const Vec3 C = pose_.head[cb], shoulder = pose_.head[ub] - C;
    auto turned = [](double turn) { return Quat(Eigen::AngleAxisd(turn, Vec3::UnitZ())); };
    auto reaches = [&](const Vec3& S, double x) { return (wrist_at(x) - S).norm() <= kMaxReach * arm; };
    auto reach_with = [&](double turn) {
      const Vec3 S = C + turned(turn) * shoulder;
      double lo = nearest, hi = bow_length - 0.03;
      if (reaches(S, hi)) return hi;
      for (int i = 0; i < 20; ++i) {
        const double mid = 0.5 * (lo + hi);
        (reaches(S, mid) ? lo : hi) = mid;
      }
      return lo;
    };
    const double reach = reach_with(kMaxProtraction);
    // The planned strokes keep their length, centred on the part of the bow
    // the arm reaches; one longer than that part stops at its ends.
    if (std::isfinite(planned_bow)) s = 0.5 * (nearest + reach) + (planned_bow - 0.5) * bow_length;
    s = std::clamp(s, nearest, reach);
    // The least turn that reaches s. The arm reaches the bow up to its reach
    // and not beyond (as reach_with's bisection takes it), so "the reach with
    // this turn is at least s" is "this turn reaches s": one test a step
    // instead of a bisection of the reach in each (up to 12 × 21 wrist
    // positions a frame).
    auto turn_reaches = [&](double turn) { return reaches(C + turned(turn) * shoulder, s); };
    double lo = 0, hi = kMaxProtraction;
    if (!turn_reaches(0))
      for (int i = 0; i < 12; ++i) {
        const double mid = 0.5 * (lo + hi);
        (turn_reaches(mid) ? hi : lo) = mid;
      }
    else
      hi = 0;
    s = std::min(s, reach_with(hi));
    set_global(cb, turned(hi) * clavicle);
    fk_subtree(cb);
  }
  pose_.props.assign(rig_.props.size(), PropPose{});
  pose_.props[vi] = {V0, Rv};
  pose_.props[bi] = {contact - Rb * Vec3(0, s, kHairBelowStick), Rb};

  // The right hand holds the frog as the rest pose holds the bow.
  {
    const int hb = sv_.hand_[0];
    const Quat Rh = (Rb * grip_turn).normalized();
    arm_to(0, pose_.props[bi].location - Rh * grip_local, 3);
    set_global(hb, Rh);
    fk_subtree(hb);
  }
  // The left hand on the neck, the index stopping the bowed string.
  {
    const int hb = sv_.hand_[1];
    const double k = std::clamp(std::round(strings.string_of_tilt(phi)), 0.0, 3.0);
    const Vec3 B = on_violin(strings.at(k, 0)), N = on_violin(strings.at(k, 1));
    double t = ViolinStrings::stop_fraction(2);  // first position when the 2D does not say
    int seen = 0;
    Vec3 q = Vec3::Zero();
    for (int f = 1; f < 5; ++f)
      if (has_[29 + 1 + 4 * f]) q += T_[29 + 1 + 4 * f], ++seen;
    if (seen > 0 && dot_xz(N - B, N - B) > 1e-8) t = dot_xz(q / seen - B, N - B) / dot_xz(N - B, N - B);
    t = std::clamp(t, ViolinStrings::stop_fraction(12), ViolinStrings::stop_fraction(1));
    // Each finger's stop (the index on the 2D's, the others a position's
    // major second, major third and fourth above it), and the hand placed so
    // that its knuckles run along the neck over the E-string side of the
    // fingerboard, level with those stops: the palm faces the neck, the thumb
    // under it on the G side.
    Vec3 target[5], mean_target = Vec3::Zero();
    for (int f = 1; f < 5; ++f) {
      target[f] = strings.at(k, t * ViolinStrings::stop_fraction(kSemitonesAbove[f]));
      mean_target += target[f] / 4;
    }
    const Vec3 knuckles_at = Vec3(mean_target.x(), std::min(mean_target.y(), strings.nut[1].y()), mean_target.z()) + kKnucklesFromString;
    const Vec3 up = Rv * Vec3(-0.45, 0.1, 1).normalized(), knuckle_line = Rv * Vec3(0, -1, 0);
    const int index = sv_.finger_[1][1][0], pinky = sv_.finger_[1][4][0];
    const Quat turn =
        frame_rotation(sv_.rest_.rot[hb] * Vec3::UnitY(), sv_.rest_.head[pinky] - sv_.rest_.head[index], up, knuckle_line);
    const Quat Rh = (turn * sv_.rest_.rot[hb]).normalized();
    // The knuckles' mean relative to the wrist, for that hand orientation at rest.
    Vec3 knuckles_from_wrist = Vec3::Zero();
    for (int f = 1; f < 5; ++f)
      knuckles_from_wrist += Rh * sv_.rest_.rot[hb].conjugate() * (sv_.rest_.head[sv_.finger_[1][f][0]] - sv_.rest_.head[hb]) / 4;
    arm_to(1, on_violin(knuckles_at) - knuckles_from_wrist, 6);
    set_global(hb, Rh);
    fk_subtree(hb);
    const Vec3 lift = Rv * Vec3(0, 0, kFingerLift);
    for (int f = 1; f < 5; ++f) finger_to(1, f, on_violin(target[f]) + (f == 1 ? Vec3::Zero() : lift));
  }
  props_placed_ = true;
}

}  // namespace a2b::ik
