// The solve judged in 3D on the synthetic performer's TRUE keypoints (issue
// "A performer who plays"): a short score written here is performed
// (synth::perform), its keypoints solved frame by frame with continuity, and
// measured by ik::measure_solve. Each check names the target; where the
// target is not reached yet the check holds today's level and says so, so a
// change that loses ground fails (docs/solve/report.md has the full figures).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include "ik/ik.h"
#include "ik/solve_report.h"
#include "rig/rig.h"
#include "synth/performer.h"
#include "synth/score.h"

namespace {

std::string rig_path(const std::string& name) {
  const std::string here = __FILE__;
  return here.substr(0, here.rfind("/tests/")) + "/rigs/" + name + ".json";
}

// Scales in both hands and a held chord within the middle four octaves: 9 s of piano.
a2b::synth::Score piano_score() {
  a2b::synth::Score s;
  s.instrument = a2b::synth::Instrument::piano;
  const int right[] = {60, 62, 64, 65, 67, 69, 71, 72, 74, 72, 71, 69, 67, 65, 64, 62};
  const int left[] = {48, 47, 45, 43, 41, 40, 38, 36};
  for (int i = 0; i < 16; ++i) s.notes.push_back({0.5 + 0.3 * i, 0.5 + 0.3 * i + 0.28, right[i], 80, a2b::synth::kRightHand});
  for (int i = 0; i < 8; ++i) s.notes.push_back({0.5 + 0.6 * i, 0.5 + 0.6 * i + 0.55, left[i], 70, a2b::synth::kLeftHand});
  for (int p : {64, 67, 72}) s.notes.push_back({6.0, 8.0, p, 90, a2b::synth::kRightHand});
  for (int p : {36, 43}) s.notes.push_back({6.0, 8.0, p, 90, a2b::synth::kLeftHand});
  s.sort();
  return s;
}

// A melody over all four strings with a long loud note: 8 s of violin.
a2b::synth::Score violin_score() {
  a2b::synth::Score s;
  s.instrument = a2b::synth::Instrument::violin;
  const int pitch[] = {55, 59, 62, 66, 69, 73, 76, 79, 76, 69, 62, 55};
  for (int i = 0; i < 12; ++i) s.notes.push_back({0.5 + 0.4 * i, 0.5 + 0.4 * i + 0.38, pitch[i], 80});
  s.notes.push_back({5.5, 7.5, 67, 110});
  s.sort();
  return s;
}

// A real score of docs/solve/scores/.
a2b::synth::Score docs_score(const std::string& name, a2b::synth::Instrument instrument) {
  const std::string here = __FILE__;
  return a2b::synth::read_midi(here.substr(0, here.rfind("/tests/")) + "/docs/solve/scores/" + name + ".mid", instrument);
}

a2b::ik::SolveReport solve_truth(const a2b::rig::Rig& rig, const a2b::synth::Score& score) {
  const a2b::synth::Performance truth = a2b::synth::perform(score, a2b::synth::PerformerOptions{});
  const int64_t frames = static_cast<int64_t>(truth.frames.size());
  std::vector<float> k(frames * 100), c(50);
  for (int64_t f = 0; f < frames; ++f) a2b::synth::person_to_keypoints(truth.frames[f][0], k.data() + f * 100, c.data());
  const a2b::ik::Solver solver(rig, a2b::ik::align_camera(rig, k.data(), frames));
  a2b::ik::ReportInput in;
  in.rig = &rig;
  for (const a2b::synth::Note& n : score.notes) in.notes.push_back({n.start, n.end, n.pitch, n.hand});
  a2b::ik::SolveLog log;
  for (int64_t f = 0; f < frames; ++f)
    in.poses.push_back(solver.solve(k.data() + f * 100, f ? &in.poses.back() : nullptr, &log));
  if (rig.instrument == "violin") in.truth_bow_travel = a2b::ik::truth_bow_travel(k, in.fps, in.notes, a2b::synth::kViolinBowPx);
  a2b::ik::SolveReport r = a2b::ik::measure_solve(in);
  r.held_hands = log.held_hands;
  if (rig.instrument == "piano") r.image_within_white_key = a2b::ik::image_hand_within_white_key(k, in.fps, in.notes);
  std::fputs(a2b::ik::report_markdown(r, rig.name + " on true keypoints").c_str(), stdout);
  // Where contact wins over the 2D point: the elbows' and wrists' image error (for the record).
  const char* names[4] = {"right elbow", "right wrist", "left elbow", "left wrist"};
  const int joints[4] = {3, 4, 6, 7};
  for (int i = 0; i < 4; ++i) {
    double worst = 0, mean = 0;
    for (int64_t f = 0; f < frames; ++f) {
      const a2b::ik::Vec2 at = solver.camera().project(a2b::ik::keypoint(rig, in.poses[f], joints[i]));
      const double e = std::hypot(at.x() - k[f * 100 + 2 * joints[i]], at.y() - k[f * 100 + 2 * joints[i] + 1]);
      worst = std::max(worst, e), mean += e / frames;
    }
    std::printf("%s against its 2D: mean %.1f px, worst %.1f px\n", names[i], mean, worst);
  }
  return r;
}

TEST(SolveOnTruth, PianoKeyboardHasItsBassOnThePerformersLeft) {
  const a2b::rig::Rig rig = a2b::rig::load_rig(rig_path("pianist"));
  const auto keys = rig.keyboard->layout();
  // The performer faces −Y, so their left is +X: A0 there, C8 at −X.
  EXPECT_GT(keys.front().centre.x(), 0.5);
  EXPECT_LT(keys.back().centre.x(), -0.5);
  EXPECT_NEAR(rig.keyboard->x_max() - rig.keyboard->x_min(), 52 * rig.keyboard->white_width, 1e-9);
}

// The piano's targets on true keypoints, all reached on the scales written
// here and on the Bach chorale of docs/solve/ (figures: scales / chorale).
void expect_pianist_plays(const a2b::ik::SolveReport& r) {
  // The truth first: the synthetic pianist's playing finger has its 2D tip on
  // its key (100 % / 96.9 %: the chorale's left hand plays chords up to a 13th,
  // wider than a hand); held at 95 %.
  EXPECT_GE(r.image_within_white_key, 0.95);
  // No fingertip below the top of the key under it (a black key's where one
  // is) by more than the key's travel (chorale: max 0.65 cm; measured so, 27 %
  // of its fingertips were inside black keys before the solve lifted them).
  EXPECT_EQ(r.penetration_share, 0.0);
  EXPECT_LE(r.penetration_cm.max, r.key_travel_cm);
  EXPECT_GT(r.penetration_cm.count, 1000);
  // ≥ 90 % of onsets with the playing hand within one white key (100 % / 91.4 %).
  EXPECT_GE(r.hand_within_white_key, 0.9);
  // Natural arms: bent elbows (mean 143° / 148° on the wide scales, 122° / 130°
  // on the chorale; 180° = straight, 147° / 156° and 22 % over 160° before), none over 160°.
  EXPECT_LT(r.elbow_deg[0].mean, 150);
  EXPECT_LT(r.elbow_deg[1].mean, 150);
  EXPECT_EQ(r.locked_elbow_share, 0.0);
  // Zero pops, and no hand needed the continuity hold (SolveLog.held_hands;
  // 336 on the chorale before the truth's fix).
  EXPECT_EQ(r.pop_frames, 0);
  EXPECT_EQ(r.held_hands, 0);
}

TEST(SolveOnTruth, PianistPlaysOnTheKeys) {
  const a2b::rig::Rig rig = a2b::rig::load_rig(rig_path("pianist"));
  expect_pianist_plays(solve_truth(rig, piano_score()));
}

// The real score of docs/solve/ (a Bach chorale, 23.5 s).
TEST(SolveOnTruth, PianistPlaysTheChorale) {
  const a2b::rig::Rig rig = a2b::rig::load_rig(rig_path("pianist"));
  const a2b::synth::Score score = docs_score("bach_bwv66.6_chorale", a2b::synth::Instrument::piano);
  const a2b::ik::SolveReport r = solve_truth(rig, score);
  expect_pianist_plays(r);
  // The played finger presses its key: not reached. At 73.6 % of the onsets
  // the playing fingertip is ≥ 0.3 cm into its key (35.0 % while the truth
  // drew the fingers longer than the rig's reach them, 23.9 % while it lifted
  // its fingertips off the keys with loudness); the misses are mostly the left
  // thumb, which turns onto the keys' depth. Held: 65 %.
  EXPECT_EQ(r.played_depth_cm.count, r.onsets);
  EXPECT_GE(r.played_pressed_share, 0.65);
}

// The Blender add-on carries the props by constraints (the violin on the jaw
// aimed at the left hand's grip, the bow in the right hand aimed at the
// bridge: ik::place_props); on the solved poses of the truth those look-ats
// reproduce the solve's violin and bow within a few degrees: the add-on shows
// the same playing. Returns the worst angle of each long axis, degrees.
std::pair<double, double> look_at_vs_solve(const a2b::rig::Rig& rig, const a2b::synth::Score& score) {
  const a2b::synth::Performance truth = a2b::synth::perform(score, a2b::synth::PerformerOptions{});
  const int64_t frames = static_cast<int64_t>(truth.frames.size());
  std::vector<float> k(frames * 100), c(50);
  for (int64_t f = 0; f < frames; ++f) a2b::synth::person_to_keypoints(truth.frames[f][0], k.data() + f * 100, c.data());
  const a2b::ik::Solver solver(rig, a2b::ik::align_camera(rig, k.data(), frames));
  const int vi = rig.prop("violin"), bi = rig.prop("bow");
  double worst_v = 0, worst_b = 0;
  a2b::ik::Pose previous;
  for (int64_t f = 0; f < frames; ++f) {
    const a2b::ik::Pose p = solver.solve(k.data() + f * 100, f ? &previous : nullptr);
    a2b::ik::Pose looked = p;
    a2b::ik::place_props(rig, looked);
    auto angle = [&](int prop) {
      const a2b::rig::Vec3 a = p.props[prop].rotation * rig.props[prop].axis, b = looked.props[prop].rotation * rig.props[prop].axis;
      return std::atan2(a.cross(b).norm(), a.dot(b)) * 180 / M_PI;
    };
    worst_v = std::max(worst_v, angle(vi));
    worst_b = std::max(worst_b, angle(bi));
    EXPECT_LT((p.props[vi].location - looked.props[vi].location).norm(), 1e-9);  // both on the jaw
    previous = p;
  }
  std::printf("the add-on's look-ats against the solve: violin axis worst %.2f deg, bow axis worst %.2f deg\n", worst_v, worst_b);
  return {worst_v, worst_b};
}

TEST(SolveOnTruth, ViolinistPlays) {
  const a2b::rig::Rig rig = a2b::rig::load_rig(rig_path("violinist"));
  const a2b::ik::SolveReport r = solve_truth(rig, violin_score());
  // Target: zero pops. Reached (the instrument holds the hands; no hand is
  // held by the continuity rule).
  EXPECT_EQ(r.pop_frames, 0);
  EXPECT_EQ(r.held_hands, 0);
  EXPECT_EQ(r.locked_elbow_share, 0.0);
  // The violin near level (held level in the chest's frame: only the chest's
  // sway tilts it) with its chin rest under the jaw. Reached.
  EXPECT_LE(std::fabs(r.violin_pitch_deg.mean), 5.0);
  EXPECT_LE(std::max(std::fabs(r.violin_pitch_deg.min), std::fabs(r.violin_pitch_deg.max)), 10.0);
  EXPECT_LE(r.chin_gap_cm.max, 0.01);
  // The bow within 10° of perpendicular to the strings: reached (it is
  // perpendicular by construction).
  EXPECT_LE(r.bow_string_offset_deg.max, 10.0);
  // The bow's travel per stroke ≥ 0.8 × the truth's: reached on the Haydn of
  // docs/solve/ (1.01); on this short score 0.74 (its 0.4 s notes cross
  // strings inside the stroke, the crossing limited to 5° a frame); held at 0.7.
  EXPECT_GT(r.strokes, 5);
  EXPECT_GE(r.bow_travel_ratio_median, 0.7);
  // The bow on the note's string: not all frames (90 % on the Haydn; the
  // crossing takes two frames, the truth's 60 ms); held at 50 % here.
  EXPECT_GE(r.bow_on_note_string, 0.5);
  // The right hand holds the frog: within 1 cm on average, 3 cm at worst
  // (where the hand's limits stop its turn).
  EXPECT_LE(r.bow_grip_cm.mean, 1.0);
  EXPECT_LE(r.bow_grip_cm.max, 3.0);
  // Left fingertips on the notes' stops: the target is all within a
  // fingertip's width (1.5 cm); reached here (100 % of 5), 96 % on the Haydn
  // (the 2D's vibrato and string offsets); held at 1.5 cm on average.
  EXPECT_GT(r.left_stop_cm.count, 3);
  EXPECT_LE(r.left_stop_cm.mean, 1.5);
  EXPECT_GE(r.first_position_within, 0.6);
  // The crook around the neck (its axis 2–4.5 cm away: the neck's half depth and the hand's flesh).
  EXPECT_LE(r.left_crook_to_neck_cm.max, 5.0);
  // Thumb and palm around the neck: the thumb's tip on the G side, the crook on the E side. Reached.
  EXPECT_GE(r.left_hand_around_neck, 0.95);
  // What Blender shows: its constraints within 4.8° (violin) and 7.1° (bow: it
  // aims at the bridge, the solve plays at the string's sounding point) of the
  // solve; held at 10°. Keying the solved props in the add-on would close it.
  const auto [violin_deg, bow_deg] = look_at_vs_solve(rig, violin_score());
  EXPECT_LE(violin_deg, 10.0);
  EXPECT_LE(bow_deg, 10.0);
}

// Most of the bow on long loud notes: six 2 s notes at forte over the four
// strings, for which the truth draws 85 % of the bow a stroke (62 cm of 73).
// The contact runs 6-58 cm from the frog (71 % of the bow), each stroke 0.76 x
// the truth's: at the tip the wrist would be further from the shoulder than
// the rig's arm reaches with its shoulder forward (20° of the clavicle; 30°
// would gain 3 cm). Held at 60 % of the bow and 0.7 x the stroke.
TEST(SolveOnTruth, ViolinistDrawsMostOfTheBowOnLongLoudNotes) {
  const a2b::rig::Rig rig = a2b::rig::load_rig(rig_path("violinist"));
  a2b::synth::Score s;
  s.instrument = a2b::synth::Instrument::violin;
  const int pitch[] = {55, 62, 69, 76, 69, 62};
  for (int i = 0; i < 6; ++i) s.notes.push_back({0.5 + 2.05 * i, 0.5 + 2.05 * i + 2.0, pitch[i], 112});
  s.sort();
  const a2b::ik::SolveReport r = solve_truth(rig, s);
  double bow_cm = 0;  // the bow's length, as the report takes it: its farthest point from the frog
  for (const a2b::rig::Prop& p : rig.props)
    if (p.name == "bow")
      for (const auto& [name, pt] : p.points) bow_cm = std::max(bow_cm, 100 * pt.norm());
  ASSERT_GT(bow_cm, 60);
  EXPECT_GE(r.bow_contact_cm.max - r.bow_contact_cm.min, 0.6 * bow_cm);
  EXPECT_EQ(r.strokes, 6);
  EXPECT_GE(r.bow_travel_ratio_median, 0.7);
  EXPECT_EQ(r.pop_frames, 0);
}

// The Haydn first violin of docs/solve/ (bars 1–24 of op. 1 no. 1), true
// keypoints: the reached targets held at the target, the others at today's
// level, each saying so.
TEST(SolveOnTruth, ViolinistPlaysTheHaydn) {
  const a2b::rig::Rig rig = a2b::rig::load_rig(rig_path("violinist"));
  const a2b::synth::Score score = docs_score("haydn_quartet_violin1", a2b::synth::Instrument::violin);
  const a2b::ik::SolveReport r = solve_truth(rig, score);
  EXPECT_EQ(r.pop_frames, 0);                      // target: zero pops. Reached
  EXPECT_EQ(r.held_hands, 0);                      // no hand held by the continuity rule (440 last session)
  EXPECT_LE(std::fabs(r.violin_pitch_deg.mean), 5.0);  // near level (+1.6°). Reached
  EXPECT_LE(r.chin_gap_cm.max, 0.01);              // chin rest on the jaw. Reached
  EXPECT_GE(r.bow_travel_ratio_median, 0.8);       // target ≥ 0.8 × the truth's. Reached (1.02)
  EXPECT_GT(r.strokes, 200);
  EXPECT_LE(r.bow_string_offset_deg.max, 10.0);    // target within 10° of perpendicular. Reached (0°)
  EXPECT_GE(r.bow_on_note_string, 0.85);           // all frames: not reached (88.5 %); held at 85 %
  EXPECT_LE(r.bow_grip_cm.max, 0.5);               // the frog in the hand: 0.00 cm at worst
  // All stops within 1.5 cm: not reached (93 %; 70 % while the truth's left
  // elbow hung outward, turning the forearm the hand is placed from); held at 90 %.
  EXPECT_GE(r.left_stop_within, 0.9);
  EXPECT_GE(r.first_position_within, 0.9);         // first position: 94 %; held at 90 %
  EXPECT_GE(r.left_hand_around_neck, 0.95);        // thumb and crook around the neck. Reached (100 %)
  EXPECT_EQ(r.locked_elbow_share, 0.0);
}

}  // namespace
