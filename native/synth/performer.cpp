#include "synth/performer.h"

#include <algorithm>
#include <cmath>

#include "motion/bowing.h"
#include "synth/generator.h"

namespace a2b::synth {

namespace {

struct V {
  double x = 0, y = 0;
};
V operator+(V a, V b) { return {a.x + b.x, a.y + b.y}; }
V operator-(V a, V b) { return {a.x - b.x, a.y - b.y}; }
V operator*(double s, V a) { return {s * a.x, s * a.y}; }
double norm(V a) { return std::hypot(a.x, a.y); }
V unit(V a) {
  const double n = norm(a);
  return n > 1e-9 ? V{a.x / n, a.y / n} : V{0, 1};
}
V rot(V a, double r) { return {a.x * std::cos(r) - a.y * std::sin(r), a.x * std::sin(r) + a.y * std::cos(r)}; }
V perp(V a) { return {-a.y, a.x}; }
using motion::smoothstep01;  // one home, shared with the bow's planner

void set(float* p, int i, V v, double c) {
  p[3 * i] = static_cast<float>(v.x), p[3 * i + 1] = static_cast<float>(v.y), p[3 * i + 2] = static_cast<float>(c);
}

// A 21-point OpenPose hand: palm along `dir` from the wrist, the thumb on the
// `inward` side; press[f] > 0 pushes finger f's joints along dir (a key or a
// string going down), < 0 lifts it; curl shortens it (foreshortening).
void build_hand(std::array<float, 63>& out, V wrist, V dir, V inward, const double press[5], double curl, Rng& rng,
                double conf) {
  static const double lateral[5] = {0, 15, 5, -5, -15};
  static const double seg[5][3] = {{16, 14, 12}, {24, 15, 11}, {26, 16, 12}, {24, 15, 11}, {19, 12, 10}};
  auto c = [&] { return std::clamp(conf + 0.06 * rng.normal(), 0.2, 0.99); };
  set(out.data(), 0, wrist, c());
  for (int f = 0; f < 5; ++f) {
    V base, d = dir;
    if (f == 0) {
      base = wrist + 12 * dir + 16 * inward;
      d = unit(dir + 0.9 * inward);
    } else {
      base = wrist + 50 * dir + lateral[f] * inward;
    }
    set(out.data(), 1 + 4 * f, base, c());
    V p = base;
    for (int j = 0; j < 3; ++j) {
      p = p + (seg[f][j] * (1 - 0.35 * curl) + 3.5 * press[f]) * d;
      set(out.data(), 2 + 4 * f + j, p, c());
    }
  }
}

struct Group {
  double time = 0, pitch = 60, velocity = 64, end = 0;
  int count = 1;
};

// Onset groups (chords) of one hand.
std::vector<Group> groups_of(const Score& score, int hand) {
  std::vector<Group> g;
  for (const Note& n : score.notes) {
    if (n.hand != hand) continue;
    if (!g.empty() && std::abs(g.back().time - n.start) < 0.02) {
      Group& b = g.back();
      b.pitch = (b.pitch * b.count + n.pitch) / (b.count + 1);  // centre of the chord
      b.count += 1;
      b.velocity = std::max(b.velocity, double(n.velocity));
      b.end = std::max(b.end, n.end);
    } else {
      g.push_back({n.start, double(n.pitch), double(n.velocity), n.end, 1});
    }
  }
  return g;
}

// Position of a hand along the keyboard (in MIDI pitch units) and how far it
// is off the keys (0 playing, 1 resting).
struct HandTrack {
  std::vector<Group> g;
  std::vector<double> active_end;  // prefix max of group ends
  double neutral = 60;

