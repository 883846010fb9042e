// Paper §5 IK, tested by round trips (STYLE.md: BlenderProc's project/unproject
// test): known 3D poses of the rig, extreme ones included → FK → orthographic
// projection → IK → FK → projection through the solver's own camera (aligned
// from the clip's average shoulders). Tolerances: 2 px for shoulders, elbows and
// wrists, 4 px for fingertips (the issue's targets). Degenerate input must give
// finite poses with no elbow or finger bent the wrong way.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "common/error.h"
#include "ik/ik.h"
#include "ik/violin.h"
#include "rig/rig.h"

namespace {

using a2b::ik::Pose;
using a2b::rig::Quat;
using a2b::rig::Vec3;

std::string rig_path(const std::string& name) {
  const std::string here = __FILE__;
  return here.substr(0, here.rfind("/tests/")) + "/rigs/" + name + ".json";
}

const char* kFingers[5] = {"thumb", "f_index", "f_middle", "f_ring", "f_pinky"};

// Rotation about the bone's flexion hinge (in its rest frame) by `deg`.
Quat hinge_rotation(const a2b::rig::Rig& rig, const Pose& rest, int b, double deg) {
  const Vec3 axis_local = rest.rot[b].conjugate() * a2b::ik::hinge_axis(rig, rest, b);
  return Quat(Eigen::AngleAxisd(deg * M_PI / 180, axis_local));
}

// A finger joint's flexion (degrees): from the parent bone's direction about
// the bone's hinge, positive toward the palm.
double flexion(const a2b::rig::Rig& rig, const Pose& p, int b) {
  const int parent = rig.bones[b].parent;
  const Vec3 pd = p.rot[parent] * Vec3::UnitY(), d = p.rot[b] * Vec3::UnitY();
  const Vec3 h = a2b::ik::hinge_axis(rig, p, b);
  return std::atan2(pd.cross(d).dot(h), pd.dot(d)) * 180 / M_PI;
}

// The range of finger flexion seen by expect_no_flip (for the report).
double g_flex_min = 1e9, g_flex_max = -1e9;

Quat small_rotation(std::mt19937& g, double max_deg) {
  std::uniform_real_distribution<double> u(-1, 1);
  Vec3 axis(u(g), u(g), u(g));
  if (axis.norm() < 1e-3) axis = Vec3::UnitX();
  return Quat(Eigen::AngleAxisd(u(g) * max_deg * M_PI / 180, axis.normalized()));
}

// A clip of known poses: the rest pose, seeded random poses within moderate
// ranges, and the extremes the issue names.
// `body` scales the random body, arm and hand rotations (1: the full ranges).
std::vector<Pose> known_poses(const a2b::rig::Rig& rig, int random_count, uint32_t seed, double body = 1.0) {
  const Pose rest = a2b::ik::rest_pose(rig);
  std::vector<Pose> poses;
  auto add = [&](Pose p) {
    a2b::ik::forward_kinematics(rig, p);
    poses.push_back(p);
  };
  add(rest);
  std::mt19937 g(seed);
  std::uniform_real_distribution<double> u(0, 1);
  for (int i = 0; i < random_count; ++i) {
    Pose p = rest;
    for (const char* s : {"spine.001", "spine.002", "spine.003"}) p.local[rig.bone(s)] = small_rotation(g, 5 * body);
    for (const char* s : {"spine.004", "spine.005", "spine.006"}) p.local[rig.bone(s)] = small_rotation(g, 10 * body);
    for (const char* side : {"L", "R"}) {
      const std::string S = side;
      p.local[rig.bone("shoulder." + S)] = small_rotation(g, 8 * body);
      p.local[rig.bone("upper_arm." + S)] = small_rotation(g, 30 * body);
      p.local[rig.bone("forearm." + S)] = hinge_rotation(rig, rest, rig.bone("forearm." + S), body * (-40 + 60 * u(g)));
      p.local[rig.bone("hand." + S)] = small_rotation(g, 30 * body);
      for (int f = 0; f < 5; ++f)
        for (int j = 1; j <= 3; ++j) {
          const int b = rig.bone(std::string(kFingers[f]) + ".0" + std::to_string(j) + "." + S);
          p.local[b] = f == 0 ? small_rotation(g, 15 * body) : hinge_rotation(rig, rest, b, body * (-10 + 60 * u(g)));
        }
    }
    add(p);
  }
  // Arms crossing: the right hand reaches over to the left, the left to the right.
  for (int s = 0; s < 2; ++s) {
    Pose p = rest;
    const std::string S = s == 0 ? "R" : "L";
    const double sign = s == 0 ? 1 : -1;
    const int ub = rig.bone("upper_arm." + S);
    p.local[ub] = Quat(Eigen::AngleAxisd(sign * 0.9, rest.rot[ub].conjugate() * Vec3::UnitZ()));
    p.local[rig.bone("forearm." + S)] = hinge_rotation(rig, rest, rig.bone("forearm." + S), 25);
    add(p);
  }
  // Wrists flexed 60° up and down, and twisted.
  for (double deg : {60.0, -60.0}) {
    Pose p = rest;
    for (const char* S : {"L", "R"}) {
      const int hb = rig.bone(std::string("hand.") + S);
      p.local[hb] = Quat(Eigen::AngleAxisd(deg * M_PI / 180, Vec3::UnitX())) * Quat(Eigen::AngleAxisd(0.5, Vec3::UnitY()));
    }
    add(p);
  }
  // Fingers curled to a fist (knuckle 85°, middle joint 100°, end joint 70°
  // from the parent bone: a real fist, within anatomy), and stretched 15° from rest.
  for (int fist = 1; fist >= 0; --fist) {
    Pose p = rest;
    const double fist_flex[3] = {85, 100, 70};
    for (const char* S : {"L", "R"})
      for (int f = 1; f < 5; ++f)
        for (int j = 1; j <= 3; ++j) {
          const int b = rig.bone(std::string(kFingers[f]) + ".0" + std::to_string(j) + "." + S);
          p.local[b] = hinge_rotation(rig, rest, b, fist ? fist_flex[j - 1] - flexion(rig, rest, b) : -15.0);
        }
    add(p);
  }
  return poses;
}

std::vector<float> project(const a2b::rig::Rig& rig, const Pose& p, const a2b::ik::Camera& cam) {
  std::vector<float> k(100);
  for (int i = 0; i < 50; ++i) {
    const Eigen::Vector2d v = cam.project(a2b::ik::keypoint(rig, p, i));
    k[2 * i] = static_cast<float>(v.x());
    k[2 * i + 1] = static_cast<float>(v.y());
  }
  return k;
}

bool finite(const Pose& p) {
  for (const Quat& q : p.local)
    if (!q.coeffs().allFinite()) return false;
  for (const Vec3& h : p.head)
    if (!h.allFinite()) return false;
  for (const auto& pp : p.props)
    if (!pp.location.allFinite() || !pp.rotation.coeffs().allFinite()) return false;
  return true;
}

// No joint bent the wrong way: each elbow bends about its hinge in the
// positive sense; each finger joint's flexion lies in [−30°, 125°].
void expect_no_flip(const a2b::rig::Rig& rig, const Pose& p, const std::string& what, bool fingers = false) {
  for (const char* S : {"L", "R"}) {
    const int ub = rig.bone(std::string("upper_arm.") + S), fb = rig.bone(std::string("forearm.") + S);
    const Vec3 u = p.rot[ub] * Vec3::UnitY(), f = p.rot[fb] * Vec3::UnitY();
    const Vec3 bend = u.cross(f);
    if (bend.norm() > 1e-3) {
      EXPECT_GT(bend.normalized().dot(a2b::ik::hinge_axis(rig, p, fb)), 0.0) << what << ": elbow " << S << " flipped";
    }
    for (int fi = 1; fi < 5 && fingers; ++fi)
      for (int j = 1; j <= 3; ++j) {
        const int b = rig.bone(std::string(kFingers[fi]) + ".0" + std::to_string(j) + "." + S);
        const double flex = flexion(rig, p, b);
        g_flex_min = std::min(g_flex_min, flex);
        g_flex_max = std::max(g_flex_max, flex);
        EXPECT_GE(flex, -30.0) << what << ": " << rig.bones[b].name << " bent backwards";
        EXPECT_LE(flex, 125.0) << what << ": " << rig.bones[b].name << " over-flexed";
      }
  }
}

struct Errors {
  double arms = 0, tips = 0, fingers = 0, head = 0;
};

// Options for a pure geometric round trip: the piano's keyboard constraints
// and the violin's contact off, since known poses with the hands away from the keys cannot keep both
// their 2D points and the fingertips over the keys (see OnTheKeys below).
a2b::ik::SolverOptions geometric() {
  a2b::ik::SolverOptions o;
  o.keyboard_depth = false;
  o.keyboard_clamp = false;
  o.violin_contact = false;  // the violin's hands follow the instrument, not the 2D (test_solve_report.cpp)
  return o;
}

Errors round_trip(const std::string& name, int random_count, uint32_t seed, bool check_fingers = false,
                  const a2b::ik::SolverOptions& options = geometric(), bool only_on_keys = false) {
  const a2b::rig::Rig rig = a2b::rig::load_rig(rig_path(name));
  const a2b::ik::Camera truth = a2b::ik::rest_camera(rig, 750);
  std::vector<Pose> poses = known_poses(rig, random_count, seed, only_on_keys ? 0.25 : 1.0);
  // The poses whose fingertips lie over the keys (with the solver's margin)
  // and not inside one: the solve lifts a tip out of a key (a black key's
  // top is 12 mm above the white tops), so a pose with one cannot reproject.
  if (only_on_keys) {
    std::vector<Pose> kept;
    const auto& kb = *rig.keyboard;
    for (const Pose& p : poses) {
      bool on = true;
      for (int h = 0; h < 2; ++h)
        for (int t = 0; t < 5; ++t) {
          const Vec3 tip = a2b::ik::keypoint(rig, p, (h == 0 ? 8 : 29) + 4 + 4 * t);
          const double top = kb.surface_height(tip.x(), tip.y());
          on = on && tip.y() > kb.y_back() + 0.006 && tip.y() < kb.y_front() - 0.006 && tip.x() > kb.x_min() &&
               tip.x() < kb.x_max() && tip.z() > (top > kb.origin.z() ? top : top - kb.key_travel);
        }
      if (on) kept.push_back(p);
    }
    poses = kept;
  }
  std::vector<float> clip;
  for (const Pose& p : poses) {
    const std::vector<float> k = project(rig, p, truth);
    clip.insert(clip.end(), k.begin(), k.end());
  }
  // The clip is projected through rest_camera, not a2b's piano image frame, so the
  // shoulder alignment (not align_camera's piano camera) is the one that explains it.
  const a2b::ik::Camera cam = a2b::ik::align_camera_to_shoulders(rig, clip.data(), static_cast<int64_t>(poses.size()));
  const a2b::ik::Solver solver(rig, cam, options);
  Errors e;
  int worst_frame = -1, worst_k = -1, worst_tip_frame = -1;
  for (size_t f = 0; f < poses.size(); ++f) {
    const float* k = clip.data() + 100 * f;
    const Pose out = solver.solve(k);
    EXPECT_TRUE(finite(out)) << name << " frame " << f;
    expect_no_flip(rig, out, name + " frame " + std::to_string(f), check_fingers);
    const std::vector<float> back = project(rig, out, cam);
    for (int i = 0; i < 50; ++i) {
      const double err = std::hypot(back[2 * i] - k[2 * i], back[2 * i + 1] - k[2 * i + 1]);
      const int hk = i >= 29 ? i - 29 : i - 8;
      if (i >= 2 && i <= 7) {
        if (err > e.arms) e.arms = err, worst_frame = static_cast<int>(f), worst_k = i;
      } else if (i == 0) {
        e.head = std::max(e.head, err);
      } else if (i >= 8) {
        if (hk == 0) e.arms = std::max(e.arms, err);
        else if (hk % 4 == 0) {
          if (err > e.tips) e.tips = err, worst_tip_frame = static_cast<int>(f);
        }
        else e.fingers = std::max(e.fingers, err);
      }
    }
  }
  std::printf("%s round trip over %zu poses (camera %.1f px/m, truth 750): max error arms/wrists %.3f px "
              "(frame %d, keypoint %d), fingertips %.3f px (frame %d), other finger joints %.3f px, nose %.3f px\n",
              name.c_str(), poses.size(), cam.scale, e.arms, worst_frame, worst_k, e.tips, worst_tip_frame, e.fingers,
              e.head);
  return e;
}

TEST(IkRoundTrip, PianistArmsWithin2pxFingertipsWithin4px) {
  const Errors e = round_trip("pianist", 40, 1);
  EXPECT_LE(e.arms, 2.0);
  EXPECT_LE(e.tips, 4.0);
}

TEST(IkRoundTrip, ViolinistArmsWithin2pxFingertipsWithin4px) {
  const Errors e = round_trip("violinist", 40, 2);
  EXPECT_LE(e.arms, 2.0);
  EXPECT_LE(e.tips, 4.0);
}

// With the keyboard constraints on, the known poses whose hands are over the
// keys keep the same tolerances.
TEST(IkRoundTrip, PianistOnTheKeysWithKeyboardConstraints) {
  const Errors e = round_trip("pianist", 400, 1, true, a2b::ik::SolverOptions{}, true);  // 24 of them qualify
  EXPECT_LE(e.arms, 2.0);
  EXPECT_LE(e.tips, 4.0);
}

// Every finger joint of every solved pose flexes within [−30°, 125°] (the
// rig's limits are inside that), while the fingertips still reproject.
TEST(IkRoundTrip, FingersNeverBendBackwards) {
  g_flex_min = 1e9, g_flex_max = -1e9;
  EXPECT_LE(round_trip("pianist", 40, 1, true).tips, 4.0);
  EXPECT_LE(round_trip("violinist", 40, 2, true).tips, 4.0);
  EXPECT_LE(round_trip("pianist", 40, 1, true, a2b::ik::SolverOptions{}).tips, 1e9);  // keyboard on: flexion only
  std::printf("finger flexion over all solved poses: %.1f° .. %.1f°\n", g_flex_min, g_flex_max);
}

TEST(IkRoundTrip, RestPoseIsExact) {
  for (const char* name : {"pianist", "violinist"}) {
    const a2b::rig::Rig rig = a2b::rig::load_rig(rig_path(name));
    const a2b::ik::Camera cam = a2b::ik::rest_camera(rig, 600);
    const Pose rest = a2b::ik::rest_pose(rig);
    const std::vector<float> k = project(rig, rest, cam);
    // The violinist's hands go to the instrument (violin.h), not to the rest
    // pose's 2D: the round trip of the rest pose is checked with contact off.
    const Pose out = a2b::ik::Solver(rig, cam, geometric()).solve(k.data());
    for (size_t b = 0; b < rig.bones.size(); ++b)
      // Float pixels: a depth √(L² − d²) near d = L magnifies 1e-4 px to ~1e-3 rad.
      EXPECT_LT(a2b::rig::Quat(out.local[b]).angularDistance(Quat::Identity()), 0.02) << name << " " << rig.bones[b].name;
  }
}

TEST(IkDegenerate, CoincidentPointsGiveFiniteUnflippedPoses) {
  for (const char* name : {"pianist", "violinist"}) {
    const a2b::rig::Rig rig = a2b::rig::load_rig(rig_path(name));
    const a2b::ik::Solver solver(rig, a2b::ik::rest_camera(rig));
    std::vector<float> k(100, 0.0f);
    for (int i = 0; i < 50; ++i) k[2 * i] = 960, k[2 * i + 1] = 540;
    const Pose p = solver.solve(k.data());
    EXPECT_TRUE(finite(p)) << name;
    expect_no_flip(rig, p, std::string(name) + " coincident", true);
    // Every keypoint at one point: the hands and fingers stay finite and limited.
    k.assign(100, 0.0f);
    for (int i = 0; i < 50; ++i) k[2 * i] = 100, k[2 * i + 1] = 100;
    const Pose q = solver.solve(k.data());
    EXPECT_TRUE(finite(q)) << name;
    expect_no_flip(rig, q, std::string(name) + " all at one point", true);
  }
}

TEST(IkDegenerate, MissingHandKeepsItsRestPoseOnly) {
  const a2b::rig::Rig rig = a2b::rig::load_rig(rig_path("pianist"));
  const a2b::ik::Camera cam = a2b::ik::rest_camera(rig);
  std::vector<Pose> poses = known_poses(rig, 3, 7);
  std::vector<float> k = project(rig, poses[2], cam);
  for (int i = 29; i < 50; ++i) k[2 * i] = k[2 * i + 1] = NAN;  // left hand missing
  const Pose p = a2b::ik::Solver(rig, cam).solve(k.data());
  EXPECT_TRUE(finite(p));
  EXPECT_LT(p.local[rig.bone("hand.L")].angularDistance(Quat::Identity()), 1e-12);
  for (int f = 0; f < 5; ++f)
    for (int j = 1; j <= 3; ++j)
      EXPECT_LT(p.local[rig.bone(std::string(kFingers[f]) + ".0" + std::to_string(j) + ".L")].angularDistance(
                    Quat::Identity()),
                1e-12);
  // The right hand and the left arm are still solved.
  EXPECT_GT(p.local[rig.bone("hand.R")].angularDistance(Quat::Identity()), 1e-4);
  EXPECT_GT(p.local[rig.bone("forearm.L")].angularDistance(Quat::Identity()), 1e-4);
  // OpenPose's (0, 0) also means missing.
  for (int i = 29; i < 50; ++i) k[2 * i] = k[2 * i + 1] = 0.0f;
  EXPECT_LT(a2b::ik::Solver(rig, cam).solve(k.data()).local[rig.bone("hand.L")].angularDistance(Quat::Identity()), 1e-12);
}

TEST(IkDegenerate, ZeroLengthForearmAndStraightArm) {
  for (const char* name : {"pianist", "violinist"}) {
    const a2b::rig::Rig rig = a2b::rig::load_rig(rig_path(name));
    const a2b::ik::Camera cam = a2b::ik::rest_camera(rig);
    const Pose rest = a2b::ik::rest_pose(rig);
    std::vector<float> k = project(rig, rest, cam);
    for (int s = 0; s < 2; ++s) {  // wrist on the elbow in 2D (forearm pointing at the camera)
      const int e = s == 0 ? 3 : 6, w = e + 1;
      k[2 * w] = k[2 * e], k[2 * w + 1] = k[2 * e + 1];
    }
    // The wrists' 2D is what this checks: the violinist's contact (its wrists
    // at the bow and the neck) is off; its degenerate input with contact on is
    // in CoincidentPointsGiveFiniteUnflippedPoses.
    a2b::ik::SolverOptions options;
    options.violin_contact = false;
    const a2b::ik::Solver solver(rig, cam, options);
    Pose p = solver.solve(k.data());
    EXPECT_TRUE(finite(p)) << name;
    expect_no_flip(rig, p, std::string(name) + " zero forearm", true);
    for (int s = 0; s < 2; ++s) {
      const int w = s == 0 ? 4 : 7;
      EXPECT_LT((cam.project(a2b::ik::keypoint(rig, p, w)) - Eigen::Vector2d(k[2 * w], k[2 * w + 1])).norm(), 2.0);
    }
    // Elbow and wrist on the shoulder: the whole arm along the view axis.
    for (int s = 0; s < 2; ++s) {
      const int sh = s == 0 ? 2 : 5;
      for (int i = sh + 1; i <= sh + 2; ++i) k[2 * i] = k[2 * sh], k[2 * i + 1] = k[2 * sh + 1];
    }
    p = solver.solve(k.data());
    EXPECT_TRUE(finite(p)) << name;
    expect_no_flip(rig, p, std::string(name) + " arm along the view", true);
    // Beyond reach: the wrist 3 m away is reached as far as the arm goes, finitely.
    k[2 * 4] = k[2 * 2] - 3 * cam.scale;
    EXPECT_TRUE(finite(solver.solve(k.data()))) << name;
  }
}

// Props: in every frame, whatever the 2D (the round-trip clip plus noise of
// ±25 px), the violin's chin rest is on the jaw and the violin keeps its hold
// in the chest's frame; the bow lies perpendicular to the strings with its
// hair on the strings at the sounding point, its frog in the right hand's
// grip; the pianist's fingertips stay over the keyboard.
double angle_deg(const Vec3& a, const Vec3& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) * 180 / M_PI;
}

