// The synthetic performer (native/synth): the audio–motion correlations of
// DESIGN.md "The synthetic performer", measured on generated pieces, and the
// score generator's coverage. Thresholds are stated in each test; the pieces
// are short so the suite runs in seconds.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

#include "common/error.h"
#include "synth/generator.h"
#include "synth/interpretation.h"
#include "synth/performer.h"
#include "synth/render.h"
#include "synth/score.h"
#include "synth/take.h"

using namespace a2b::synth;

namespace {

double corr(const std::vector<double>& a, const std::vector<double>& b) {
  const double n = double(a.size());
  const double ma = std::accumulate(a.begin(), a.end(), 0.0) / n, mb = std::accumulate(b.begin(), b.end(), 0.0) / n;
  double sab = 0, saa = 0, sbb = 0;
  for (size_t i = 0; i < a.size(); ++i) sab += (a[i] - ma) * (b[i] - mb), saa += (a[i] - ma) * (a[i] - ma), sbb += (b[i] - mb) * (b[i] - mb);
  return sab / std::sqrt(saa * sbb + 1e-300);
}

Score piece(Instrument inst, uint64_t seed, double seconds = 90) {
  GeneratorOptions g;
  g.instrument = inst, g.seed = seed, g.seconds = seconds;
  return generate_score(g);
}

struct Frames {
  std::vector<std::array<float, 100>> xy;
};
Frames keypoints(const Performance& p) {
  Frames f;
  for (const auto& people : p.frames) {
    std::array<float, 100> xy;
    std::array<float, 50> c;
    person_to_keypoints(people.at(0), xy.data(), c.data());
    f.xy.push_back(xy);
  }
  return f;
}

// Per frame: the mean pitch of the hand's notes sounding (or the latest onset), NaN before any.
std::vector<double> hand_pitch(const Score& s, int hand, size_t frames, double fps) {
  std::vector<double> out(frames, NAN);
  for (size_t k = 0; k < frames; ++k) {
    const double t = k / fps;
    double sum = 0, n = 0, latest = -1, lp = NAN;
    for (const Note& x : s.notes) {
      if (x.hand != hand || x.start > t) continue;
      if (x.end >= t) sum += x.pitch, n += 1;
      if (x.start > latest) latest = x.start, lp = x.pitch;
    }
    out[k] = n > 0 ? sum / n : (t - latest < 0.5 ? lp : NAN);
  }
  return out;
}

}  // namespace

TEST(Generator, SameSeedSameScoreAndRangesHold) {
  for (Instrument inst : {Instrument::piano, Instrument::violin}) {
    const Score a = piece(inst, 11, 120), b = piece(inst, 11, 120), c = piece(inst, 12, 120);
    ASSERT_EQ(a.notes.size(), b.notes.size());
    for (size_t i = 0; i < a.notes.size(); ++i) ASSERT_EQ(a.notes[i].start, b.notes[i].start);
    EXPECT_NE(a.notes.size(), c.notes.size());
    int lo = 127, hi = 0, vlo = 127, vhi = 0;
    for (const Note& n : a.notes) lo = std::min(lo, n.pitch), hi = std::max(hi, n.pitch), vlo = std::min(vlo, n.velocity), vhi = std::max(vhi, n.velocity);
    if (inst == Instrument::piano) {
      EXPECT_GE(lo, 21);
      EXPECT_LE(hi, 108);
    } else {
      EXPECT_GE(lo, 55);
      EXPECT_LE(hi, 100);
    }
    EXPECT_GE(vhi - vlo, 50) << "dynamics must change";
    EXPECT_GE(a.duration(), 0.95 * 120);  // the last phrase starts before 120 s, its notes may end early
  }
  // Over many seeds the piano reaches both ends of its range.
  int lo = 127, hi = 0;
  for (uint64_t seed = 1; seed <= 12; ++seed)
    for (const Note& n : piece(Instrument::piano, seed, 120).notes) lo = std::min(lo, n.pitch), hi = std::max(hi, n.pitch);
  EXPECT_LE(lo, 30);
  EXPECT_GE(hi, 100);
}