  explicit HandTrack(std::vector<Group> groups, double rest) : g(std::move(groups)), neutral(rest) {
    double e = -1e9;
    for (const Group& x : g) active_end.push_back(e = std::max(e, x.end));
  }
  // Where the hand would be at t with no upcoming note, and its idleness.
  void held(double t, int prev, double& pitch, double& idle) const {
    if (prev < 0) {
      pitch = neutral, idle = 1;
      return;
    }
    const double w = smoothstep01((t - active_end[prev] - 0.6) / 0.6);
    pitch = g[prev].pitch + (neutral - g[prev].pitch) * w, idle = w;
  }
  void at(double t, double& pitch, double& idle) const {
    const int next = static_cast<int>(std::upper_bound(g.begin(), g.end(), t, [](double v, const Group& x) { return v < x.time; }) - g.begin());
    const int prev = next - 1;
    held(t, prev, pitch, idle);
    if (next < static_cast<int>(g.size())) {
      const double gap = prev >= 0 ? g[next].time - g[prev].time : 10;
      const double move = std::min(idle > 0.5 ? 0.35 : 0.15, 0.8 * gap);
      const double ts = g[next].time - move;
      if (t > ts) {
        double p0, i0;
        held(ts, prev, p0, i0);
        const double s = smoothstep01((t - ts) / move);
        pitch = p0 + (g[next].pitch - p0) * s, idle = i0 * (1 - s);
      }
    }
  }
  // Loudness envelope: the latest onsets' velocity, decaying over 0.4 s.
  double loudness(double t) const {
    double L = 0;
    int i = static_cast<int>(std::upper_bound(g.begin(), g.end(), t, [](double v, const Group& x) { return v < x.time; }) - g.begin()) - 1;
    for (int k = 0; k < 8 && i >= 0; ++k, --i) {
      const double tau = t - g[i].time;
      if (tau > 2.5) break;
      L = std::max(L, g[i].velocity / 127.0 * std::exp(-tau / 0.4) * std::min(1.0, tau / 0.03 + 0.2));
    }
    return L;
  }
  // The lift before a loud stroke, 0..1.
  double strike(double t) const {
    const int next = static_cast<int>(std::upper_bound(g.begin(), g.end(), t, [](double v, const Group& x) { return v < x.time; }) - g.begin());
    if (next >= static_cast<int>(g.size())) return 0;
    const double tau = t - g[next].time;  // < 0
    if (tau < -0.14) return 0;
    if (next > 0 && g[next].time - g[next - 1].time < 0.18) return 0;
    const double v = g[next].velocity / 127.0;
    return v * v * std::sin(M_PI * (tau + 0.14) / 0.14);
  }
};

// Press (> 0) or lift (< 0) of a finger by a note at `onset` … `end`, at t.
double press_of(double t, double onset, double end) {
  const double tau = t - onset;
  if (tau < -0.14 || t > end + 0.08) return 0;
  if (tau < -0.05) return -0.6 * std::sin(M_PI * (tau + 0.14) / 0.09);
  if (tau < 0) return (tau + 0.05) / 0.05;
  if (t <= end) return 1.0 - 0.25 * smoothstep01(tau / 0.2);
  return 0.75 * (1 - (t - end) / 0.08);
}

double keyx(double pitch) { return 960 - (pitch - 60) * 10.5; }

void fill_confidence_body(float* pose, Rng& rng, const bool* visible) {
  for (int i = 0; i < kBody25; ++i) {
    if (!visible[i]) {
      pose[3 * i] = pose[3 * i + 1] = pose[3 * i + 2] = 0;
      continue;
    }
    pose[3 * i + 2] = static_cast<float>(std::clamp(0.86 + 0.05 * rng.normal(), 0.3, 0.99));
  }
}

void head(float* pose, V nose, double tilt, Rng& rng) {
  set(pose, 0, nose, 0);
  set(pose, 15, nose + rot(V{-17, -15}, tilt), 0);  // right eye (image left)
  set(pose, 16, nose + rot(V{17, -15}, tilt), 0);
  set(pose, 17, nose + rot(V{-42, -4}, tilt), 0);   // right ear
  set(pose, 18, nose + rot(V{42, -4}, tilt), 0);
}

// The seated pianist in 3D, filmed from the front (orthographic): image u
// across, v down, and the depth d toward the keys, all in pixels of the
// keyboard's scale (kPxPerMetre: 10.5 px per semitone of 7/12 of a 2.35 cm
// white key). The body's proportions are those of rigs/pianist.json: the
// upper arm 29 cm and the forearm 26 cm; the wrists 25 cm below the
// shoulders and 38 cm in front of them at the keys, so the elbows bend (about
// 110°) and hang below and outside the shoulder–wrist line; the hands on the
// keys seen from the front: the knuckles just below the wrist, the curled
// fingers dropping to the key tops 6 cm below it (kTipDropPx).
constexpr double kPxPerMetre = 10.5 / (0.0235 * 7 / 12);
constexpr double kUpperArmPx = 0.29 * kPxPerMetre, kForearmPx = 0.26 * kPxPerMetre;
constexpr double kWristDropPx = 0.25 * kPxPerMetre, kWristDepthPx = 0.38 * kPxPerMetre;

struct V3 {
  double u = 0, d = 0, v = 0;
};
V3 operator+(V3 a, V3 b) { return {a.u + b.u, a.d + b.d, a.v + b.v}; }
V3 operator-(V3 a, V3 b) { return {a.u - b.u, a.d - b.d, a.v - b.v}; }
V3 operator*(double s, V3 a) { return {s * a.u, s * a.d, s * a.v}; }
double dot3(V3 a, V3 b) { return a.u * b.u + a.d * b.d + a.v * b.v; }
double norm3(V3 a) { return std::sqrt(dot3(a, a)); }

// The elbow of a two-bone arm from shoulder S to wrist W in 3D: on the circle
// of the elbows that reach W, the one furthest along `hang` (down and out).
V3 arm_elbow(V3 S, V3 W, double l1, double l2, V3 hang) {
  const V3 a = W - S;
  const double dist = std::clamp(norm3(a), std::abs(l1 - l2) + 1, l1 + l2 - 1e-3);
  const V3 n = (1 / std::max(norm3(a), 1e-9)) * a;
  const double along = (l1 * l1 - l2 * l2 + dist * dist) / (2 * dist);
  const double r = std::sqrt(std::max(0.0, l1 * l1 - along * along));
  V3 h = hang - dot3(hang, n) * n;
  return S + along * n + (r / std::max(norm3(h), 1e-9)) * h;
}

// The image of the elbow of an arm (bones l1, l2) from shoulder S to the
// wrist's image W, the wrist `depth` in front of the shoulder or less, as far
// as 97 % of the arm reaches. Solved in 3D, so the elbow moves continuously
// however the wrist passes the shoulder in the image (a 2D two-link elbow
// flips side when the wrist crosses in front of the shoulder).
V elbow_image(V S, V W, double depth, double l1, double l2, V3 hang) {
  const double lateral = W.x - S.x, drop = W.y - S.y, most = 0.97 * (l1 + l2);
  const double d = std::min(depth, std::sqrt(std::max(0.0, most * most - lateral * lateral - drop * drop)));
  const V3 E = arm_elbow({S.x, 0, S.y}, {W.x, d, W.y}, l1, l2, hang);
  return {E.u, E.v};
}

// A playing hand seen from the front (rig proportions, px): per finger
// (thumb … pinky) the knuckle's offset from the wrist (toward the thumb,
// down) and each bone's image offset (toward the thumb, down).
constexpr double kTipDropPx = 0.06 * kPxPerMetre;
constexpr double kKnuckle[5][2] = {{20, 5}, {26, 8}, {11, 9}, {-5, 9}, {-20, 8}};
constexpr double kBone[5][3][2] = {{{18, 13}, {11, 13}, {6, 15}},
                                   {{5, 18}, {2, 17}, {0, 17}},
                                   {{2, 20}, {0, 21}, {0, 18}},
                                   {{-1, 18}, {0, 17}, {0, 16}},
                                   {{-2, 15}, {0, 14}, {0, 14}}};

// The hand's 21 points: wrist W, `inward` (±1) the image direction of the
// thumb; the fingertips `tip_drop` below the wrist (on the key tops);
// press[f] > 0 pushes finger f's tip down by up to 5 px (into the key's
// 1 cm travel, 0.65 cm), < 0 lifts it; a finger with a target tip u (finite) bends
// sideways so that its tip is over that key, by `reach` (0 … 1).
void build_piano_hand(std::array<float, 63>& out, V wrist, double inward, double tip_drop, const double press[5],
                      const double tip_u[5], const double reach[5], Rng& rng, double conf) {
  auto c = [&] { return std::clamp(conf + 0.06 * rng.normal(), 0.2, 0.99); };
  set(out.data(), 0, wrist, c());
  // A wrist raised above its resting height pitches the hand down: the
  // knuckles take the rise, and the fingers keep their resting curl, which the
  // rig's fingers reach (curled further, the fingers' image outgrew the rig's).
  const double pitch_down = std::max(0.0, tip_drop - kTipDropPx);
  for (int f = 0; f < 5; ++f) {
    const V base = wrist + V{inward * kKnuckle[f][0], kKnuckle[f][1] + pitch_down};
    // Every fingertip is on the key tops, tip_drop below the wrist (the
    // longer fingers curl more): each bone's drop scaled to that.
    double bone_drop = 0;
    for (int j = 0; j < 3; ++j) bone_drop += kBone[f][j][1];
    const double curl = (tip_drop - pitch_down - kKnuckle[f][1]) / bone_drop;
    V tip = base;
    for (int j = 0; j < 3; ++j) tip = tip + V{inward * kBone[f][j][0], curl * kBone[f][j][1]};
    const double drop = press[f] > 0 ? 5 * press[f] : 10 * press[f];
    const double aside = std::isfinite(tip_u[f]) ? reach[f] * std::clamp(tip_u[f] - tip.x, -45.0, 45.0) : 0;
    set(out.data(), 1 + 4 * f, base, c());
    V p = base;
    for (int j = 0; j < 3; ++j) {
      p = p + V{inward * kBone[f][j][0] + aside / 3, curl * kBone[f][j][1] + drop / 3};  // the finger fans toward its key
      set(out.data(), 2 + 4 * f + j, p, c());
    }
  }
}

// The fingers that play the notes sounding (or about to) at t in hand h, the
// wrist at u = wrist_u: each onset group (a chord) takes, in pitch order,
// the fingers whose natural tips lie nearest its keys (the thumb toward the
// middle of the keyboard), so the finger that plays a note is over its key.
// Finger f's tip u with the wrist at u = wrist_u, before any press or reach.
double natural_tip_u(int f, double wrist_u, double inward) {
  double x = kKnuckle[f][0];
  for (int j = 0; j < 3; ++j) x += kBone[f][j][0];
  return wrist_u + inward * x;
}

void assign_fingers(const Score& score, int h, double t, double wrist_u, double inward, double press[5],
                    double tip_u[5], double reach[5]) {
  double natural[5];
  for (int f = 0; f < 5; ++f) {
    natural[f] = natural_tip_u(f, wrist_u, inward);
    press[f] = 0, tip_u[f] = NAN, reach[f] = 0;
  }
  const auto lo = std::lower_bound(score.notes.begin(), score.notes.end(), t - 8.0,
                                   [](const Note& n, double v) { return n.start < v; });
  std::vector<const Note*> group;
  auto settle = [&] {  // the group's fingers: the ordered choice of |group| of 5 nearest its keys
    if (group.empty()) return;
    const int n = std::min<int>(5, static_cast<int>(group.size()));
    std::sort(group.begin(), group.end(), [&](const Note* a, const Note* b) {
      return inward * keyx(a->pitch) > inward * keyx(b->pitch);  // the thumb's side first
    });
    int best_mask = 0;
    double best = 1e300;
    for (int mask = 0; mask < 32; ++mask) {
      if (__builtin_popcount(mask) != n) continue;
      double cost = 0;
      for (int f = 0, i = 0; f < 5; ++f)
        if (mask >> f & 1) cost += std::fabs(natural[f] - keyx(group[i++]->pitch));
      if (cost < best) best = cost, best_mask = mask;
    }
    for (int f = 0, i = 0; f < 5; ++f) {
      if (!(best_mask >> f & 1)) continue;
      const Note& note = *group[i++];
      const double v = press_of(t, note.start, note.end);
      const double tau = t - note.start;
      // Over the key from 0.14 s before the onset (eased in) until the lift after the note's end.
      const double w = smoothstep01((tau + 0.14) / 0.1) * (1 - smoothstep01((t - note.end) / 0.08));
      if (w > reach[f] || v > press[f]) tip_u[f] = keyx(note.pitch);
      reach[f] = std::max(reach[f], w);
      if (v > 0) press[f] = std::max(press[f], v);
      else if (v < 0 && press[f] <= 0) press[f] = std::min(press[f], v);
    }
    group.clear();
  };
  for (auto it = lo; it != score.notes.end() && it->start <= t + 0.15; ++it) {
    if (it->hand != h || t - it->start < -0.14 || t > it->end + 0.08) continue;
    if (!group.empty() && std::abs(group.front()->start - it->start) >= 0.02) settle();
    group.push_back(&*it);
  }
  settle();
}

Person pianist_frame(const Score& score, const HandTrack hands[2], double t, double sway_phase, double sway_period,
                     Rng& rng) {
  Person p;
  double pitch[2], idle[2], L[2], strike[2];
  for (int h = 0; h < 2; ++h) {
    hands[h].at(t, pitch[h], idle[h]);
    L[h] = hands[h].loudness(t);
    strike[h] = hands[h].strike(t);
  }
  const double loud = std::max(L[0], L[1]);
  const double lean = 0.3 * (keyx(0.5 * (pitch[0] + pitch[1])) - 960);
  const double sway = 7 * std::sin(2 * M_PI * t / sway_period + sway_phase);
  const V neck{960 + lean + sway, 432 + 8 * loud};
  const V rsh{neck.x - 148, 442 - 0.05 * lean}, lsh{neck.x + 148, 442 + 0.05 * lean};
  const double tilt = 0.0015 * lean + 0.02 * std::sin(2 * M_PI * t / (0.5 * sway_period) + 1.3 * sway_phase);
  const V nose = neck + V{0.2 * lean + 0.5 * sway, -100 + 14 * loud};
  float* pose = p.pose.data();
  head(pose, nose, tilt, rng);
  set(pose, 1, neck, 0), set(pose, 2, rsh, 0), set(pose, 5, lsh, 0);

  for (int h = 0; h < 2; ++h) {
    // The thumb toward the middle of the keyboard: image right for the right hand.
    const double inward = h == kRightHand ? 1 : -1;
    // The wrist rises with loudness while the fingertips stay on the keys
    // (the fingers reach further down); before a loud stroke and at rest the
    // whole hand rises.
    const double loud_lift = 28 * L[h], lift = loud_lift + 16 * strike[h] + 45 * idle[h];
    // The wrist over the hand's keys: its fingertips' span (thumb … pinky) centred on the hand's pitch.
    const V wrist{keyx(pitch[h]) - inward * 16, 442 + kWristDropPx - lift};
    double press[5], tip_u[5], reach[5];
    assign_fingers(score, h, t, wrist.x, inward, press, tip_u, reach);
    const V S = h == kRightHand ? rsh : lsh;
    // The hands play at the keys' depth, nearer the fronts when the key is far to the side.
    const V E = elbow_image(S, wrist, kWristDepthPx, kUpperArmPx, kForearmPx, {-inward * 0.35, -0.15, 1});
    set(pose, h == kRightHand ? 3 : 6, E, 0);
    set(pose, h == kRightHand ? 4 : 7, wrist, 0);
    build_piano_hand(h == kRightHand ? p.right : p.left, wrist, inward, kTipDropPx + loud_lift, press, tip_u, reach,
                     rng, 0.75);
  }
  static const bool visible[kBody25] = {1, 1, 1, 1, 1, 1, 1, 1, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 0, 0, 0, 0, 0, 0};
  fill_confidence_body(pose, rng, visible);
  return p;
}

// The violinist stands as rigs/violinist.json does, seen from the front: the
// shoulders' 34 cm drawn 280 px apart, so the arms are the rig's 29 and 26 cm;
// the chin rest about 10 cm in front of the shoulders.
constexpr double kViolinPxPerMetre = 280 / 0.34;
constexpr double kViolinUpperArmPx = 0.29 * kViolinPxPerMetre, kViolinForearmPx = 0.26 * kViolinPxPerMetre;
constexpr double kViolinTailDepthPx = 0.10 * kViolinPxPerMetre;

// Violin strings G3, D4, A4, E5.
constexpr int kOpen[4] = {55, 62, 69, 76};
int string_of(int pitch) {
  int s = 0;
  for (int k = 0; k < 4; ++k)
    if (kOpen[k] <= pitch) s = k;
  return s;
}

// A note's stroke: its bow (motion/bowing.h) and what the left hand and the
// bow's string need.
struct Stroke : motion::BowStroke {
  double string = 0;                    // string index (fractional for double stops)
  int pitch = 60, low_pitch = 60;       // top note (the left hand's) and the lowest
  double vibrato = 0;
};

std::vector<Stroke> plan_bow(const Score& score) {
  std::vector<Stroke> st;
  for (const Note& n : score.notes) {
    if (!st.empty() && std::abs(st.back().start - n.start) < 0.02) {  // double stop
      Stroke& b = st.back();
      b.low_pitch = std::min(b.low_pitch, n.pitch);
      b.pitch = std::max(b.pitch, n.pitch);
      b.end = std::max(b.end, n.end);
      b.vibrato = std::max(b.vibrato, n.vibrato);
      b.string = 0.5 * (string_of(b.low_pitch) + string_of(b.pitch));
      if (string_of(b.low_pitch) == string_of(b.pitch)) b.low_pitch = b.pitch;
      continue;
    }
    Stroke s;
    s.start = n.start, s.end = n.end, s.velocity = n.velocity, s.pitch = s.low_pitch = n.pitch;
    s.string = string_of(n.pitch), s.vibrato = n.vibrato, s.slurred = n.slurred;
    st.push_back(s);
  }
  for (size_t i = 0; i < st.size(); ++i) st[i].next = i + 1 < st.size() ? st[i + 1].start : st[i].end + 1;
  motion::distribute_bow(st);
  return st;
}

Person violinist_frame(const std::vector<Stroke>& st, double t, double phase, double period, Rng& rng) {
  Person p;
  float* pose = p.pose.data();
  const int next = static_cast<int>(std::upper_bound(st.begin(), st.end(), t, [](double v, const Stroke& s) { return v < s.start; }) - st.begin());
  const int cur = next - 1;
  const double rest = motion::bow_rest(st, cur, t);
  // Loudness envelope of the bowed sound: sustained while the note sounds.
  double loud = 0;
  if (cur >= 0) {
    const Stroke& s = st[cur];
    loud = s.velocity / 127.0 * (t <= s.end ? 1.0 : std::exp(-(t - s.end) / 0.2));
  }
  const double calm = 1 - 0.8 * rest;  // waiting, the player hardly sways
  const double theta = calm * 0.05 * std::sin(2 * M_PI * t / period + phase) + 0.03 * loud;
  const double swayx = calm * 10 * std::sin(2 * M_PI * t / (1.3 * period) + 2 * phase);
  const V neck{960 + swayx, 400 + 4 * loud};
  const V rsh = neck + V{-140, 12}, lsh = neck + V{140, 8};
  // The violin as the rig holds it (ik/violin.h) seen from the front: the
  // chin rest under the jaw, 82 px above the left shoulder, the long axis
  // level (its image rising a little with the rig's 45° turn), the strings
  // from the bridge to the nut over 51 % of its image length.
  const V tail = lsh + V{-88, -82};
  const V axis = unit(rot(V{300, -20}, theta));
  const double len = 374;
  const V bridge = tail + 0.29 * len * axis, nut = tail + 0.80 * len * axis;
  const V nose = neck + rot(V{28, -92}, 0.8 * theta);
  head(pose, nose, 0.25 + theta, rng);
  set(pose, 1, neck, 0), set(pose, 2, rsh, 0), set(pose, 5, lsh, 0);

  // Left hand: the stop of the current note, moving to the next one in the last 80 ms.
  auto stop_fraction = [&](int pitch) { return 1 - std::pow(2.0, -(pitch - kOpen[string_of(pitch)]) / 12.0); };
  double frac = 0.1, vib = 0;
  int n_semis = 2;
  if (cur >= 0 || next < static_cast<int>(st.size())) {
    const Stroke& a = st[cur >= 0 ? cur : next];
    frac = stop_fraction(a.pitch);
    n_semis = a.pitch - kOpen[string_of(a.pitch)];
    if (next < static_cast<int>(st.size()) && cur >= 0) {
      const double ts = st[next].start - std::min(0.08, 0.5 * (st[next].start - a.start));
      if (t > ts) frac += (stop_fraction(st[next].pitch) - frac) * smoothstep01((t - ts) / (st[next].start - ts));
    }
    if (cur >= 0 && t <= a.end) {
      const double tau = t - a.start;
      vib = a.vibrato * smoothstep01((tau - 0.12) / 0.15) * std::sin(2 * M_PI * 5.5 * tau);
    }
  }
  frac += (0.11 - frac) * rest;  // at rest: back in first position
  vib *= 1 - rest;
  const V stop = nut - frac * 0.51 * len * axis;
  const V lwrist = stop + rot(V{18, 44}, theta) + 5 * vib * axis;
  // The neck points 45° forward (ik/violin.h): along it the depth grows as the image's width does.
  const double ldepth = kViolinTailDepthPx + (lwrist.x - tail.x);
  const V lelbow = elbow_image(lsh, lwrist, ldepth, kViolinUpperArmPx, kViolinForearmPx, {-0.5, 0, 1});
  set(pose, 6, lelbow, 0), set(pose, 7, lwrist, 0);
  double lpress[5] = {0, 0, 0, 0, 0};
  if (cur >= 0 && n_semis > 0) {
    const int f = 1 + ((n_semis - 1) % 7) / 2;
    lpress[std::clamp(f, 1, 4)] = (1 - rest) * press_of(t, st[cur].start, st[cur].end);
  }
  const V ldir = unit(stop - lwrist);
  V lin = perp(ldir);
  if (lin.x > 0) lin = -1 * lin;  // thumb toward the body
  build_hand(p.left, lwrist, ldir, lin, lpress, 0.6, rng, 0.7);

  // Bow.
  double s = 0.3, string = 2, lift = 0;
  if (cur >= 0) {
    const Stroke& a = st[cur];
    s = motion::bow_position(st, cur, t);
    string = a.string;
    if (t > a.end && a.next - a.end > 0.2) lift = smoothstep01((t - a.end) / 0.15) * smoothstep01((a.next - t) / 0.1);
    if (next < static_cast<int>(st.size())) {  // string crossing before the next onset
      const double ts = st[next].start - 0.06;
      if (t > ts) string += (st[next].string - string) * smoothstep01((t - ts) / 0.06);
    }
  } else if (next < static_cast<int>(st.size())) {
    s = st[next].s0, string = st[next].string, lift = 1;
  }
  // At rest the bow is off the string, held at its middle above the D and A strings.
  s += (0.5 - s) * rest, string += (1.5 - string) * rest, lift = std::max(lift, rest);
  const double angle = violin_bow_image_angle(string);  // (ik/violin.h)
  const V w = rot(V{-std::cos(angle), std::sin(angle)}, theta);
  // The bow plays between the bridge and the fingerboard, nearer the bridge when loud.
  const V contact = bridge + (6 + 14 * (1 - loud)) * axis;
  // The frog at s of the bow's image length from the string; the wrist where
  // the rig's bow grip puts it from the frog (up and toward the player's right).
  const V frog = contact + s * kViolinBowPx * w + V{0, -10 * lift - 30 * rest};
  const V rwrist = frog + rot(V{-64, -61}, theta);
  // The bow, square to the strings, points 45° forward to the player's right:
  // the frog is as far in front of the bridge as it is to its side. The elbow
  // hangs down and out, further out (higher) for the lower strings, the arm's
  // plane following the bow.
  const double rdepth = kViolinTailDepthPx + (bridge.x - tail.x) + (contact.x - frog.x);
  const V relbow = elbow_image(rsh, rwrist, rdepth, kViolinUpperArmPx, kViolinForearmPx,
                               {-(1.0 + 0.8 * (1 - string / 3)), -0.3, 1});
  set(pose, 3, relbow, 0), set(pose, 4, rwrist, 0);
  double rpress[5] = {0, 0, 0, 0, 0};
  const V rdir = unit(rot(unit(contact - rwrist), 1.0));
  V rin = perp(rdir);
  if (rin.x < 0) rin = -1 * rin;
  build_hand(p.right, rwrist, rdir, rin, rpress, 0.7, rng, 0.72);

  // Standing: hips and knees in the frame, ankles and feet below it.
  const V mid{neck.x + 0.4 * swayx, 770};
  set(pose, 8, mid, 0), set(pose, 9, mid + V{-68, 0}, 0), set(pose, 12, mid + V{68, 0}, 0);
  set(pose, 10, mid + V{-60, 250}, 0), set(pose, 13, mid + V{60, 250}, 0);
  static const bool visible[kBody25] = {1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 0, 1, 1, 0, 1, 1, 1, 1, 0, 0, 0, 0, 0, 0};
  fill_confidence_body(pose, rng, visible);
  return p;
}

void transform(Person& p, const std::array<double, 4>& cam, double cx, double cy) {
  const double s = cam[0], c = std::cos(cam[1]), sn = std::sin(cam[1]);
  auto apply = [&](float* v, int n) {
    for (int i = 0; i < n; ++i) {
      if (v[3 * i + 2] <= 0) continue;
      const double x = v[3 * i] - cx, y = v[3 * i + 1] - cy;
      v[3 * i] = static_cast<float>(s * (c * x - sn * y) + cx + cam[2]);
      v[3 * i + 1] = static_cast<float>(s * (sn * x + c * y) + cy + cam[3]);
    }
  };
  apply(p.pose.data(), kBody25), apply(p.right.data(), kHandPoints), apply(p.left.data(), kHandPoints);
}

}  // namespace

Performance perform(const Score& score, const PerformerOptions& o) {
  Rng rng(o.seed);
  Performance perf;
  perf.instrument = score.instrument;
  perf.fps = o.fps, perf.width = o.width, perf.height = o.height;
  const double phase = rng.uniform(0, 2 * M_PI), period = rng.uniform(3.5, 6.5);
  if (o.camera_variation)
    perf.camera = {rng.uniform(0.85, 1.15), rng.uniform(-3, 3) * M_PI / 180, rng.uniform(-80, 80), rng.uniform(-80, 80)};
  const int64_t frames = static_cast<int64_t>(std::floor((score.duration() + o.tail_seconds) * o.fps)) + 1;
  perf.frames.resize(frames);
  if (score.instrument == Instrument::piano) {
    const HandTrack hands[2] = {HandTrack(groups_of(score, kRightHand), 74), HandTrack(groups_of(score, kLeftHand), 46)};
    for (int64_t k = 0; k < frames; ++k) perf.frames[k].push_back(pianist_frame(score, hands, k / o.fps, phase, period, rng));
  } else {
    const std::vector<Stroke> st = plan_bow(score);
    for (int64_t k = 0; k < frames; ++k) perf.frames[k].push_back(violinist_frame(st, k / o.fps, phase, period, rng));
  }
  const bool identity = perf.camera == std::array<double, 4>{1, 0, 0, 0};
  if (!identity)
    for (auto& f : perf.frames)
      for (Person& p : f) transform(p, perf.camera, o.width / 2.0, o.height / 2.0);
  return perf;
}

void person_to_keypoints(const Person& person, float* xy, float* c) {
  for (int i = 0; i < 8; ++i)
    xy[2 * i] = person.pose[3 * i], xy[2 * i + 1] = person.pose[3 * i + 1], c[i] = person.pose[3 * i + 2];
  for (int i = 0; i < kHandPoints; ++i) {
    xy[2 * (8 + i)] = person.right[3 * i], xy[2 * (8 + i) + 1] = person.right[3 * i + 1], c[8 + i] = person.right[3 * i + 2];
    xy[2 * (29 + i)] = person.left[3 * i], xy[2 * (29 + i) + 1] = person.left[3 * i + 1], c[29 + i] = person.left[3 * i + 2];
  }
}

void corrupt(Performance& perf, const CorruptionOptions& o) {
  Rng rng(o.seed);
  const int64_t n = static_cast<int64_t>(perf.frames.size());
  auto jitter = [&](float* v, int count, double sd) {
    for (int i = 0; i < count; ++i)
      if (v[3 * i + 2] > 0) v[3 * i] += static_cast<float>(sd * rng.normal()), v[3 * i + 1] += static_cast<float>(sd * rng.normal());
  };
  auto move = [&](Person p, double dx, double dy, double scale) {
    auto f = [&](float* v, int count) {
      for (int i = 0; i < count; ++i)
        if (v[3 * i + 2] > 0) {
          v[3 * i] = static_cast<float>(960 + (v[3 * i] - 960) * scale + dx);
          v[3 * i + 1] = static_cast<float>(540 + (v[3 * i + 1] - 540) * scale + dy);
        }
    };
    f(p.pose.data(), kBody25), f(p.right.data(), kHandPoints), f(p.left.data(), kHandPoints);
    return p;
  };
  int64_t run_left = 0;
  int run_hand = 0;
  for (int64_t k = 0; k < n; ++k) {
    auto& people = perf.frames[k];
    if (people.empty()) continue;
    Person& me = people[0];
    if (o.jitter_px > 0) {
      jitter(me.pose.data(), kBody25, o.jitter_px), jitter(me.right.data(), kHandPoints, o.jitter_px);
      jitter(me.left.data(), kHandPoints, o.jitter_px);
    }
    if (run_left == 0 && o.missing_hand_rate > 0 && rng.chance(o.missing_hand_rate / 14.5))
      run_left = rng.integer(5, 24), run_hand = rng.integer(0, 1);
    if (run_left > 0) {
      (run_hand ? me.left : me.right).fill(0.f);
      --run_left;
    }
    if (o.low_confidence_rate > 0 && rng.chance(o.low_confidence_rate))
      for (auto* h : {&me.right, &me.left})
        for (int i = 0; i < kHandPoints; ++i)
          if ((*h)[3 * i + 2] > 0) (*h)[3 * i + 2] = static_cast<float>(rng.uniform(0.02, 0.08));
    if (o.wrong_person_rate > 0 && rng.chance(o.wrong_person_rate)) {
      Person other = move(me, rng.chance(0.5) ? -620 : 620, rng.uniform(-60, 120), rng.uniform(0.6, 0.8));
      jitter(other.pose.data(), kBody25, 12);
      people = {other};
      continue;
    }
    if (o.extra_person_rate > 0 && rng.chance(o.extra_person_rate)) {
      Person other = move(me, rng.chance(0.5) ? -650 : 650, rng.uniform(0, 80), 0.75);
      jitter(other.right.data(), kHandPoints, 20);
      if (rng.chance(0.5)) people.insert(people.begin(), other);
      else people.push_back(other);
    }
  }
}

}  // namespace a2b::synth
