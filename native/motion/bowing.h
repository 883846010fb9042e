// Bowing: where along the bow a violinist plays, from the notes' times alone.
// The synthetic violinist bows its scores so (synth/performer.cpp), and a bake
// of a violin recording plans its bow so from the sound's onsets
// (pipeline.cpp): which way a bow travels is not in the sound (a down-bow and
// an up-bow sound alike), so a model trained by least squares on both averages
// them, and its bow hardly moves. The plan draws each note's bow the way the
// synthetic violinist does: alternating, down-bow after a silence, a louder and
// longer note drawing more bow.
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

namespace a2b::motion {

// One bow stroke: a note, or one of the notes a slur plays in one bow.
struct BowStroke {
  double start = 0, end = 0, next = 0;  // onset, end of the sound, next onset (s)
  double velocity = 64;                 // 0–127: a louder stroke draws more bow
  bool slurred = false;                 // in the previous stroke's bow
  double s0 = 0.5, s1 = 0.5;            // bow position (0 frog … 1 tip) at start and end
};

// After a silence of kRetakeGap or more the player lifts the bow and starts
// again down-bow (a retake), as violinists begin phrases.
constexpr double kRetakeGap = 0.25;
// The fastest a bow is drawn, in bow lengths per second (about 1.1 m/s).
constexpr double kMaxBowSpeed = 1.5;

// 3x² − 2x³ of x clamped to [0, 1]: the ease of the bow planner and of the
// synthetic performers (synth/performer.cpp).
inline double smoothstep01(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * (3 - 2 * x);
}

// Bow distribution, s0 and s1 of every stroke (S: a BowStroke or a type
// derived from it): a bow (one note, or the notes of a slur) goes toward where
// a bow of its length centred on the middle of the bow would end, so the bow
// stays near its middle; the notes of a slur share it by their durations, without a
// change of direction between them; the first bow and every bow after a
// retake gap are down-bows (toward the tip).
template <class S>
void distribute_bow(std::vector<S>& st) {
  double pos = 0;  // set by the first bow, a retake
  int dir = 1;
  auto duration = [](const BowStroke& s) { return std::max(0.03, std::min(s.end, s.next) - s.start); };
  for (size_t first = 0, last; first < st.size(); first = last) {
    last = first + 1;
    while (last < st.size() && st[last].slurred) ++last;
    double total = 0, travel = 0;
    for (size_t i = first; i < last; ++i) total += duration(st[i]), travel += (0.3 + 0.9 * st[i].velocity / 127) * duration(st[i]);
    const double half = 0.5 * std::clamp(travel, 0.04, 0.85);
    if (first == 0 || st[first].start - st[first - 1].end >= kRetakeGap) dir = 1, pos = 0.5 - half;
    // Toward the end a bow of its length centred on the middle would reach,
    // but no faster than kMaxBowSpeed, and at least half its own length on
    // (a short bow after a long one does not fly back to the middle).
    const double fastest = kMaxBowSpeed * total;
    const double along = std::clamp(dir * (0.5 + dir * half - pos), std::min(half, fastest), fastest);
    const double end = std::clamp(pos + dir * along, 0.05, 0.95);
    double done = 0;
    for (size_t i = first; i < last; ++i) {
      st[i].s0 = pos + (end - pos) * done / total;
      done += duration(st[i]);
      st[i].s1 = i + 1 == last ? end : pos + (end - pos) * done / total;
    }
    pos = end;
    dir = -dir;
  }
}

// The bow position at t during stroke `cur` (next = cur + 1): from s0 to s1
// over the note (a little eased), and between the note's end and the next
// onset, the bow lifted for a retake, back to where the next bow starts.
template <class S>
double bow_position(const std::vector<S>& st, int cur, double t) {
  const BowStroke& a = st[cur];
  const double dur = std::max(0.03, std::min(a.end, a.next) - a.start);
  const double x = std::clamp((t - a.start) / dur, 0.0, 1.0);
  double s = a.s0 + (a.s1 - a.s0) * (0.7 * x + 0.3 * smoothstep01(x));
  const size_t next = static_cast<size_t>(cur) + 1;
  if (t > a.end && next < st.size() && st[next].s0 != a.s1)
    s += (st[next].s0 - a.s1) * smoothstep01((t - a.end) / std::max(0.05, st[next].start - a.end));
  return s;
}

// How far the violinist is from playing at t, 0..1, between strokes cur and
// next = cur + 1 (either may be out of range): fully at rest from 1.2 s after a
// note's end (easing in from 0.6 s) until 0.6 s before the next onset (easing
// out by 0.1 s before it).
template <class S>
double bow_rest(const std::vector<S>& st, int cur, double t) {
  double r = 1;
  const int next = cur + 1;
  if (cur >= 0) r = std::min(r, smoothstep01((t - st[cur].end - 0.6) / 0.6));
  if (next < static_cast<int>(st.size())) r = std::min(r, smoothstep01((st[next].start - t - 0.1) / 0.5));
  return r;
}

// The strokes a recording's sound gives, one per onset, from its onset
// strength and loudness per step (e.g. the semitone feature set's last two
// columns: `flux[i * stride]`, `loudness[i * stride]`, steps at frame_rate Hz).
// An onset is a peak of the onset strength above its local median plus its
// median absolute deviation (over ±0.5 s) and above a fifth of its 99th
// percentile (the strong onsets' level), the stronger of two closer than 62 ms,
// while the recording sounds (loudness above 30 % of the way from its 5th to
// its 95th percentile); a sounding stretch that begins without one begins with
// one. A stroke's sound ends where the recording stops sounding (after the
// onset's note begins to sound: the onset strength leads it); an onset whose
// note sounds for less than 62 ms is dropped; a stroke's velocity is its
// loudest step on that scale. A recording whose loudness hardly varies
// (under 2 natural-log units between those percentiles: noise, silence) gives
// no stroke. The strokes' bow is distributed (distribute_bow).
std::vector<BowStroke> strokes_from_sound(const float* flux, const float* loudness, int64_t steps, int stride,
                                          double frame_rate);

// The bow position (0 frog … 1 tip) at each of `steps` steps at frame_rate Hz:
// bow_position during each stroke, easing to the middle of the bow (0.5) while
// the player rests (bow_rest); 0.5 throughout without strokes.
std::vector<float> bow_positions(const std::vector<BowStroke>& strokes, int64_t steps, double frame_rate);

}  // namespace a2b::motion