TEST(Pianist, EachWristFollowsThePitchOfItsHand) {
  // Performer's right is the image's left: the wrist's x falls as pitch rises.
  // Threshold: |r| ≥ 0.85 over every frame in which the hand sounds a note.
  const Score s = piece(Instrument::piano, 3);
  const Performance p = perform(s, {});
  const Frames f = keypoints(p);
  for (int hand : {kRightHand, kLeftHand}) {
    const auto pitch = hand_pitch(s, hand, f.xy.size(), p.fps);
    std::vector<double> a, b;
    for (size_t k = 0; k < f.xy.size(); ++k)
      if (std::isfinite(pitch[k])) a.push_back(pitch[k]), b.push_back(f.xy[k][2 * (hand == kRightHand ? 4 : 7)]);
    ASSERT_GT(a.size(), 500u);
    EXPECT_LT(corr(a, b), -0.85) << "hand " << hand;
  }
}

TEST(Pianist, FingersPressOnOnsetsAndForearmsLiftWithLoudness) {
  // At each isolated right-hand onset (no other right-hand note sounding
  // from 0.3 s before to 0.3 s after it), the deepest fingertip relative to
  // the wrist is ≥ 1 px lower at the onset frame than 0.1 s before it, in
  // ≥ 80 % of them (four pieces).
  int tested = 0, pressed = 0;
  for (uint64_t seed : {4, 14, 24, 34}) {
    const Score s = piece(Instrument::piano, seed);
    const Performance p = perform(s, {});
    const Frames f = keypoints(p);
    auto tips_down = [&](size_t k, int base) {
      double m = -1e9;
      for (int tip : {4, 8, 12, 16, 20}) m = std::max(m, double(f.xy[k][2 * (base + tip) + 1] - f.xy[k][2 * base + 1]));
      return m;
    };
    for (const Note& n : s.notes) {
      if (n.hand != kRightHand || n.end - n.start < 0.1) continue;
      bool isolated = true;
      for (const Note& m : s.notes)
        if (&m != &n && m.hand == kRightHand && m.end > n.start - 0.3 && m.start < n.start + 0.3) isolated = false;
      if (!isolated) continue;
      const size_t k = static_cast<size_t>(std::lround(n.start * p.fps)), k0 = k - static_cast<size_t>(std::lround(0.1 * p.fps));
      if (k0 >= f.xy.size() || k >= f.xy.size()) continue;
      ++tested;
      pressed += tips_down(k, 8) > tips_down(k0, 8) + 1.0;
    }
  }
  ASSERT_GT(tested, 15);
  EXPECT_GE(pressed, 0.8 * tested) << pressed << " of " << tested;

  // Wrist height (−y) against the loudness of the hand's recent onsets
  // (velocity of the latest onset within 0.5 s): r ≥ 0.5 for each hand, on
  // the frames of two pieces together (seed 4 alone gives 0.43 for the left
  // hand).
  for (int hand : {kRightHand, kLeftHand}) {
    std::vector<double> loud, height;
    for (uint64_t seed : {4, 14}) {
      const Score s = piece(Instrument::piano, seed);
      const Performance p = perform(s, {});
      const Frames f = keypoints(p);
      for (size_t k = 0; k < f.xy.size(); ++k) {
        const double t = k / p.fps;
        double v = -1;
        for (const Note& n : s.notes)
          if (n.hand == hand && n.start <= t && t - n.start < 0.5) v = std::max(v, double(n.velocity));
        if (v < 0) continue;
        loud.push_back(v), height.push_back(-f.xy[k][2 * (hand == kRightHand ? 4 : 7) + 1]);
      }
    }
    EXPECT_GT(corr(loud, height), 0.5) << "hand " << hand;
  }
}

TEST(Pianist, TorsoLeansTowardTheRegister) {
  // Neck x against the keyboard x of the mean pitch of both hands: r ≥ 0.6.
  const Score s = piece(Instrument::piano, 5);
  const Performance p = perform(s, {});
  const Frames f = keypoints(p);
  const auto r = hand_pitch(s, kRightHand, f.xy.size(), p.fps), l = hand_pitch(s, kLeftHand, f.xy.size(), p.fps);
  std::vector<double> a, b;
  for (size_t k = 0; k < f.xy.size(); ++k)
    if (std::isfinite(r[k]) && std::isfinite(l[k])) a.push_back(960 - 10.5 * (0.5 * (r[k] + l[k]) - 60)), b.push_back(f.xy[k][2]);
  EXPECT_GT(corr(a, b), 0.6);
}

