#include "synth/interpretation.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace a2b::synth {
namespace {

// Performance time of score time s: ∫_0^s du / speed(u), tabulated every
// 10 ms of score time and interpolated.
class TimeWarp {
 public:
  TimeWarp(const Interpretation& how, double span) : step_(0.01) {
    const int n = static_cast<int>(std::ceil(std::max(span, 0.0) / step_)) + 2;
    table_.resize(n);
    table_[0] = 0;
    for (int i = 1; i < n; ++i) {
      const double mid = (i - 0.5) * step_;  // the midpoint rule
      table_[i] = table_[i - 1] + step_ / speed(how, mid);
    }
  }
  double operator()(double s) const {
    if (s <= 0) return s / table_slope_at_zero();
    const double x = s / step_;
    const size_t i = std::min(static_cast<size_t>(x), table_.size() - 2);
    return table_[i] + (x - i) * (table_[i + 1] - table_[i]);
  }

 private:
  static double speed(const Interpretation& how, double s) {
    return how.tempo * (1 + how.rubato * std::sin(2 * M_PI * s / how.rubato_period + how.rubato_phase));
  }
  double table_slope_at_zero() const { return step_ / table_[1]; }
  double step_;
  std::vector<double> table_;
};

// Slurs in score time: for each note, whether it is slurred to its hand's
// previous onset. A hand's onsets (a chord is one) are walked in order; an
// onset joins the group of the one before when that one's notes last until
// 0.1 s before it and the group has fewer than `slur` onsets.
std::vector<bool> slurred_notes(const Score& score, int slur) {
  std::vector<bool> out(score.notes.size(), false);
  if (slur < 2) return out;
  for (int hand : {kRightHand, kLeftHand}) {
    double onset = -INFINITY, end = -INFINITY;  // the hand's latest onset and its notes' end
    int in_group = 0;
    for (size_t i = 0; i < score.notes.size(); ++i) {
      const Note& n = score.notes[i];
      if (n.hand != hand) continue;
      if (n.start - onset > 0.02) {  // a new onset
        const bool joins = n.start - end <= 0.1 && in_group < slur;
        in_group = joins ? in_group + 1 : 1;
        onset = n.start, end = n.end;
      } else {
        end = std::max(end, n.end);
      }
      out[i] = in_group > 1;
    }
  }
  return out;
}

}  // namespace

Interpretation Interpretation::random(Rng& rng) {
  Interpretation h;
  h.tempo = rng.uniform(0.8, 1.25);
  h.rubato = rng.uniform(0, 0.12), h.rubato_period = rng.uniform(4, 12), h.rubato_phase = rng.uniform(0, 2 * M_PI);
  h.loudness = rng.uniform(0.7, 1.25);
  h.swell = rng.uniform(0, 0.3), h.swell_period = rng.uniform(6, 20), h.swell_phase = rng.uniform(0, 2 * M_PI);
  const double a = rng.uniform();
  h.articulation = a < 0.5 ? Articulation::written : a < 0.75 ? Articulation::staccato : Articulation::legato;
  h.staccato = rng.uniform(0.3, 0.6);
  const double slurs = rng.uniform();
  h.slur = h.articulation == Articulation::staccato || slurs < 0.5 ? 0 : std::min(4, 2 + static_cast<int>(6 * (slurs - 0.5)));
  return h;
}

Score interpret(const Score& score, const Interpretation& how) {
  Score out = score;
  const double span = std::max(score.duration(), score.controls.empty() ? 0.0 : score.controls.back().time);
  const TimeWarp warp(how, span);
  // Articulation in score time, from the written onsets of the same hand.
  std::vector<double> next_onset(score.notes.size(), INFINITY);
  for (size_t i = 0; i < score.notes.size(); ++i)
    for (size_t j = i + 1; j < score.notes.size(); ++j)
      if (score.notes[j].hand == score.notes[i].hand && score.notes[j].start > score.notes[i].start) {
        next_onset[i] = score.notes[j].start;
        break;
      }
  const double overlap = score.instrument == Instrument::piano ? 0.03 : 0.0;
  const std::vector<bool> slurred = how.articulation == Articulation::staccato ? std::vector<bool>(score.notes.size(), false)
                                                                               : slurred_notes(score, how.slur);
  // A note is held into the next onset (legato) when that onset is slurred to it.
  std::vector<bool> slurred_on(score.notes.size(), false);
  for (size_t i = 0; i < score.notes.size(); ++i)
    for (size_t j = i + 1; j < score.notes.size() && score.notes[j].start <= next_onset[i]; ++j)
      if (score.notes[j].hand == score.notes[i].hand && score.notes[j].start == next_onset[i] && slurred[j]) slurred_on[i] = true;
  for (size_t i = 0; i < out.notes.size(); ++i) {
    Note& n = out.notes[i];
    n.slurred = slurred[i];
    double end = n.end;
    if (how.articulation == Articulation::staccato) end = n.start + std::max(0.06, (n.end - n.start) * how.staccato);
    const bool legato = how.articulation == Articulation::legato || slurred_on[i];
    if (legato && std::isfinite(next_onset[i])) end = std::max(n.end, next_onset[i] + overlap);
    const double swell = 1 + how.swell * std::sin(2 * M_PI * n.start / how.swell_period + how.swell_phase);
    n.velocity = std::clamp(static_cast<int>(std::lround(n.velocity * how.loudness * swell)), 1, 127);
    n.end = warp(end);
    n.start = warp(n.start);
    if (n.end <= n.start) n.end = n.start + 0.02;
  }
  for (Control& c : out.controls) c.time = warp(c.time);
  out.sort();
  return out;
}

}  // namespace a2b::synth
