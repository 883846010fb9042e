// Accompaniment figures over a score's harmony (arrangement.h).
#include "synth/arrangement.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <vector>

#include "common/error.h"

namespace a2b::synth {
namespace {

constexpr Figure kFigures[] = {Figure::alberti, Figure::broken, Figure::stride, Figure::waltz, Figure::block};

// The pulse each figure is played in: Alberti and broken chords run faster
// than the beat, stride and waltz basses leap on it.
double pulse_seconds(Figure f) {
  switch (f) {
    case Figure::alberti: return 0.14;
    case Figure::broken: return 0.2;
    default: return 0.3;
  }
}

// `pitch` moved by octaves to the first one at or above `low`.
int at_or_above(int pitch, int low) {
  while (pitch < low) pitch += 12;
  while (pitch - 12 >= low) pitch -= 12;
  return pitch;
}

struct Span {
  double start = 0, end = 0;
  int bass = 48, velocity = 64;
  std::vector<int> tones;  // above the bass, within an octave, rising
};

// The left hand's harmonic spans (arrangement.h).
std::vector<Span> harmony(const Score& s) {
  std::vector<const Note*> left;
  std::vector<double> starts;
  for (const Note& n : s.notes)
    if (n.hand == kLeftHand) left.push_back(&n), starts.push_back(n.start);
  std::sort(starts.begin(), starts.end());  // a Score built by hand need not be sorted
  std::vector<double> onsets;
  for (double t : starts)
    if (onsets.empty() || t - onsets.back() >= kMinHarmonySeconds) onsets.push_back(t);
  std::vector<Span> out;
  for (size_t i = 0; i < onsets.size(); ++i) {
    Span sp;
    sp.start = onsets[i];
    const double next = i + 1 < onsets.size() ? onsets[i + 1] : 1e300;
    double sounding = sp.start, velocity = 0;
    int count = 0;
    for (const Note* n : left)
      if (n->start >= sp.start && n->start < next) sounding = std::max(sounding, n->end), velocity += n->velocity, ++count;
    sp.end = std::min(next, sounding);
    sp.velocity = count ? static_cast<int>(std::lround(velocity / count)) : 64;
    const double half = sp.start + 0.5 * (sp.end - sp.start);
    sp.bass = 200;
    std::set<int> classes;
    for (const Note& n : s.notes)
      if (n.start < half && n.end > sp.start) {
        classes.insert(n.pitch % 12);
        if (n.hand == kLeftHand) sp.bass = std::min(sp.bass, n.pitch);
      }
    if (sp.bass == 200 || sp.end - sp.start <= 0) continue;
    for (int interval = 1; interval < 12; ++interval)
      if (classes.count((sp.bass + interval) % 12)) sp.tones.push_back(sp.bass + interval);
    if (sp.tones.empty()) sp.tones = {sp.bass + 7};  // a bare bass: its fifth
    if (sp.tones.size() == 1) sp.tones.push_back(sp.bass + 12);
    out.push_back(sp);
  }
  return out;
}

// The pitches struck on pulse `i` of a span.
std::vector<int> pulse(const Span& sp, Figure f, int i) {
  const std::vector<int>& t = sp.tones;
  const int low_bass = sp.bass - 12 >= 28 ? sp.bass - 12 : sp.bass;  // an octave down, not below E1
  auto chord_from = [&](int low) {
    std::vector<int> c;
    for (int p : t) c.push_back(at_or_above(p, low));
    return c;
  };
  switch (f) {
    case Figure::alberti: {
      const int seq[4] = {sp.bass, t.back(), t.front(), t.back()};
      return {seq[i % 4]};
    }
    case Figure::broken: {
      std::vector<int> up = {sp.bass};
      for (int octave : {0, 12})
        for (int p : t) up.push_back(p + octave);
      up.push_back(sp.bass + 24);
      // Up and back down without repeating the turning notes.
      const int n = static_cast<int>(up.size()), period = 2 * n - 2, k = i % period;
      return {up[k < n ? k : period - k]};
    }
    case Figure::stride: return i % 2 == 0 ? std::vector<int>{low_bass} : chord_from(48);
    case Figure::waltz: return i % 3 == 0 ? std::vector<int>{low_bass} : chord_from(50);
    case Figure::block: {
      std::vector<int> c = {sp.bass};
      c.insert(c.end(), t.begin(), t.end());
      return c;
    }
  }
  return {sp.bass};
}

}  // namespace

Figure parse_figure(const std::string& name) {
  for (Figure f : kFigures)
    if (name == figure_name(f)) return f;
  std::string list;
  for (const std::string& f : figure_names()) list += (list.empty() ? "" : ", ") + f;
  throw InvalidInput("figure '" + name + "' is not one of " + list);
}

const char* figure_name(Figure figure) {
  switch (figure) {
    case Figure::alberti: return "alberti";
    case Figure::broken: return "broken";
    case Figure::stride: return "stride";
    case Figure::waltz: return "waltz";
    case Figure::block: return "block";
  }
  return "alberti";
}

std::vector<std::string> figure_names() {
  std::vector<std::string> out;
  for (Figure f : kFigures) out.push_back(figure_name(f));
  return out;
}

Score arranged(const Score& score, Figure figure) {
  if (score.instrument != Instrument::piano)
    throw InvalidInput(score.source + ": an accompaniment figure is for a piano score's left hand");
  const std::vector<Span> spans = harmony(score);
  if (spans.empty()) throw InvalidInput(score.source + ": no left-hand note to take the harmony from");
  Score out = score;
  out.notes.clear();
  const Note* written_left = nullptr;  // where the figure's notes go in a MIDI file: the left hand's first note's track
  for (const Note& n : score.notes)
    if (n.hand != kLeftHand) out.notes.push_back(n);
    else if (!written_left) written_left = &n;
  const double length = pulse_seconds(figure);
  for (const Span& sp : spans) {
    const double d = sp.end - sp.start;
    const int pulses = std::max(1, static_cast<int>(std::lround(d / length)));
    for (int i = 0; i < pulses; ++i) {
      std::set<int> struck;
      for (int p : pulse(sp, figure, i)) struck.insert(into_range(p, Instrument::piano));
      for (int p : struck) {
        Note n;
        n.start = sp.start + d * i / pulses;
        n.end = n.start + 0.9 * d / pulses;
        n.pitch = p;
        const bool bass = p == *struck.begin();
        n.velocity = std::clamp(static_cast<int>(std::lround(sp.velocity * (bass ? kBassVelocity : kChordVelocity))), 1, 127);
        n.hand = kLeftHand;
        n.channel = written_left->channel, n.track = written_left->track;
        out.notes.push_back(n);
      }
    }
  }
  out.sort();
  out.source += std::string(", left hand arranged: ") + figure_name(figure);
  return out;
}

}  // namespace a2b::synth