namespace {

// Bow hand velocity along the bow for a violin performance (px per frame).
struct Bow {
  std::vector<double> v;  // signed speed of the right wrist along the principal bow direction
};
Bow bow_motion(const Frames& f) {
  // Principal direction of right-wrist motion.
  double sxx = 0, sxy = 0, syy = 0;
  for (size_t k = 1; k < f.xy.size(); ++k) {
    const double dx = f.xy[k][8] - f.xy[k - 1][8], dy = f.xy[k][9] - f.xy[k - 1][9];
    sxx += dx * dx, sxy += dx * dy, syy += dy * dy;
  }
  const double ang = 0.5 * std::atan2(2 * sxy, sxx - syy), ux = std::cos(ang), uy = std::sin(ang);
  Bow b;
  b.v.push_back(0);
  for (size_t k = 1; k < f.xy.size(); ++k)
    b.v.push_back((f.xy[k][8] - f.xy[k - 1][8]) * ux + (f.xy[k][9] - f.xy[k - 1][9]) * uy);
  return b;
}

}  // namespace

TEST(Violinist, BowReversesOnOnsetsAndSpeedFollowsLoudness) {
  const Score s = piece(Instrument::violin, 6);
  const Performance p = perform(s, {});
  const Frames f = keypoints(p);
  const Bow bow = bow_motion(f);
  const double fps = p.fps;
  // For notes of ≥ 3 frames that follow a note of ≥ 3 frames directly, the
  // bow's mean velocity over the note has the opposite sign of the previous
  // note's: ≥ 85 % of such pairs.
  int pairs = 0, reversed = 0;
  std::vector<double> speed, velocity;
  std::vector<const Note*> onsets;
  for (const Note& n : s.notes)
    if (onsets.empty() || std::abs(onsets.back()->start - n.start) > 0.02) onsets.push_back(&n);
  auto mean_v = [&](double a, double b) {
    const size_t k0 = static_cast<size_t>(std::ceil(a * fps)) + 1, k1 = static_cast<size_t>(std::floor(b * fps));
    double sum = 0;
    int n = 0;
    for (size_t k = k0; k <= k1 && k < bow.v.size(); ++k) sum += bow.v[k], ++n;
    return n ? sum / n : 0.0;
  };
  for (size_t i = 1; i < onsets.size(); ++i) {
    const Note &a = *onsets[i - 1], &b = *onsets[i];
    const double ea = std::min(a.end, b.start), eb = i + 1 < onsets.size() ? std::min(b.end, onsets[i + 1]->start) : b.end;
    if ((ea - a.start) * fps < 3 || (eb - b.start) * fps < 3 || b.start - a.end > 0.05) continue;
    const double va = mean_v(a.start, ea), vb = mean_v(b.start, eb);
    if (std::abs(va) < 0.3 || std::abs(vb) < 0.3) continue;  // the bow at its end: no stroke to see
    ++pairs;
    reversed += va * vb < 0;
    speed.push_back(std::abs(vb)), velocity.push_back(b.velocity);
  }
  ASSERT_GT(pairs, 30);
  EXPECT_GE(reversed, 0.85 * pairs) << reversed << " of " << pairs;
  // Bow speed against the note's velocity: r ≥ 0.3 (duration and the bow's ends also set it).
  EXPECT_GT(corr(speed, velocity), 0.3);
}

TEST(Violinist, RightArmFollowsTheStringAndLeftHandThePitch) {
  // Right elbow height per string: G-string notes hold it ≥ 20 px higher
  // (smaller y) than E-string notes. On the E string, the left wrist moves
  // toward the body (smaller x) as pitch rises: r ≤ −0.8. Three pieces.
  double g = 0, e = 0;
  int ng = 0, ne = 0;
  std::vector<double> pitch_e, x_e;
  for (uint64_t seed : {8, 18, 28}) {
    const Score s = piece(Instrument::violin, seed, 120);
    const Performance p = perform(s, {});
    const Frames f = keypoints(p);
    for (const Note& n : s.notes) {
      const size_t k = static_cast<size_t>(std::lround((n.start + 0.5 * (n.end - n.start)) * p.fps));
      if (k >= f.xy.size() || n.end - n.start < 0.2) continue;
      if (n.pitch < 62) g += f.xy[k][7], ++ng;
      if (n.pitch >= 76) e += f.xy[k][7], ++ne, pitch_e.push_back(n.pitch), x_e.push_back(f.xy[k][14]);
    }
  }
  ASSERT_GT(ng, 5);
  ASSERT_GT(ne, 5);
  EXPECT_LT(g / ng + 20, e / ne);
  EXPECT_LT(corr(pitch_e, x_e), -0.8);
}

