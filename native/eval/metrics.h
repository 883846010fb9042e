// The musical metrics of the evaluation (docs/metrics.md gives each formula):
// error per body part, wrist tracking, smoothness, the piano's fingertip at
// each onset, the violin's bow changes, string and left-hand position.
// Keypoint arrays are [T × 100]: a2b's 50 points (DESIGN.md "Keypoints") at
// 96 Hz in pixels of the reference frame; 0–7 body (4 right wrist, 7 left
// wrist), 8–28 the right hand, 29–49 the left hand (21 points each, the
// wrist first, then four per finger, thumb to little finger).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace a2b::eval {

constexpr int kRightWrist = 4, kLeftWrist = 7, kRightHandBase = 8, kLeftHandBase = 29;

// The paper's error (per frame the RMS over the part's coordinates, averaged
// over frames) over one group of points. Two parts split the hands' error in
// where a hand is and what shape it has: hand_wrists, the two hands' wrist
// points (8 and 29); finger_shapes, the 40 finger points each taken from its
// own hand's wrist point, so that a hand in the wrong place with the right
// shape scores 0 there.
enum class Part { all, body, right_hand, left_hand, fingers, hand_wrists, finger_shapes };
constexpr int kNumParts = 7;
const char* part_name(Part part);
std::vector<int> points_of(Part part);  // indices 0..49
double part_error(const float* pred, const float* truth, int64_t T, Part part);

// The truth averaged over the piece and held still (the own-piece baseline).
std::vector<float> own_mean_pose(const float* truth, int64_t T);

// Pearson correlation of two series; 0 when either does not vary.
double correlation(const std::vector<double>& a, const std::vector<double>& b);

// Correlation over time of the predicted and true positions of point `point`:
// of x, of y, and their mean (the headline).
// r of x, of y, their mean (the checks' figure until session 9), and the
// planar r, the checks' figure now: the correlation of the 2D displacements
// from each series' mean, which weighs each axis by how far the wrist moves
// along it (a 3 px lift counts less than a 60 px run along the keyboard).
struct Tracking {
  double x = 0, y = 0, mean = 0, planar = 0;
};
// Σ (a − ā)·(b − b̄) / √(Σ |a − ā|² Σ |b − b̄|²) over 2D points; 0 if one does not move.
double planar_correlation(const std::vector<double>& ax, const std::vector<double>& ay, const std::vector<double>& bx,
                          const std::vector<double>& by);
Tracking wrist_tracking(const float* pred, const float* truth, int64_t T, int point);

// Mean |third difference| over steps and coordinates (px per step³).
double mean_jerk(const float* k, int64_t T);
// mean_jerk(pred) / mean_jerk(truth).
double jerk_ratio(const float* pred, const float* truth, int64_t T);

// One-to-one matching of event times (greedy, closest pairs first) within
// ±tolerance: precision = matched / predicted, recall = matched / true,
// F1 their harmonic mean (0 when nothing matches).
struct F1 {
  int truth = 0, predicted = 0, matched = 0;
  double precision = 0, recall = 0, f1 = 0;
};
F1 match_events(const std::vector<int>& truth, const std::vector<int>& pred, int tolerance);

// Unit direction of most variance of a point's true trajectory (its first
// principal axis): the bow's direction for the right wrist, the fingerboard's
// for the left.
struct Axis {
  double x = 1, y = 0;
};
Axis principal_axis(const float* truth, int64_t T, int point);
// The point's position along `axis`, one value per step.
std::vector<double> along(const float* k, int64_t T, int point, Axis axis);

// The truth without the bow's direction: the right wrist's and right hand's
// displacement along the bow (the right wrist's principal axis) replaced by its
// mean over the piece, every other coordinate the truth's. A down-bow and an
// up-bow sound alike, so this is about the best a model can do that hears
// everything but which way the bow travels: the violin report's reference row.
std::vector<float> without_bow_direction(const float* truth, int64_t T);