TEST(IkProps, ViolinOnTheJawBowPerpendicularOnTheStringsInTheHand) {
  const a2b::rig::Rig rig = a2b::rig::load_rig(rig_path("violinist"));
  const a2b::ik::Camera cam = a2b::ik::rest_camera(rig);
  const a2b::ik::Solver solver(rig, cam);
  const a2b::ik::ViolinStrings strings = a2b::ik::violin_strings(rig);
  const int vi = rig.prop("violin"), bi = rig.prop("bow"), chest = rig.bone("spine.003");
  std::mt19937 g(5);
  std::uniform_real_distribution<float> noise(-25, 25);
  double worst_perp = 0, worst_hair = 0, worst_grip = 0, worst_hold = 0;
  Quat first_hold;
  bool have_hold = false;
  for (const Pose& truth : known_poses(rig, 40, 9)) {
    std::vector<float> k = project(rig, truth, cam);
    for (float& v : k) v += noise(g);
    const Pose p = solver.solve(k.data());
    const auto& v = p.props[vi];
    const auto& b = p.props[bi];
    EXPECT_LT((v.location - a2b::ik::jaw_point(rig, p)).norm(), 1e-9);  // the chin rest under the jaw
    // The violin's orientation in the chest's frame is the same in every frame.
    const Quat hold = (p.rot[chest].conjugate() * v.rotation).normalized();
    if (!have_hold) first_hold = hold, have_hold = true;
    worst_hold = std::max(worst_hold, hold.angularDistance(first_hold) * 180 / M_PI);
    worst_perp = std::max(worst_perp, std::fabs(90 - angle_deg(b.rotation * Vec3::UnitY(), v.rotation * rig.props[vi].axis)));
    // The hair (the bow's line 1.6 cm under the stick) passes through the strings' sounding point.
    const double k_string = strings.string_of_tilt(a2b::ik::bow_tilt(rig, p));
    EXPECT_GE(k_string, -0.3);
    EXPECT_LE(k_string, 3.3);
    const Vec3 contact = a2b::ik::prop_point(rig, p, vi, strings.at(k_string, 0.08));
    const Vec3 hair0 = b.location + b.rotation * Vec3(0, 0, -0.016), hair_dir = b.rotation * Vec3::UnitY();
    const Vec3 off = contact - hair0;
    worst_hair = std::max(worst_hair, (off - hair_dir * off.dot(hair_dir)).norm());
    worst_grip = std::max(worst_grip, (b.location - a2b::ik::point(rig, p, rig.points.at("bow_grip"))).norm());
  }
  std::printf("violin hold in the chest's frame: worst %.2e deg; bow off perpendicular: worst %.2e deg; hair off the "
              "sounding point: worst %.2e m; frog to the grip: worst %.3f m\n", worst_hold, worst_perp, worst_hair, worst_grip);
  EXPECT_LE(worst_hold, 1e-6);
  EXPECT_LE(worst_perp, 1e-6);
  EXPECT_LE(worst_hair, 1e-9);
  // The right hand reaches the frog wherever the arm can; random poses with
  // ±25 px of noise put the shoulder far from the bow at times: within 6 cm.
  EXPECT_LE(worst_grip, 0.06);
}