TEST(Violinist, PhrasesStartDownBow) {
  // A note after a silence of 0.3 s or more (and the first) starts a phrase:
  // down-bow, the frog moving away from the string, so the right wrist moves
  // image-left over the note's first 0.15 s. All of them, three pieces.
  int phrases = 0, down = 0;
  for (uint64_t seed : {6, 16, 26}) {
    const Score s = piece(Instrument::violin, seed, 120);
    const Performance p = perform(s, {});
    const Frames f = keypoints(p);
    double last_end = -1;
    for (const Note& n : s.notes) {
      const bool phrase = last_end < 0 || n.start - last_end >= 0.3;
      last_end = std::max(last_end, n.end);
      if (!phrase || n.end - n.start < 0.2) continue;
      const size_t k0 = static_cast<size_t>(std::ceil(n.start * p.fps)), k1 = static_cast<size_t>(std::floor((n.start + 0.15) * p.fps));
      if (k1 >= f.xy.size() || k1 <= k0) continue;
      ++phrases;
      down += f.xy[k1][8] < f.xy[k0][8];
    }
  }
  ASSERT_GT(phrases, 10);
  EXPECT_EQ(down, phrases);
}

TEST(Violinist, ElbowsMoveWithTheArmsAndKeepTheRigsLengths) {
  // The elbows follow the wrists continuously: no elbow moves more than twice
  // the fastest wrist does in a frame plus 20 px (a 2D two-link elbow flipped
  // side, over 300 px, when the bow hand crossed in front of the shoulder,
  // and `a2b dataset` dropped those frames as jumps); and no bone's image is
  // longer than the rig's bone (29 and 26 cm at 280 px for the 34 cm
  // shoulders: 239 and 214 px). Three pieces.
  for (uint64_t seed : {8, 18, 28}) {
    const Performance p = perform(piece(Instrument::violin, seed, 60), {});
    const Frames f = keypoints(p);
    auto at = [&](size_t k, int i) { return std::array<double, 2>{f.xy[k][2 * i], f.xy[k][2 * i + 1]}; };
    auto dist = [](std::array<double, 2> a, std::array<double, 2> b) { return std::hypot(a[0] - b[0], a[1] - b[1]); };
    for (size_t k = 0; k < f.xy.size(); ++k) {
      for (int sh : {2, 5}) {
        EXPECT_LE(dist(at(k, sh), at(k, sh + 1)), 239.5) << "seed " << seed << " frame " << k;
        EXPECT_LE(dist(at(k, sh + 1), at(k, sh + 2)), 214.5) << "seed " << seed << " frame " << k;
      }
      if (k == 0) continue;
      const double wrists = std::max(dist(at(k, 4), at(k - 1, 4)), dist(at(k, 7), at(k - 1, 7)));
      for (int e : {3, 6}) ASSERT_LE(dist(at(k, e), at(k - 1, e)), 2 * wrists + 20) << "seed " << seed << " frame " << k;
    }
  }
}

TEST(Violinist, LeftHandVibratesWithVibrato) {
  // Over notes of ≥ 0.6 s (from 0.3 s in), the mean squared frame-to-frame
  // second difference of the left wrist's x is ≥ 3× larger on strokes with
  // vibrato ≥ 0.5 than on strokes without (four pieces).
  double with = 0, without = 0;
  int nw = 0, no = 0;
  for (uint64_t seed : {9, 19, 29, 39}) {
    const Score s = piece(Instrument::violin, seed, 120);
    const Performance p = perform(s, {});
    const Frames f = keypoints(p);
    for (const Note& n : s.notes) {
      if (n.end - n.start < 0.6) continue;
      double vib = 0;  // a double stop is one stroke: the vibrato of its top note
      for (const Note& m : s.notes)
        if (std::abs(m.start - n.start) < 0.02) vib = std::max(vib, m.vibrato);
      const size_t k0 = static_cast<size_t>((n.start + 0.3) * p.fps), k1 = static_cast<size_t>(n.end * p.fps);
      for (size_t k = k0 + 1; k + 1 < k1 && k + 1 < f.xy.size(); ++k) {
        const double a = f.xy[k + 1][14] - 2 * f.xy[k][14] + f.xy[k - 1][14];
        if (vib >= 0.5) with += a * a, ++nw;
        else if (vib == 0) without += a * a, ++no;
      }
    }
  }
  ASSERT_GT(nw, 20);
  ASSERT_GT(no, 20);
  EXPECT_GT(with / nw, 3 * without / no);
}

