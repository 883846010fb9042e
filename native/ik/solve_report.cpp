// The solve measured in 3D (see solve_report.h).
#include "ik/solve_report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "common/error.h"
#include "ik/violin.h"

namespace a2b::ik {
namespace {

constexpr double kPopMetres = 0.10;  // a joint moving more than this in one frame is a pop
constexpr double kDeg = 180 / M_PI;
constexpr double kPressedCm = 0.3;  // a fingertip this far below the key top presses the key

struct Acc {
  double sum = 0, max = -1e300, min = 1e300;
  int n = 0;
  void add(double v) { sum += v, max = std::max(max, v), min = std::min(min, v), ++n; }
  Stat stat() const { return n ? Stat{sum / n, max, min, n} : Stat{}; }
};

int fingertip(int side, int f) { return (side == 0 ? 8 : 29) + 4 + 4 * f; }

double elbow_angle(const rig::Rig& rig, const Pose& p, int side) {
  const Vec3 S = keypoint(rig, p, side == 0 ? 2 : 5), E = keypoint(rig, p, side == 0 ? 3 : 6),
             W = keypoint(rig, p, side == 0 ? 4 : 7);
  const Vec3 a = (S - E).normalized(), b = (W - E).normalized();
  return std::acos(std::clamp(a.dot(b), -1.0, 1.0)) * kDeg;
}

int prop_index(const rig::Rig& rig, const std::string& name) {
  for (size_t i = 0; i < rig.props.size(); ++i)
    if (rig.props[i].name == name) return static_cast<int>(i);
  return -1;
}

// The joints a pop is looked for at: every bone's head and the 50 keypoints;
// the largest move and the joint's name.
double largest_move(const rig::Rig& rig, const Pose& a, const Pose& b, std::string& joint) {
  double m = 0;
  for (size_t i = 0; i < a.head.size(); ++i) {
    const double d = (a.head[i] - b.head[i]).norm();
    if (d > m) m = d, joint = rig.bones[i].name;
  }
  for (int k = 0; k < 50; ++k) {
    const double d = (keypoint(rig, a, k) - keypoint(rig, b, k)).norm();
    if (d > m) m = d, joint = rig.keypoints[k].name;
  }
  return m;
}

void measure_piano(const ReportInput& in, SolveReport& r) {
  const rig::Rig& rig = *in.rig;
  const rig::Keyboard& kb = *rig.keyboard;
  r.key_travel_cm = 100 * kb.key_travel;
  const double travel = kb.key_travel;
  Acc pen;
  int deep = 0;
  for (const Pose& p : in.poses)
    for (int s = 0; s < 2; ++s)
      for (int f = 0; f < 5; ++f) {
        const Vec3 t = keypoint(rig, p, fingertip(s, f));
        if (t.x() < kb.x_min() || t.x() > kb.x_max() || t.y() < kb.y_back() || t.y() > kb.y_front()) continue;
        const double below = std::max(0.0, kb.surface_height(t.x(), t.y()) - t.z());  // a black key's top where one is
        pen.add(100 * below);
        if (below > travel) ++deep;
      }
  r.penetration_cm = pen.stat();
  r.penetration_share = pen.n ? double(deep) / pen.n : 0;
  std::vector<double> key_x(128, 0);
  for (const rig::Keyboard::Key& k : kb.layout()) key_x[k.midi] = k.centre.x();
  Acc dist, played;
  int within = 0, pressed = 0;
  for (const PlayedNote& n : in.notes) {
    const int f = static_cast<int>(std::lround(n.start * in.fps));
    if (f < 0 || f >= static_cast<int>(in.poses.size()) || n.pitch < kb.lowest_midi || n.pitch >= kb.lowest_midi + kb.keys)
      continue;
    double best = 1e300, depth = 0;
    for (int j = 0; j < 5; ++j) {
      const Vec3 t = keypoint(rig, in.poses[f], fingertip(n.hand, j));
      const double dx = std::fabs(t.x() - key_x[n.pitch]);
      if (dx < best) best = dx, depth = std::max(0.0, kb.top_of(n.pitch) - t.z());
    }
    dist.add(100 * best);
    if (best <= kb.white_width) ++within;
    played.add(100 * depth);
    if (100 * depth >= kPressedCm) ++pressed;
  }
  r.onsets = dist.n;
  r.hand_to_note_cm = dist.stat();
  r.hand_within_white_key = dist.n ? double(within) / dist.n : 0;
  r.played_depth_cm = played.stat();
  r.played_pressed_share = played.n ? double(pressed) / played.n : 0;
}

// The hands on the violin: the bow on the note's string and in the right
// hand's grip, the left fingertips on the notes' stops, the crook at the neck.
void measure_violin_contact(const ReportInput& in, SolveReport& r) {
  const rig::Rig& rig = *in.rig;
  const int violin = prop_index(rig, "violin"), bow = prop_index(rig, "bow");
  if (!rig.points.count("bow_grip") || !rig.points.count("violin_grip")) return;
  const ViolinStrings strings = violin_strings(rig);
  Acc grip, stop, crook;
  int around = 0;
  for (const Pose& p : in.poses) {
    grip.add(100 * (p.props[bow].location - point(rig, p, rig.points.at("bow_grip"))).norm());
    const Vec3 c = p.props[violin].rotation.conjugate() * (point(rig, p, rig.points.at("violin_grip")) - p.props[violin].location);
    crook.add(100 * std::hypot(c.x(), c.z()));
    // Around the neck: the thumb's tip on its bass (G, −x) side, the crook on the other, both within 5 cm of its axis.
    const Vec3 t = p.props[violin].rotation.conjugate() * (keypoint(rig, p, fingertip(1, 0)) - p.props[violin].location);
    around += t.x() < 0 && c.x() > 0 && std::hypot(t.x(), t.z()) < 0.05 && std::hypot(c.x(), c.z()) < 0.05;
  }
  int on_string = 0, bowing = 0, within = 0, first = 0, first_within = 0;
  for (size_t i = 0; i < in.notes.size(); ++i) {
    const PlayedNote& n = in.notes[i];
    const int k = violin_string_of(n.pitch), semis = n.pitch - kViolinOpen[k];
    double end = n.end;
    for (size_t j = i + 1; j < in.notes.size(); ++j)
      if (in.notes[j].start > n.start + 0.02) {
        end = std::min(end, in.notes[j].start);
        break;
      }
    const int f0 = static_cast<int>(std::lround(n.start * in.fps)), f1 = static_cast<int>(std::lround(end * in.fps));
    if (f0 < 0 || f1 >= static_cast<int>(in.poses.size())) continue;
    for (int f = f0; f <= f1; ++f, ++bowing)
      on_string += std::fabs(strings.string_of_tilt(bow_tilt(rig, in.poses[f])) - k) <= 0.5;
    if (semis < 1 || semis > 19) continue;  // open strings need no finger
    const Pose& p = in.poses[(f0 + f1) / 2];
    const Vec3 at = prop_point(rig, p, violin, strings.at(k, ViolinStrings::stop_fraction(semis)));
    double best = 1e300;
    for (int j = 1; j < 5; ++j) best = std::min(best, (keypoint(rig, p, fingertip(1, j)) - at).norm());
    stop.add(100 * best);
    within += best <= kStopTolerance;
    if (semis <= 5) ++first, first_within += best <= kStopTolerance;
  }
  r.bow_grip_cm = grip.stat();
  r.left_crook_to_neck_cm = crook.stat();
  r.left_hand_around_neck = in.poses.empty() ? 0 : double(around) / in.poses.size();
  r.left_stop_cm = stop.stat();
  r.left_stop_within = stop.n ? double(within) / stop.n : 0;
  r.first_position_notes = first;
  r.first_position_within = first ? double(first_within) / first : 0;
  r.bow_on_note_string = bowing ? double(on_string) / bowing : 0;
}

void measure_violin(const ReportInput& in, SolveReport& r) {
  const rig::Rig& rig = *in.rig;
  const int violin = prop_index(rig, "violin"), bow = prop_index(rig, "bow");
  if (violin < 0 || bow < 0) throw InvalidInput(rig.path + ": a violin rig needs the props 'violin' and 'bow'");
  const rig::Prop& vp = rig.props[violin];
  const rig::Prop& bp = rig.props[bow];
  const Vec3 bridge = vp.points.at("bridge"), chin_rest = vp.points.at("chin_rest");
  Acc pitch, chin, contact, offset;
  int perpendicular = 0;
  std::vector<double> contact_of(in.poses.size());
  for (size_t f = 0; f < in.poses.size(); ++f) {
    const Pose& p = in.poses[f];
    const Vec3 vdir = p.props[violin].rotation * vp.axis, bdir = p.props[bow].rotation * bp.axis;
    pitch.add(std::asin(std::clamp(vdir.normalized().z(), -1.0, 1.0)) * kDeg);
    chin.add(100 * (prop_point(rig, p, violin, chin_rest) - jaw_point(rig, p)).norm());
    const Vec3 b = prop_point(rig, p, violin, bridge) - p.props[bow].location;
    contact_of[f] = b.dot(bdir.normalized());
    contact.add(100 * contact_of[f]);
    const double off = std::fabs(90 - std::acos(std::clamp(std::fabs(vdir.normalized().dot(bdir.normalized())), 0.0, 1.0)) * kDeg);
    offset.add(off);
    if (off <= 10) ++perpendicular;
  }
  r.violin_pitch_deg = pitch.stat();
  r.chin_gap_cm = chin.stat();
  r.bow_contact_cm = contact.stat();
  r.bow_string_offset_deg = offset.stat();
  r.bow_within_10deg = offset.n ? double(perpendicular) / offset.n : 0;
  // Strokes: from each onset to the next (or the note's end), as the truth reverses the bow on every onset.
  double bow_length = 0;
  for (const auto& [name, pt] : bp.points) bow_length = std::max(bow_length, pt.norm());
  Acc ratio;
  std::vector<double> ratios;
  for (size_t i = 0; i < in.notes.size() && i < in.truth_bow_travel.size(); ++i) {
    const double end = std::min(in.notes[i].end, i + 1 < in.notes.size() ? in.notes[i + 1].start : in.notes[i].end);
    const int f0 = static_cast<int>(std::lround(in.notes[i].start * in.fps)), f1 = static_cast<int>(std::lround(end * in.fps));
    if (f0 < 0 || f1 >= static_cast<int>(in.poses.size()) || f1 - f0 < 2 || !(in.truth_bow_travel[i] > 0.02)) continue;
    double lo = 1e300, hi = -1e300;
    for (int f = f0; f <= f1; ++f) lo = std::min(lo, contact_of[f]), hi = std::max(hi, contact_of[f]);
    const double v = (hi - lo) / bow_length / in.truth_bow_travel[i];
    ratio.add(v);
    ratios.push_back(v);
  }
  measure_violin_contact(in, r);
  r.strokes = ratio.n;
  r.bow_travel_ratio = ratio.stat();
  if (!ratios.empty()) {
    std::nth_element(ratios.begin(), ratios.begin() + ratios.size() / 2, ratios.end());
    r.bow_travel_ratio_median = ratios[ratios.size() / 2];
  }
}

}  // namespace

std::vector<double> truth_bow_travel(const std::vector<float>& k, double fps, const std::vector<PlayedNote>& notes,
                                     double bow_px) {
  const int frames = static_cast<int>(k.size() / 100);
  std::vector<double> out(notes.size(), 0);
  for (size_t i = 0; i < notes.size(); ++i) {
    const double end = std::min(notes[i].end, i + 1 < notes.size() ? notes[i + 1].start : notes[i].end);
    const int f0 = static_cast<int>(std::lround(notes[i].start * fps)), f1 = static_cast<int>(std::lround(end * fps));
    if (f0 < 0 || f1 >= frames || f1 <= f0) continue;
    out[i] = std::hypot(k[100 * f1 + 8] - k[100 * f0 + 8], k[100 * f1 + 9] - k[100 * f0 + 9]) / bow_px;
  }
  return out;
}

double image_hand_within_white_key(const std::vector<float>& k, double fps, const std::vector<PlayedNote>& notes) {
  const int frames = static_cast<int>(k.size() / 100);
  const double white_px = kPianoPxPerSemitone * 12 / 7;
  int n = 0, within = 0;
  for (const PlayedNote& note : notes) {
    const int f = static_cast<int>(std::lround(note.start * fps));
    if (f < 0 || f >= frames) continue;
    const double u = kPianoMiddleCu - kPianoPxPerSemitone * (note.pitch - 60);
    double best = 1e300;
    for (int j = 0; j < 5; ++j) best = std::min(best, std::fabs(k[100 * f + 2 * fingertip(note.hand, j)] - u));
    ++n;
    if (best <= white_px) ++within;
  }
  return n ? double(within) / n : -1;
}

SolveReport measure_solve(const ReportInput& in) {
  if (!in.rig) throw InvalidInput("measure_solve: no rig");
  const rig::Rig& rig = *in.rig;
  SolveReport r;
  r.instrument = rig.instrument;
  r.frames = static_cast<int>(in.poses.size());
  r.fps = in.fps;
  std::map<std::string, int> popped;
  for (size_t f = 1; f < in.poses.size(); ++f) {
    std::string joint;
    const double m = largest_move(rig, in.poses[f - 1], in.poses[f], joint);
    r.max_jump_cm = std::max(r.max_jump_cm, 100 * m);
    if (m > kPopMetres) ++r.pop_frames, ++popped[joint];
  }
  std::vector<std::pair<int, std::string>> order;
  for (const auto& [name, n] : popped) order.emplace_back(-n, name);
  std::sort(order.begin(), order.end());
  for (size_t i = 0; i < order.size() && i < 5; ++i)
    r.pop_joints += (i ? ", " : "") + order[i].second + " ×" + std::to_string(-order[i].first);
  Acc elbow[2];
  int locked = 0;
  for (const Pose& p : in.poses)
    for (int s = 0; s < 2; ++s) {
      const double a = elbow_angle(rig, p, s);
      elbow[s].add(a);
      if (a > 160) ++locked;
    }
  for (int s = 0; s < 2; ++s) r.elbow_deg[s] = elbow[s].stat();
  r.locked_elbow_share = in.poses.empty() ? 0 : locked / (2.0 * in.poses.size());
  if (rig.instrument == "piano" && rig.keyboard) measure_piano(in, r);
  if (rig.instrument == "violin") measure_violin(in, r);
  return r;
}

namespace {
std::string stat_json(const Stat& s) {
  char b[160];
  std::snprintf(b, sizeof b, "{\"mean\": %.3f, \"min\": %.3f, \"max\": %.3f, \"count\": %d}", s.mean, s.min, s.max, s.count);
  return b;
}
std::string stat_text(const Stat& s, const char* unit) {
  char b[160];
  std::snprintf(b, sizeof b, "mean %.2f%s, min %.2f, max %.2f (n = %d)", s.mean, unit, s.min, s.max, s.count);
  return b;
}
}  // namespace

std::string report_json(const SolveReport& r) {
  char b[512];
  std::string j = "{\n  \"instrument\": \"" + r.instrument + "\",\n";
  std::snprintf(b, sizeof b, "  \"frames\": %d,\n  \"fps\": %.3f,\n  \"pop_frames\": %d,\n  \"max_jump_cm\": %.3f,\n",
                r.frames, r.fps, r.pop_frames, r.max_jump_cm);
  j += b;
  j += "  \"pop_joints\": \"" + r.pop_joints + "\",\n";
  j += "  \"held_hands\": " + std::to_string(r.held_hands) + ",\n";
  j += "  \"elbow_deg_right\": " + stat_json(r.elbow_deg[0]) + ",\n  \"elbow_deg_left\": " + stat_json(r.elbow_deg[1]) + ",\n";
  std::snprintf(b, sizeof b, "  \"locked_elbow_share\": %.4f", r.locked_elbow_share);
  j += b;
  if (r.instrument == "piano") {
    j += ",\n  \"penetration_cm\": " + stat_json(r.penetration_cm);
    std::snprintf(b, sizeof b,
                  ",\n  \"penetration_beyond_travel_share\": %.4f,\n  \"key_travel_cm\": %.2f,\n  \"onsets\": %d,\n"
                  "  \"hand_within_white_key\": %.4f,\n  \"hand_to_note_cm\": ",
                  r.penetration_share, r.key_travel_cm, r.onsets, r.hand_within_white_key);
    j += b + stat_json(r.hand_to_note_cm);
    std::snprintf(b, sizeof b, ",\n  \"image_within_white_key\": %.4f", r.image_within_white_key);
    j += b;
    j += ",\n  \"played_depth_cm\": " + stat_json(r.played_depth_cm);
    std::snprintf(b, sizeof b, ",\n  \"played_pressed_share\": %.4f", r.played_pressed_share);
    j += b;
  } else {
    j += ",\n  \"violin_pitch_deg\": " + stat_json(r.violin_pitch_deg) + ",\n  \"chin_gap_cm\": " + stat_json(r.chin_gap_cm) +
         ",\n  \"bow_contact_cm\": " + stat_json(r.bow_contact_cm) + ",\n  \"bow_travel_ratio\": " + stat_json(r.bow_travel_ratio);
    std::snprintf(b, sizeof b, ",\n  \"strokes\": %d,\n  \"bow_travel_ratio_median\": %.4f,\n  \"bow_within_10deg\": %.4f",
                  r.strokes, r.bow_travel_ratio_median, r.bow_within_10deg);
    j += b;
    j += ",\n  \"bow_string_offset_deg\": " + stat_json(r.bow_string_offset_deg);
    j += ",\n  \"bow_grip_cm\": " + stat_json(r.bow_grip_cm) + ",\n  \"left_stop_cm\": " + stat_json(r.left_stop_cm) +
         ",\n  \"left_crook_to_neck_cm\": " + stat_json(r.left_crook_to_neck_cm);
    std::snprintf(b, sizeof b,
                  ",\n  \"bow_on_note_string\": %.4f,\n  \"left_stop_within\": %.4f,\n  \"first_position_notes\": %d,\n"
                  "  \"first_position_within\": %.4f,\n  \"left_hand_around_neck\": %.4f",
                  r.bow_on_note_string, r.left_stop_within, r.first_position_notes, r.first_position_within,
                  r.left_hand_around_neck);
    j += b;
  }
  return j + "\n}\n";
}

std::string report_markdown(const SolveReport& r, const std::string& title) {
  char b[512];
  std::string m = "### " + title + "\n\n| measure | value | target (true keypoints) |\n|---|---|---|\n";
  std::snprintf(b, sizeof b, "| pops (frames with a joint > 10 cm in one frame) | %d of %d (largest move %.1f cm) | 0 |\n",
                r.pop_frames, r.frames, r.max_jump_cm);
  m += b;
  std::snprintf(b, sizeof b, "| hands held from the previous frame (their solve jumped, their 2D did not) | %lld | — |\n",
                static_cast<long long>(r.held_hands));
  m += b;
  if (!r.pop_joints.empty()) m += "| the joints that popped most | " + r.pop_joints + " | — |\n";
  m += "| elbow angle right (180° = straight) | " + stat_text(r.elbow_deg[0], "°") + " | bent |\n";
  m += "| elbow angle left | " + stat_text(r.elbow_deg[1], "°") + " | bent |\n";
  std::snprintf(b, sizeof b, "| elbows over 160° | %.1f %% of arm frames | — |\n", 100 * r.locked_elbow_share);
  m += b;
  if (r.instrument == "piano") {
    m += "| fingertip depth below the top of the key under it | " + stat_text(r.penetration_cm, " cm") + " | ≤ key travel |\n";
    std::snprintf(b, sizeof b, "| fingertips deeper than the key travel (%.1f cm) | %.1f %% | 0 %% |\n", r.key_travel_cm,
                  100 * r.penetration_share);
    m += b;
    std::snprintf(b, sizeof b, "| onsets with the playing hand within one white key | %.1f %% of %d | ≥ 90 %% |\n",
                  100 * r.hand_within_white_key, r.onsets);
    m += b;
    m += "| nearest fingertip of the playing hand to the key (x) | " + stat_text(r.hand_to_note_cm, " cm") + " | ≤ 2.35 cm |\n";
    m += "| that fingertip's depth into its key at the onset | " + stat_text(r.played_depth_cm, " cm") + " | pressed |\n";
    std::snprintf(b, sizeof b, "| onsets with that fingertip pressed ≥ %.1f cm into the key | %.1f %% | all |\n", kPressedCm,
                  100 * r.played_pressed_share);
    m += b;
    if (r.image_within_white_key >= 0) {
      std::snprintf(b, sizeof b, "| the same in the 2D keypoints themselves (image frame) | %.1f %% | — |\n", 100 * r.image_within_white_key);
      m += b;
    }
  } else {
    m += "| violin long axis above horizontal | " + stat_text(r.violin_pitch_deg, "°") + " | near level |\n";
    m += "| chin rest to jaw | " + stat_text(r.chin_gap_cm, " cm") + " | contact |\n";
    m += "| bow contact point from the frog | " + stat_text(r.bow_contact_cm, " cm") + " | most of the bow |\n";
    std::snprintf(b, sizeof b, "| bow travel per stroke / truth's (median) | %.2f over %d strokes | ≥ 0.8 |\n",
                  r.bow_travel_ratio_median, r.strokes);
    m += b;
    m += "| bow angle off perpendicular to the strings | " + stat_text(r.bow_string_offset_deg, "°") + " | ≤ 10° |\n";
    std::snprintf(b, sizeof b, "| frames with the bow within 10° of perpendicular | %.1f %% | all |\n", 100 * r.bow_within_10deg);
    m += b;
    std::snprintf(b, sizeof b, "| notes' frames with the bow on the note's string | %.1f %% | all |\n", 100 * r.bow_on_note_string);
    m += b;
    m += "| bow's frog to the right hand's grip | " + stat_text(r.bow_grip_cm, " cm") + " | held (0) |\n";
    m += "| nearest left fingertip to the note's stop (mid-note) | " + stat_text(r.left_stop_cm, " cm") + " | on it |\n";
    std::snprintf(b, sizeof b,
                  "| stopped notes with a fingertip within %.1f cm of the stop | %.1f %% (first position: %.1f %% of %d) | all |\n",
                  100 * kStopTolerance, 100 * r.left_stop_within, 100 * r.first_position_within, r.first_position_notes);
    m += b;
    m += "| left hand's crook to the neck's axis | " + stat_text(r.left_crook_to_neck_cm, " cm") + " | around it (≈ 2 cm) |\n";
    std::snprintf(b, sizeof b, "| frames with the left thumb and crook on either side of the neck | %.1f %% | all |\n",
                  100 * r.left_hand_around_neck);
    m += b;
  }
  return m + "\n";
}

}  // namespace a2b::ik
