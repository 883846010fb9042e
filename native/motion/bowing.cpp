// Bowing from the sound (see bowing.h).
#include "motion/bowing.h"

#include <cmath>

namespace a2b::motion {
namespace {

constexpr double kBaselineSeconds = 0.5;  // the onset strength's local median over ± this
constexpr double kMinOnsetGap = 0.062;    // s between two onsets at least
constexpr double kSoundingShare = 0.3;    // sounding: this far from the loudness's 5th to its 95th percentile
constexpr double kMinContrast = 2.0;      // natural-log units of power between those percentiles, at least
constexpr double kOnsetFloor = 0.2;       // an onset's strength is at least this share of its 99th percentile

double percentile(std::vector<double> v, double q) {
  const size_t k = static_cast<size_t>(std::clamp(q, 0.0, 1.0) * (v.size() - 1));
  std::nth_element(v.begin(), v.begin() + k, v.end());
  return v[k];
}

}  // namespace

std::vector<BowStroke> strokes_from_sound(const float* flux, const float* loudness, int64_t steps, int stride,
                                          double frame_rate) {
  std::vector<BowStroke> st;
  if (steps < 3) return st;
  std::vector<double> f(steps), l(steps);
  for (int64_t i = 0; i < steps; ++i) f[i] = flux[i * stride], l[i] = loudness[i * stride];
  const double lo = percentile(l, 0.05), hi = percentile(l, 0.95);
  if (!(hi - lo >= kMinContrast)) return st;
  const double sounding_level = lo + kSoundingShare * (hi - lo);
  const double floor = kOnsetFloor * percentile(f, 0.99);
  auto sounding = [&](int64_t i) { return l[i] > sounding_level; };

  const int64_t half = std::max<int64_t>(1, std::lround(kBaselineSeconds * frame_rate));
  const int64_t gap = std::max<int64_t>(1, std::lround(kMinOnsetGap * frame_rate));
  std::vector<int64_t> onsets;
  bool last_starts = false;  // the last onset begins a sounding stretch (it stays)
  std::vector<double> window;
  for (int64_t i = 1; i + 1 < steps; ++i) {
    const bool peak = f[i] >= f[i - 1] && f[i] >= f[i + 1];
    const bool starts = sounding(i) && !sounding(i - 1);
    if (!peak && !starts) continue;
    bool sounds_soon = false;  // an onset's note sounds within the next 62 ms
    for (int64_t j = i; j < std::min(steps, i + gap) && !sounds_soon; ++j) sounds_soon = sounding(j);
    if (!sounds_soon) continue;
    if (!starts) {
      window.assign(f.begin() + std::max<int64_t>(0, i - half), f.begin() + std::min(steps, i + half));
      const double median = percentile(window, 0.5);
      for (double& w : window) w = std::fabs(w - median);
      if (f[i] <= std::max(floor, median + percentile(window, 0.5) + 0.02)) continue;
    }
    // Of two onsets closer than the gap, the stronger one.
    if (!onsets.empty() && i - onsets.back() < gap) {
      if (starts || last_starts || f[i] <= f[onsets.back()]) continue;
      onsets.pop_back();
    }
    onsets.push_back(i);
    last_starts = starts;
  }
  // Each onset's note: where it begins to sound (the onset strength leads
  // the loudness a little) until it stops, before the next onset. An onset
  // whose note sounds for less than the gap is not a note (a release's click).
  struct Heard {
    int64_t onset, end;
  };
  std::vector<Heard> notes;
  for (size_t k = 0; k < onsets.size(); ++k) {
    const int64_t a = onsets[k], b = k + 1 < onsets.size() ? onsets[k + 1] : steps;
    int64_t begin = a;
    while (begin < std::min(b, a + gap) && !sounding(begin)) ++begin;
    int64_t end = begin;
    while (end < b && sounding(end)) ++end;
    if (end - begin >= gap) notes.push_back({a, end});
  }
  for (size_t k = 0; k < notes.size(); ++k) {
    double loudest = l[notes[k].onset];
    for (int64_t i = notes[k].onset; i < notes[k].end; ++i) loudest = std::max(loudest, l[i]);
    BowStroke s;
    s.start = notes[k].onset / frame_rate;
    s.end = notes[k].end / frame_rate;
    s.next = k + 1 < notes.size() ? notes[k + 1].onset / frame_rate : s.end + 1;
    s.velocity = 127 * std::clamp((loudest - lo) / (hi - lo), 0.0, 1.0);
    st.push_back(s);
  }
  distribute_bow(st);
  return st;
}

std::vector<float> bow_positions(const std::vector<BowStroke>& strokes, int64_t steps, double frame_rate) {
  std::vector<float> out(static_cast<size_t>(std::max<int64_t>(0, steps)), 0.5f);
  int cur = -1;
  for (int64_t i = 0; i < steps; ++i) {
    const double t = i / frame_rate;
    while (cur + 1 < static_cast<int>(strokes.size()) && strokes[cur + 1].start <= t) ++cur;
    double s = cur >= 0 ? bow_position(strokes, cur, t) : (strokes.empty() ? 0.5 : strokes[0].s0);
    s += (0.5 - s) * bow_rest(strokes, cur, t);
    out[i] = static_cast<float>(s);
  }
  return out;
}

}  // namespace a2b::motion