TEST(Performer, OpenPoseLayoutAndCameraVariation) {
  const Score s = piece(Instrument::piano, 2, 5);
  PerformerOptions o;
  Performance a = perform(s, o);
  o.camera_variation = true;
  Performance b = perform(s, o);
  ASSERT_EQ(a.frames.size(), b.frames.size());
  EXPECT_EQ(a.frames.size(), static_cast<size_t>(std::floor((s.duration() + 1) * 24)) + 1);
  const std::string json = openpose_json(a.frames[10]);
  EXPECT_NE(json.find("\"pose_keypoints_2d\":["), std::string::npos);
  EXPECT_NE(json.find("\"hand_right_keypoints_2d\":["), std::string::npos);
  // Every point of the 50 is seen with a confidence in (0, 1], inside the frame.
  std::array<float, 100> xy;
  std::array<float, 50> c;
  for (const auto& fr : a.frames) {
    person_to_keypoints(fr[0], xy.data(), c.data());
    for (int i = 0; i < 50; ++i) {
      ASSERT_GT(c[i], 0.f);
      ASSERT_LE(c[i], 1.f);
      ASSERT_GT(xy[2 * i], 0.f);
      ASSERT_LT(xy[2 * i], 1920.f);
      ASSERT_GT(xy[2 * i + 1], 0.f);
      ASSERT_LT(xy[2 * i + 1], 1080.f);
    }
  }
  // The camera is one similarity for the whole take: distances scale by one factor.
  auto dist = [](const Person& p, int i, int j) { return std::hypot(p.pose[3 * i] - p.pose[3 * j], p.pose[3 * i + 1] - p.pose[3 * j + 1]); };
  EXPECT_NEAR(dist(b.frames[50][0], 2, 5) / dist(a.frames[50][0], 2, 5), b.camera[0], 1e-3);
}

TEST(Performer, CorruptionDamagesFramesAsADetectorWould) {
  const Score s = piece(Instrument::violin, 2, 30);
  Performance p = perform(s, {});
  CorruptionOptions c;
  c.missing_hand_rate = 0.1, c.wrong_person_rate = 0.05, c.extra_person_rate = 0.1, c.seed = 3;
  corrupt(p, c);
  int missing = 0, several = 0;
  for (const auto& fr : p.frames) {
    several += fr.size() > 1;
    for (const Person& q : fr) missing += q.right[2] == 0 || q.left[2] == 0;
  }
  EXPECT_GT(missing, 0.03 * p.frames.size());
  EXPECT_GT(several, 0.05 * p.frames.size());
}

TEST(Performer, RestsInTheSilenceBeforeAndAfterTheMusic) {
  // A 4 s lead-in and lead-out (TakeOptions::lead_seconds): from 1.2 s after
  // the last note and until 0.6 s before the first, both performers hold
  // still: the mean over coordinates of the standard deviation over time
  // stays ≤ 2 px (the violinist still sways a little), against ≥ 20 px while
  // playing.
  for (Instrument inst : {Instrument::piano, Instrument::violin}) {
    Score s = piece(inst, 3, 12);
    const double lead = 4, first = s.first_onset() + lead;
    s.delay(lead);
    PerformerOptions o;
    o.tail_seconds = lead;
    const Performance p = perform(s, o);
    ASSERT_EQ(p.frames.size(), static_cast<size_t>(std::floor((s.duration() + lead) * 24)) + 1);
    const Frames f = keypoints(p);
    auto spread = [&](double t0, double t1) {
      const size_t k0 = static_cast<size_t>(t0 * 24), k1 = static_cast<size_t>(t1 * 24);
      double total = 0;
      for (int j = 0; j < 100; ++j) {
        double m = 0, m2 = 0;
        for (size_t k = k0; k < k1; ++k) m += f.xy[k][j], m2 += double(f.xy[k][j]) * f.xy[k][j];
        m /= double(k1 - k0);
        total += std::sqrt(std::max(0.0, m2 / double(k1 - k0) - m * m));
      }
      return total / 100;
    };
    const char* name = instrument_name(inst);
    EXPECT_LT(spread(0, first - 0.6), 2) << name << " before the music";
    EXPECT_LT(spread(s.duration() + 1.2, s.duration() + lead), 2) << name << " after the music";
    EXPECT_GT(spread(first, s.duration()), 20) << name << " playing";
  }
}