// The prediction as the bake bows it: a2b bake moves the right hand along the
// bow by the bow it plans from the sound (motion/bowing.h), not by the model's
// right wrist. Here the prediction's right wrist and right hand have their
// displacement along the bow replaced by the planned bow's, (s − mean s) ·
// synth::kViolinBowPx toward the tip; `planned` is s per step (0 frog … 1 tip).
// The bow's image direction is the synthetic violinist's on the middle strings
// (toward the tip: left and down, 25.5° below the horizontal), a geometry of
// the performer, not of the truth.
std::vector<float> with_planned_bow(const float* prediction, int64_t T, const std::vector<float>& planned);

// Frames (24 fps: every fourth step) at which the movement along the series
// reverses: the velocity, the difference of successive frames, changes sign,
// a new direction counting once its speed exceeds `deadband` px per frame.
std::vector<int> direction_changes(const std::vector<double>& position_per_step, double deadband);
constexpr double kBowDeadband = 0.5;  // px per frame
constexpr int kBowTolerance = 3;      // frames at 24 fps (TGM2B's ±3)

// Bow-change F1 (TGM2B's bowing-attack F1): the reversals of the right
// wrist along the bow (the truth's principal axis) in prediction and truth,
// matched within ±3 frames.
F1 bow_change_f1(const float* pred, const float* truth, int64_t T);
// The same for a bow planned from the sound (motion/bowing.h; 0 frog … 1 tip
// per step): its direction changes against the truth's right wrist's, the
// deadband scaled from pixels to the synthetic violinist's bow (475 px).
F1 planned_bow_change_f1(const std::vector<float>& planned, const float* truth, int64_t T);

// The bow's angle in the image, read from the right hand's direction (wrist
// → middle-finger knuckle), which the performer holds at a fixed angle to the
// bow; radians, one per step.
std::vector<double> bow_angle(const float* k, int64_t T);

// Share of the steps with a note (string ≥ 0; −1: none) at which the
// prediction's bow angle is nearest the truth's mean angle on the string the
// note is played on (strings 0 G … 3 E); the truth's own share by the same
// rule is its ceiling. NaN when no step has a note.
struct StringShare {
  double prediction = 0, truth = 0;
  int steps = 0;
};
StringShare string_share(const float* pred, const float* truth, int64_t T, const std::vector<int>& string_per_step);

// Mean |error| of the left wrist along the fingerboard (the truth's
// principal axis of the left wrist), px.
double fingerboard_error(const float* pred, const float* truth, int64_t T);

// A note of the score at a step of the sequence.
struct ScoreNote {
  int64_t step = 0;  // the onset, in 96 Hz steps of the sequence
  int pitch = 60;
  int hand = 0;  // 0 right, 1 left
  double end_step = 0;
};

// Piano: at each onset, the distance along the keyboard (image x) from the
// nearest fingertip of the hand that plays the note to the key, in white-key
// widths. The keys' x is the line x = a + b·pitch fitted to the truth's
// fingertips at the onsets (the synthetic performer's keyboard is such a
// line, 10.5 px per semitone before the camera and alignment), a white key
// being 12/7 semitones wide.
struct KeyDistance {
  int onsets = 0;
  double mean_key_widths = 0, within_one = 0;  // mean distance; share of onsets within one key width
  double truth_mean_key_widths = 0, truth_within_one = 0;  // the truth's own, against the fitted keys (its floor)
  double px_per_semitone = 0;
};
KeyDistance onset_key_distance(const float* pred, const float* truth, int64_t T, const std::vector<ScoreNote>& notes);

// The violin string a pitch is played on (synth/performer.cpp's rule: the
// highest open string G3 D4 A4 E5 at or below the pitch).
int violin_string(int pitch);

// For each step the string of the note sounding then (the latest onset at or
// before it, until its end), −1 when none.
std::vector<int> string_per_step(const std::vector<ScoreNote>& notes, int64_t T);

}  // namespace a2b::eval
