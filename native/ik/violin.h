// The violin as the instrument dictates (paper §5 "violin and bow"; issue "A
// performer who plays"): what the 2D keypoints cannot say — the depth of the
// violin, the bow and the hands on them — taken from how a violin is held and
// bowed. The solve (FrameSolve::play_violin, violin.cpp) and the 3D report
// (solve_report.cpp) share these definitions.
#pragma once

#include "ik/ik.h"

namespace a2b::ik {

// How the violin is held, in the frame of the chest (spine.003), which carries
// the collarbone it rests on: the long axis level (0°: the strings level under
// the bow, the instrument held by the jaw and collarbone rather than the hand),
// its scroll 45° to the left of straight ahead (the pedagogical angle between
// the front and the left shoulder), its top turned 22° toward the bow arm (the
// E-string side down), which with the bridge's arc gives the bow's tilt on
// each string.
constexpr double kViolinPitchDeg = 0, kViolinAzimuthDeg = 45, kViolinRollDeg = 22;

// The four strings G, D, A, E in the violin's frame (the rig's points
// "<G|D|A|E>_bridge" and "_nut").
struct ViolinStrings {
  Vec3 bridge[4], nut[4];
  // The bridge arc's chord angles, from the bridge points by violin_strings:
  // the tilt between the D and A strings and the change per string.
  double middle_tilt = 0, tilt_per_string = 0;
  // The point of string k (fractional: between strings) at fraction t of its
  // length from the bridge (1 = the nut).
  Vec3 at(double k, double t) const;
  // The string's stop for a note `semitones` above the open string: t = 2^(−n/12).
  static double stop_fraction(int semitones);
  // The bow's tilt about the strings' axis on string k (the bridge arc's
  // tangent), radians; and back (fractional string from a tilt).
  double tilt(double k) const;
  double string_of_tilt(double phi) const;
};
ViolinStrings violin_strings(const rig::Rig& rig);  // throws InvalidInput naming the rig when a point is missing

// The string a pitch is played on (G3 D4 A4 E5: the highest open string at or below it).
int violin_string_of(int pitch);
constexpr int kViolinOpen[4] = {55, 62, 69, 76};

// The underside of the left jaw, the rig's point "jaw" (its rest point when the rig has none).
Vec3 jaw_point(const rig::Rig& rig, const Pose& pose);

// The bow's tilt about the strings' axis in `pose` (from the bow's up axis in the violin's frame).
double bow_tilt(const rig::Rig& rig, const Pose& pose);

}  // namespace a2b::ik