namespace {

// The room tests' take: one note over 3-4 s, 3 s of tail, no reverb.
Score one_note_at_3s() {
  Score s;
  s.instrument = Instrument::piano;
  s.notes.push_back({3.0, 4.0, 60, 100});
  return s;
}
RenderOptions dry_with_tail() {
  RenderOptions o;
  o.reverb = false;
  o.tail_seconds = 3;
  return o;
}
// RMS of 44.1 kHz samples over [t0, t1) s.
double rms(const std::vector<float>& a, double t0, double t1) {
  double sq = 0;
  for (size_t i = static_cast<size_t>(t0 * 44100); i < static_cast<size_t>(t1 * 44100); ++i) sq += double(a[i]) * a[i];
  return std::sqrt(sq / ((t1 - t0) * 44100));
}

}  // namespace

TEST(Render, TheRoomIsHeardInTheSilencesAndApplauseOnlyThere) {
  const Score s = one_note_at_3s();
  RenderOptions o = dry_with_tail();
  const std::vector<float> quiet = render_score(s, o);
  const double music = rms(quiet, 3.0, 4.0);
  EXPECT_LT(rms(quiet, 0, 2.5), 1e-6) << "no noise, no applause: digital silence";
  o.snr_db = 30, o.noise_lowpass = 0, o.hum_db = -40, o.hum_hz = 60;
  o.applause_db = 0;  // as loud as the music
  const std::vector<float> room = render_score(s, o);
  // The lead-in: applause at the music's level (faded over 0.3 s at both
  // ends), so within 3 dB of it over 0.3–2.4 s; the noise floor and hum alone
  // (30 dB and 40 dB below) are far quieter.
  EXPECT_NEAR(20 * std::log10(rms(room, 0.3, 2.4) / music), 0, 3);
  // Applause stops 0.3 s before the first note: 2.8–3.0 s holds only the floor.
  const double floor_db = 20 * std::log10(rms(room, 2.75, 2.95) / music);
  EXPECT_LT(floor_db, -25);
  EXPECT_GT(floor_db, -35);
  EXPECT_GT(20 * std::log10(rms(room, 5.2, 6.8) / music), -3) << "applause after the music";
}

TEST(Render, SteadyNoiseAsLoudAsTheMusicFillsOnlyTheSilences) {
  const Score s = one_note_at_3s();
  RenderOptions o = dry_with_tail();
  const std::vector<float> plain = render_score(s, o);
  const double music = rms(plain, 3.0, 4.0);
  o.silence_noise_db = 0, o.silence_noise_lowpass = 0.9;
  const std::vector<float> x = render_score(s, o);
  // Steady, not bursts: every 0.25 s of the lead-in (inside its fades) within 1.5 dB of the music.
  for (double t = 0.3; t + 0.25 <= 2.4; t += 0.25) EXPECT_NEAR(20 * std::log10(rms(x, t, t + 0.25) / music), 0, 1.5) << t;
  EXPECT_LT(rms(x, 2.75, 2.95), 1e-6) << "it stops 0.3 s before the first note";
  EXPECT_NEAR(rms(x, 3.2, 3.9), rms(plain, 3.2, 3.9), 1e-6) << "the music untouched";
  EXPECT_NEAR(20 * std::log10(rms(x, 5.2, 6.8) / music), 0, 1.5) << "and after the music";
  o.silence_noise_pink = true;
  const std::vector<float> pink = render_score(s, o);
  for (double t = 0.3; t + 0.25 <= 2.4; t += 0.25) EXPECT_NEAR(20 * std::log10(rms(pink, t, t + 0.25) / music), 0, 1.5) << t;
  // Pink: as much power in each octave, so the octave 100-200 Hz holds about
  // as much as 1.6-3.2 kHz (white: 16 times less). By the first differences'
  // share of the power: white noise 2, pink far less.
  double d2 = 0, p2 = 0;
  for (size_t i = 44100 / 2 + 1; i < 44100 * 2; ++i) d2 += double(pink[i] - pink[i - 1]) * (pink[i] - pink[i - 1]), p2 += double(pink[i]) * pink[i];
  EXPECT_LT(d2 / p2, 0.5);
  EXPECT_GT(d2 / p2, 0.01);
  // Every random draw has it, at -6..+3 dB: the silences are short (2-6 s a take).
  Rng rng(7);
  int with = 0, rumble = 0, hiss = 0;
  for (int i = 0; i < 300; ++i) {
    const RenderOptions r = RenderOptions::random(rng, o.soundfont);
    // Corners log-uniform over 5 Hz - 20 kHz: a quarter at or below 35 Hz (a rumble), a sixth above 4.9 kHz (a hiss).
    rumble += r.silence_noise_lowpass >= 0.995, hiss += r.silence_noise_lowpass <= 0.5;
    if (r.silence_noise_db > -200) {
      ++with;
      EXPECT_GE(r.silence_noise_db, -6);
      EXPECT_LE(r.silence_noise_db, 3);
    }
  }
  EXPECT_EQ(with, 300);
  EXPECT_NEAR(rumble, 70, 20);
  EXPECT_NEAR(hiss, 51, 18);
}

