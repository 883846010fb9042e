// Bowing (motion/bowing.h): the bow distributed over strokes as a violinist
// does, the strokes a recording's sound gives, and the planned bow drawn by
// the violinist rig (ik: in metres, over the part of the bow the arm reaches).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "features/semitone.h"
#include "ik/ik.h"
#include "ik/violin.h"
#include "motion/bowing.h"
#include "rig/rig.h"

namespace {

using a2b::motion::BowStroke;

constexpr double kRate = 44100;

BowStroke stroke(double start, double end, double next, double velocity = 100) {
  BowStroke s;
  s.start = start, s.end = end, s.next = next, s.velocity = velocity;
  return s;
}

// Each bow goes the other way from the one before (down-bow first and after a
// silence), stays on the bow and is drawn no faster than the fastest bow; a
// short note after a long one does not fly back to the middle of the bow.
TEST(Bowing, BowsAlternateStayOnTheBowAndAreNeverTooFast) {
  std::vector<BowStroke> st = {stroke(0.0, 2.0, 2.0), stroke(2.0, 2.08, 2.08), stroke(2.08, 2.16, 2.16),
                               stroke(2.16, 3.5, 3.5), stroke(3.5, 3.6, 4.2),   // a silence of 0.6 s
                               stroke(4.2, 4.3, 4.3, 30), stroke(4.3, 5.5, 6.0, 127)};
  a2b::motion::distribute_bow(st);
  for (size_t i = 0; i < st.size(); ++i) {
    const double travel = st[i].s1 - st[i].s0, dur = std::min(st[i].end, st[i].next) - st[i].start;
    std::printf("stroke %zu: %.2f → %.2f over %.2f s\n", i, st[i].s0, st[i].s1, dur);
    EXPECT_GE(std::min(st[i].s0, st[i].s1), 0.05 - 1e-12);
    EXPECT_LE(std::max(st[i].s0, st[i].s1), 0.95 + 1e-12);
    EXPECT_LE(std::fabs(travel), a2b::motion::kMaxBowSpeed * dur + 1e-9) << "stroke " << i;
    EXPECT_GT(std::fabs(travel), 0.0);
    const bool retake = i == 0 || st[i].start - st[i - 1].end >= a2b::motion::kRetakeGap;
    if (retake) {
      EXPECT_GT(travel, 0) << "stroke " << i << " starts a phrase: down-bow";
    } else {
      EXPECT_LT(travel * (st[i - 1].s1 - st[i - 1].s0), 0) << "stroke " << i << " goes the other way";
      EXPECT_DOUBLE_EQ(st[i].s0, st[i - 1].s1);  // the bow changes where the last one ended
    }
  }
}

// The bow position per step: continuous (no faster than the fastest bow, or
// the lifted return of a retake over its silence), at the middle of the bow
// while the player rests.
TEST(Bowing, PositionsAreContinuousAndRestAtTheMiddle) {
  std::vector<BowStroke> st = {stroke(1.0, 2.0, 2.0), stroke(2.0, 2.1, 2.1), stroke(2.1, 3.0, 6.0),
                               stroke(6.0, 6.5, 6.5)};
  a2b::motion::distribute_bow(st);
  const double rate = 96;
  const std::vector<float> s = a2b::motion::bow_positions(st, 8 * 96, rate);
  double fastest = 0;
  for (size_t i = 1; i < s.size(); ++i) fastest = std::max(fastest, std::fabs(double(s[i]) - s[i - 1]) * rate);
  std::printf("fastest bow: %.2f bow lengths/s\n", fastest);
  EXPECT_LE(fastest, 2 * a2b::motion::kMaxBowSpeed);
  EXPECT_NEAR(s[static_cast<size_t>(4.5 * rate)], 0.5, 1e-6);  // 1.5 s after the end, 1.5 s before the next onset
  EXPECT_NEAR(s[0], 0.5, 0.05);                                 // waiting for the first note
  EXPECT_EQ(a2b::motion::bow_positions({}, 10, rate), std::vector<float>(10, 0.5f));
}

// A recording of bowed-like tones (five harmonics, 15 ms attacks, 40 ms
// releases; after the silence a 120 ms swell, heard before it sounds), legato, over the violin's range, with a silence: every onset is
// found within 60 ms (the 93 ms window hears an attack up to half of it early),
// nothing else is, and the phrase after the silence starts down-bow. Noise
// alone gives no stroke.
TEST(Bowing, TheSoundsOnsetsAreTheStrokes) {
  std::mt19937 g(3);
  std::uniform_int_distribution<int> pitch(55, 88);
  std::uniform_real_distribution<double> length(0.15, 0.8);
  std::normal_distribution<double> hiss(0, 1e-3);
  std::vector<double> onsets;
  std::vector<float> x;
  double t = 0.3, phase = 0;
  x.resize(static_cast<size_t>(t * kRate), 0.0f);
  for (int n = 0; n < 24; ++n) {
    if (n == 12) {  // a silence
      x.resize(x.size() + static_cast<size_t>(0.7 * kRate), 0.0f);
      t += 0.7;
    }
    const double f0 = 440 * std::pow(2.0, (pitch(g) - 69) / 12.0), dur = length(g);
    onsets.push_back(t);
    const size_t count = static_cast<size_t>(dur * kRate);
    for (size_t i = 0; i < count; ++i) {
      const double tau = i / kRate;
      const double attack = n == 12 ? 0.12 : 0.015;  // the phrase after the silence swells in
      const double env = std::min(1.0, tau / attack) * std::min(1.0, (dur - tau) / 0.04);
      phase += 2 * M_PI * f0 / kRate;
      double v = 0;
      for (int h = 1; h <= 5; ++h) v += std::sin(h * phase) / h;
      x.push_back(static_cast<float>(0.2 * env * v));
    }
    t += count / kRate;
  }
  x.resize(x.size() + static_cast<size_t>(0.5 * kRate), 0.0f);
  for (float& v : x) v += static_cast<float>(hiss(g));

  const a2b::SemitoneSpectrum spectrum(a2b::SemitoneOptions::for_instrument("violin"));
  const std::vector<float> f = spectrum.compute(x.data(), static_cast<int64_t>(x.size()));
  const int d = spectrum.dim();
  const int64_t steps = static_cast<int64_t>(f.size()) / d;
  const std::vector<BowStroke> st = a2b::motion::strokes_from_sound(f.data() + d - 2, f.data() + d - 1, steps, d, 96);
  int found = 0;
  for (double on : onsets) {
    bool hit = false;
    for (const BowStroke& s : st) hit = hit || std::fabs(s.start - on) <= 0.06;
    found += hit;
    if (!hit) std::printf("missed the onset at %.3f s\n", on);
  }
  std::printf("%d of %zu onsets found, %zu strokes\n", found, onsets.size(), st.size());
  EXPECT_EQ(found, static_cast<int>(onsets.size()));
  EXPECT_LE(st.size(), onsets.size() + 1);
  for (const BowStroke& s : st) {
    const bool a_note = std::any_of(onsets.begin(), onsets.end(), [&](double on) { return std::fabs(s.start - on) <= 0.06; });
    if (std::fabs(s.start - onsets[12]) <= 0.06) {
      EXPECT_GT(s.s1, s.s0) << "after the silence: down-bow";
    }
    // A note's stroke sounds its note (0.15 s at least), also where the onset
    // is heard before the note sounds (a phrase's first).
    if (a_note) {
      EXPECT_GE(std::min(s.end, s.next) - s.start, 0.1) << "the stroke at " << s.start << " s";
    }
  }

  std::vector<float> noise(static_cast<size_t>(3 * kRate));
  for (float& v : noise) v = static_cast<float>(0.05 * hiss(g) / 1e-3);
  const std::vector<float> fn = spectrum.compute(noise.data(), static_cast<int64_t>(noise.size()));
  EXPECT_TRUE(a2b::motion::strokes_from_sound(fn.data() + d - 2, fn.data() + d - 1, static_cast<int64_t>(fn.size()) / d, d, 96).empty());
}

std::string rig_path(const std::string& name) {
  const std::string here = __FILE__;
  return here.substr(0, here.rfind("/tests/")) + "/rigs/" + name + ".json";
}

// Where along the bow the hair crosses the strings' sounding point (m from the frog).
double contact_along_bow(const a2b::rig::Rig& rig, const a2b::ik::Pose& p) {
  const a2b::ik::ViolinStrings strings = a2b::ik::violin_strings(rig);
  const int vi = rig.prop("violin"), bi = rig.prop("bow");
  const double k = strings.string_of_tilt(a2b::ik::bow_tilt(rig, p));
  const a2b::rig::Vec3 contact = a2b::ik::prop_point(rig, p, vi, strings.at(k, 0.08));
  return (contact - p.props[bi].location).dot(p.props[bi].rotation * a2b::rig::Vec3::UnitY());
}

// The violinist rig draws a planned bow in metres: two planned positions a
// tenth of the bow apart put the contact a tenth of the bow's length apart,
// and the ends of the plan stay within the part of the bow the arm reaches,
// the right shoulder coming forward toward the tip.
TEST(Bowing, TheRigDrawsAPlannedBowInMetres) {
  const a2b::rig::Rig rig = a2b::rig::load_rig(rig_path("violinist"));
  const a2b::ik::Camera cam = a2b::ik::rest_camera(rig);
  const a2b::ik::Solver solver(rig, cam);
  const a2b::ik::Pose rest = a2b::ik::rest_pose(rig);
  std::vector<float> k(100);
  for (int i = 0; i < 50; ++i) {
    const a2b::rig::Vec3 p = a2b::ik::keypoint(rig, rest, i);
    const auto uv = cam.project(p);
    k[2 * i] = static_cast<float>(uv.x()), k[2 * i + 1] = static_cast<float>(uv.y());
  }
  const int bi = rig.prop("bow");
  const double bow_length = rig.props[bi].points.at("tip").norm();
  const double a = contact_along_bow(rig, solver.solve(k.data(), nullptr, nullptr, 0.45));
  const double b = contact_along_bow(rig, solver.solve(k.data(), nullptr, nullptr, 0.55));
  const a2b::ik::Pose at_frog = solver.solve(k.data(), nullptr, nullptr, 0.0);
  const a2b::ik::Pose at_tip = solver.solve(k.data(), nullptr, nullptr, 1.0);
  const double frog = contact_along_bow(rig, at_frog), tip = contact_along_bow(rig, at_tip);
  // Toward the tip the right shoulder comes forward (−Y), at the frog it does not.
  const int shoulder = rig.bone("upper_arm.R");
  const double forward = at_frog.head[shoulder].y() - at_tip.head[shoulder].y();
  const double at_frog_moved = (at_frog.head[shoulder] - rest.head[shoulder]).norm();
  std::printf("planned 0.45 → %.3f m, 0.55 → %.3f m; the ends %.3f … %.3f m of a %.2f m bow; the shoulder %.3f m "
              "further forward at the tip\n", a, b, frog, tip, bow_length, forward);
  EXPECT_NEAR(b - a, 0.1 * bow_length, 1e-6);
  EXPECT_NEAR(frog, 0.02, 1e-6);
  EXPECT_GT(tip, 0.55);
  EXPECT_LT(tip, bow_length);
  EXPECT_GT(forward, 0.03);
  EXPECT_LT(forward, 0.07);
  EXPECT_LT(at_frog_moved, 1e-6);
}

}  // namespace
