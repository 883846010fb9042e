// The kinematic performer (DESIGN.md, "The synthetic performer"): a pianist
// or a violinist plays a score and is filmed from the front by a recital
// camera at 24 fps in a 1920 × 1080 frame. Each frame is what OpenPose
// would give: one person with the BODY_25 pose and both 21-point hands, each
// point (x, y, confidence), pixels, x right, y down. The performer faces the
// camera, so the performer's right side is on the image's left.
//
// Pianist: the keyboard runs across the image, A0 at x ≈ 1370 and C8 at
// x ≈ 455 (10.5 px per semitone, middle C at 960); each hand travels to the
// notes it plays, arriving at the onset (a smoothstep over the last ≤ 150 ms
// before it) and resting away from the keys after a second of silence; the
// finger that plays a note lifts before and presses on the onset; the wrists
// and forearms lift with loudness (a 0.4 s velocity envelope; the fingertips
// stay on the keys) and, the whole hand, before loud strokes; the torso leans toward the register being played and sways
// with a phrase-length period, the head nods with loudness.
//
// Violinist: standing, violin on the left shoulder under the jaw, level,
// pointing to the image's right. The left hand sits on the neck at the position of the note
// (string fraction 1 − 2^(−n/12) for n semitones above the open string,
// the highest string whose open note is at or below the pitch) and vibrates
// at 5.5 Hz with the note's vibrato; the bow reverses on every onset (after a
// silence of 0.25 s or more the bow is lifted and a phrase starts down-bow), travels
// a length that grows with loudness and duration (bow speed (0.3 + 0.9 v/127)
// bows per second; each stroke ends half its length past the middle of the
// bow, as players distribute the bow), its contact point moves toward the
// bridge when loud, and
// its angle, so the right arm's height, follows the string (G highest, E
// lowest); head and violin sway together with the phrase. Its arms are the
// rig's (29 and 26 cm), their elbows solved in 3D (the bow hand up to 50 cm
// in front of the shoulder at the tip, the left elbow under the violin), so
// no elbow flips side in the image. In a silence of
// more than about a second either performer comes to rest: the pianist's
// hands leave the keys, the violinist lifts the bow off the string at its
// middle and the left hand goes back to first position.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include "synth/score.h"

namespace a2b::synth {

constexpr int kBody25 = 25, kHandPoints = 21;
// The violinist's bow in the image, frog to tip: the rig's 0.73 m bow held
// perpendicular to the strings (ik/violin.h) seen from the front.
constexpr double kViolinBowPx = 475;
// The bow's angle below the horizontal in the image (radians, before the camera's roll) when it
// plays on `string` (0 G … 3 E, fractional between): the rig's bow on each string seen from the front.
constexpr double violin_bow_image_angle(double string) { return (12 + 9 * string) * M_PI / 180; }

struct Person {
  std::array<float, kBody25 * 3> pose{};       // BODY_25, (x, y, c) per point
  std::array<float, kHandPoints * 3> right{};  // the performer's right hand
  std::array<float, kHandPoints * 3> left{};
};

struct PerformerOptions {
  double fps = 24;
  int width = 1920, height = 1080;
  uint64_t seed = 1;       // confidences, sway phases, small idiosyncrasies
  // A random recital camera for the whole take: scale 0.85–1.15, rotation
  // ±3°, shift ±80 px (ingestion aligns it away). Off: the reference frame.
  bool camera_variation = false;
  double tail_seconds = 1;  // filmed after the last note's end
};

struct Performance {
  Instrument instrument = Instrument::piano;
  double fps = 24;
  int width = 1920, height = 1080;
  std::vector<std::vector<Person>> frames;  // the people seen in each frame
  std::array<double, 4> camera{1, 0, 0, 0}; // applied similarity: scale, radians, dx, dy
};

// One frame per 1/fps from 0 to the score's duration + tail_seconds.
Performance perform(const Score& score, const PerformerOptions& options);

// a2b's 50 keypoints of a person (DESIGN.md "Keypoints"): xy [100], c [50].
void person_to_keypoints(const Person& person, float* xy, float* c);

// Detector-like damage so that ingestion's cleaning is exercised.
struct CorruptionOptions {
  double jitter_px = 0;             // Gaussian noise on every point
  double missing_hand_rate = 0;     // fraction of frames in runs of 0.2–1 s that lose one hand (zeros, c = 0)
  double wrong_person_rate = 0;     // fraction of frames whose only person is someone else
  double extra_person_rate = 0;     // fraction of frames with a second person (a page turner) beside the performer
  double low_confidence_rate = 0;   // fraction of frames whose hands have confidences 0.02–0.08
  uint64_t seed = 1;
  bool any() const {
    return jitter_px > 0 || missing_hand_rate > 0 || wrong_person_rate > 0 || extra_person_rate > 0 ||
           low_confidence_rate > 0;
  }
};

void corrupt(Performance& performance, const CorruptionOptions& options);

}  // namespace a2b::synth