TEST(Render, TheSidecarRecordIsJsonForAnySoundfontPath) {
  // A long path was cut off by a fixed buffer, and a quote ended the string early.
  RenderOptions o;
  o.soundfont = "/tmp/" + std::string(3000, 'a') + "/my \"best\" \\ piano.sf2";
  const nlohmann::json j = nlohmann::json::parse(o.to_json());
  EXPECT_EQ(j.at("soundfont").get<std::string>(), o.soundfont);
  EXPECT_EQ(j.at("seed").get<uint64_t>(), o.seed);
  EXPECT_FALSE(j.at("silence_noise_pink").get<bool>());
}

TEST(Render, FluidSynthRendersAt44100AndRefusesBadSoundfonts) {
  Score s;
  s.instrument = Instrument::piano;
  s.notes.push_back({0.1, 0.6, 60, 100});
  RenderOptions o;
  const std::vector<float> a = render_score(s, o);
  EXPECT_EQ(a.size(), static_cast<size_t>(std::ceil((0.6 + o.tail_seconds) * 44100)));
  double before = 0, during = 0;
  for (size_t i = 0; i < 4000; ++i) before += a[i] * a[i];
  for (size_t i = 4410 + 2000; i < 4410 + 6000; ++i) during += a[i] * a[i];
  EXPECT_LT(before, 1e-6);
  EXPECT_GT(during, 1e-2) << "the note must sound from its onset";
  o.soundfont = "/nonexistent.sf2";
  EXPECT_THROW(render_score(s, o), a2b::InvalidInput);
  o.soundfont = A2B_CLI;  // a file that is not a soundfont
  try {
    render_score(s, o);
    FAIL();
  } catch (const a2b::InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("cannot load"), std::string::npos) << e.what();
  }
}

namespace a2b::synth {
namespace {

Score two_hand_scale() {
  Score s;
  s.instrument = Instrument::piano;
  for (int i = 0; i < 40; ++i) {
    s.notes.push_back({0.25 * i, 0.25 * i + 0.2, 60 + i % 12, 70, kRightHand});
    if (i % 2 == 0) s.notes.push_back({0.25 * i, 0.25 * i + 0.45, 40 + i % 7, 60, kLeftHand});
  }
  s.controls.push_back({5.0, 64, 127});
  s.sort();
  return s;
}

TEST(Interpretation, TempoAndRubatoWarpTimeMonotonically) {
  const Score s = two_hand_scale();
  Interpretation h;
  h.tempo = 1.25, h.rubato = 0.1, h.rubato_period = 3;
  const Score p = interpret(s, h);
  ASSERT_EQ(p.notes.size(), s.notes.size());
  EXPECT_NEAR(p.duration(), s.duration() / 1.25, 0.1 * s.duration());
  for (size_t i = 1; i < p.notes.size(); ++i) EXPECT_GE(p.notes[i].start, p.notes[i - 1].start);
  // Rubato bends the tempo: equal written gaps become unequal played ones.
  std::vector<double> gaps;
  for (const Note& n : p.notes)
    if (n.hand == kRightHand) gaps.push_back(n.start);
  double lo = 1e9, hi = 0;
  for (size_t i = 1; i < gaps.size(); ++i) lo = std::min(lo, gaps[i] - gaps[i - 1]), hi = std::max(hi, gaps[i] - gaps[i - 1]);
  EXPECT_GT(hi / lo, 1.15);
  EXPECT_NEAR(p.controls[0].time, 5.0 / 1.25, 0.5);
}

TEST(Interpretation, ArticulationAndDynamics) {
  const Score s = two_hand_scale();
  Interpretation h;
  h.articulation = Articulation::staccato, h.staccato = 0.4, h.loudness = 1.2;
  const Score st = interpret(s, h);
  for (size_t i = 0; i < s.notes.size(); ++i) {
    EXPECT_NEAR(st.notes[i].end - st.notes[i].start, std::max(0.06, 0.4 * (s.notes[i].end - s.notes[i].start)), 1e-3);
    EXPECT_EQ(st.notes[i].velocity, std::min(127, static_cast<int>(std::lround(s.notes[i].velocity * 1.2))));
  }
  h = {};
  h.articulation = Articulation::legato;
  const Score lg = interpret(s, h);
  for (size_t i = 0; i < lg.notes.size(); ++i) {
    if (lg.notes[i].hand != kRightHand || lg.notes[i].start > 9) continue;
    EXPECT_NEAR(lg.notes[i].end, lg.notes[i].start + 0.25 + 0.03, 1e-3) << "note " << i;  // held into the next
  }
  Rng rng(3);
  const Interpretation r = Interpretation::random(rng);
  EXPECT_GE(r.tempo, 0.8);
  EXPECT_LE(r.tempo, 1.25);
}

}  // namespace
}  // namespace a2b::synth

