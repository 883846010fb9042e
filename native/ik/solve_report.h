// The solve measured in 3D (issue "A performer who plays"): over a clip of
// solved poses and the notes they play, how the performer meets the
// instrument — fingertips against the key tops, pops (a joint moving more
// than 10 cm in one frame), the playing hand against the note, elbow angles;
// on the violin the instrument's angle, the chin rest against the jaw, the
// bow's contact point along its length per stroke and its angle to the
// strings. Poses must carry their FK (rot, head) and props.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "ik/ik.h"

namespace a2b::ik {

struct PlayedNote {
  double start = 0, end = 0;  // seconds
  int pitch = 60;             // MIDI
  int hand = 0;               // piano: 0 right, 1 left
};

struct Stat {
  double mean = 0, max = 0, min = 0;
  int count = 0;
};

constexpr double kStopTolerance = 0.015;  // a fingertip's width: a fingertip this near the stop stops the note

struct SolveReport {
  std::string instrument;
  int frames = 0;
  double fps = 24;
  // Every frame.
  int pop_frames = 0;              // frames with a joint moving > 10 cm from the previous frame
  double max_jump_cm = 0;          // the largest such move
  int64_t held_hands = 0;          // hands the solver held from the previous frame (SolveLog)
  std::string pop_joints;          // the joints that popped most, "name ×count, …"
  Stat elbow_deg[2];               // interior elbow angle per side (180 = straight), 0 R, 1 L
  double locked_elbow_share = 0;   // share of arm frames with the elbow over 160°
  // Piano.
  Stat penetration_cm;             // fingertips over the keys: depth below the top of the key under them (0 when above)
  double penetration_share = 0;    // share of those fingertip samples below the tops by more than the travel
  double key_travel_cm = 1.0;     // the rig keyboard's key_travel
  int onsets = 0;
  double hand_within_white_key = 0;  // share of onsets with a fingertip of the playing hand within one white key (x)
  Stat hand_to_note_cm;              // that fingertip's x distance to the key's centre
  double image_within_white_key = -1;  // the same in the keypoints themselves (image frame; −1: not measured)
  Stat played_depth_cm;              // at each onset, that fingertip's depth below its key's top, white or black (the press)
  double played_pressed_share = 0;   // share of onsets where it is pressed at least kPressedCm into its key
  // Violin.
  Stat violin_pitch_deg;           // the violin's long axis above the horizontal (negative: drooping)
  Stat chin_gap_cm;                // chin rest to the jaw (the head's chin point)
  Stat bow_contact_cm;             // the bridge's position along the bow, from the frog
  int strokes = 0;
  Stat bow_travel_ratio;           // per stroke: the contact point's travel over the truth's
  double bow_travel_ratio_median = 0;
  Stat bow_string_offset_deg;      // |90° − the bow's angle to the strings|
  double bow_within_10deg = 0;     // share of bowing frames within 10° of perpendicular
  double bow_on_note_string = 0;   // share of the notes' frames with the bow on the note's string (its tilt within half a string)
  Stat bow_grip_cm;                // the bow's frog to the right hand's bow grip
  Stat left_stop_cm;               // at mid-note, the left fingertip nearest the note's stop (string and length), stopped notes only
  double left_stop_within = 0;     // share of those within kStopTolerance of the stop
  double first_position_within = 0;  // the same for the notes of first position (1–5 semitones above the open string)
  int first_position_notes = 0;
  Stat left_crook_to_neck_cm;      // the left hand's crook (violin_grip) to the neck's axis
  double left_hand_around_neck = 0;  // share of frames with the thumb's tip and the crook on either side of the neck
};

struct ReportInput {
  const rig::Rig* rig = nullptr;
  std::vector<Pose> poses;         // with FK and props
  double fps = 24;
  std::vector<PlayedNote> notes;
  // Violin: the truth's bow travel per stroke in bow lengths (one per note,
  // in note order; empty: not measured).
  std::vector<double> truth_bow_travel;
};

// The truth's bow travel per note in bow lengths, from its keypoints
// [frames × 100] at `fps`: the right wrist's image travel from the onset to the
// next onset (or the note's end) over the bow's image length `bow_px` (the
// synthetic violinist draws a synth::kViolinBowPx bow; its wrist rides the bow).
std::vector<double> truth_bow_travel(const std::vector<float>& keypoints, double fps,
                                     const std::vector<PlayedNote>& notes, double bow_px);

// The share of onsets at which the keypoints [frames × 100] show a fingertip
// of the playing hand within one white key of the note in a2b's piano image
// frame (kPianoMiddleCu, kPianoPxPerSemitone; a white key is 12/7 semitones).
double image_hand_within_white_key(const std::vector<float>& keypoints, double fps, const std::vector<PlayedNote>& notes);

SolveReport measure_solve(const ReportInput& in);
std::string report_json(const SolveReport& r);
std::string report_markdown(const SolveReport& r, const std::string& title);

}  // namespace a2b::ik