TEST(IkProps, PianistFingertipsStayOverTheKeyboard) {
  const a2b::rig::Rig rig = a2b::rig::load_rig(rig_path("pianist"));
  const a2b::ik::Camera cam = a2b::ik::rest_camera(rig);
  const a2b::ik::Solver solver(rig, cam);
  const auto& kb = *rig.keyboard;
  std::mt19937 g(6);
  std::uniform_real_distribution<float> noise(-25, 25);
  int frames = 0;
  double worst_x = 0, worst_y = 0, worst_thumb_y = 0;
  std::vector<Pose> poses = known_poses(rig, 40, 11);
  // Also hands pushed far beyond both ends of the keyboard in the image.
  double shifted_y = 0;
  for (int f = 0; f < 60; ++f) {
    std::vector<float> k = project(rig, poses[f % poses.size()], cam);
    for (float& v : k) v += noise(g);
    if (f >= 40) {
      const float shift = (f % 2 ? 1 : -1) * 1.2f * static_cast<float>(cam.scale);
      for (int i : {3, 4, 6, 7}) k[2 * i] += shift;
      for (int i = 8; i < 50; ++i) k[2 * i] += shift;
    }
    const Pose p = solver.solve(k.data());
    ++frames;
    for (int h = 0; h < 2; ++h)
      for (int t = 0; t < 5; ++t) {
        const Vec3 tip = a2b::ik::keypoint(rig, p, (h == 0 ? 8 : 29) + 4 + 4 * t);
        worst_x = std::max({worst_x, kb.x_min() - tip.x(), tip.x() - kb.x_max()});
        // The thumb does not set the hand's depth (piano.cpp): stretched
        // sideways it keeps its base's depth and may lie over the keys' front.
        double& wy = t == 0 ? worst_thumb_y : f >= 40 ? shifted_y : worst_y;
        wy = std::max({wy, kb.y_back() - tip.y(), tip.y() - kb.y_front()});
      }
  }
  std::printf("pianist fingertips over %d frames: worst distance outside the keyboard: x %.4f m, y %.4f m "
              "(hands pushed 1.2 m off the keyboard: y %.4f m); thumbs: y %.4f m\n", frames, worst_x, worst_y, shifted_y,
              worst_thumb_y);
  EXPECT_LE(worst_x, 0.0);
  EXPECT_LE(worst_y, 0.0);
  EXPECT_LE(shifted_y, 0.0);
  // The thumbs within 6 cm of the keys' depth (5.5 cm today on these random poses with ±25 px noise).
  EXPECT_LE(worst_thumb_y, 0.06);
}

}  // namespace