namespace {
// A violin line: 12 connected notes of 0.4 s, a rest of 1 s, 5 more.
Score slur_line() {
  Score s;
  s.instrument = Instrument::violin;
  double t = 0;
  for (int i = 0; i < 17; ++i, t += 0.4) {
    if (i == 12) t += 1.0;
    s.notes.push_back({t, t + 0.36, 64 + (i * 5) % 9, 80, kRightHand});
  }
  s.sort();
  return s;
}
}  // namespace

TEST(Interpretation, SlursGroupConnectedOnsetsAndARestEndsAGroup) {
  const Score s = slur_line();
  Interpretation h;
  h.slur = 3;
  const Score p = interpret(s, h);
  ASSERT_EQ(p.notes.size(), 17u);
  // Groups of three: 0-2, 3-5, 6-8, 9-11; the rest starts another: 12-14, 15-16.
  for (int i = 0; i < 17; ++i) {
    const int in_group = i < 12 ? i % 3 : (i - 12) % 3;
    EXPECT_EQ(p.notes[i].slurred, in_group > 0) << "note " << i;
    const bool held = i + 1 < 17 && p.notes[i + 1].slurred;  // legato into a slurred note, meeting it (violin)
    EXPECT_NEAR(p.notes[i].end, held ? p.notes[i + 1].start : s.notes[i].end, 1e-9) << "note " << i;
  }
  h.articulation = Articulation::staccato;  // no slurs with staccato
  for (const Note& n : interpret(s, h).notes) EXPECT_FALSE(n.slurred);
  h = {};
  for (const Note& n : interpret(s, h).notes) EXPECT_FALSE(n.slurred);  // none by default
}

TEST(Violinist, ASlurIsPlayedInOneBow) {
  Interpretation h;
  h.slur = 3;
  const Score s = interpret(slur_line(), h);
  const Performance p = perform(s, {});
  const Bow bow = bow_motion(keypoints(p));
  auto mean_v = [&](const Note& n) {
    const size_t k0 = static_cast<size_t>(std::ceil(n.start * p.fps)) + 1, k1 = static_cast<size_t>(std::floor(n.end * p.fps));
    double sum = 0;
    for (size_t k = k0; k <= k1; ++k) sum += bow.v.at(k);
    return sum / double(k1 - k0 + 1);
  };
  // Within a slur the bow keeps its direction; from one bow to the next it reverses.
  int same = 0, reversed = 0, slurred = 0, changes = 0;
  for (size_t i = 1; i < s.notes.size(); ++i) {
    const double a = mean_v(s.notes[i - 1]), b = mean_v(s.notes[i]);
    ASSERT_GT(std::abs(a), 0.3) << "note " << i - 1 << ": the bow moves";
    if (s.notes[i].slurred) ++slurred, same += a * b > 0;
    else ++changes, reversed += a * b < 0;
  }
  EXPECT_EQ(slurred, 11);
  EXPECT_EQ(same, slurred);
  EXPECT_EQ(reversed, changes);
}
