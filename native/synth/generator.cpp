#include "synth/generator.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <string>

#include "common/splitmix64.h"

namespace a2b::synth {

uint64_t Rng::next() { return splitmix64(state_); }

double Rng::uniform() { return double(next() >> 11) * (1.0 / 9007199254740992.0); }

int Rng::integer(int lo, int hi) { return lo + static_cast<int>(next() % uint64_t(hi - lo + 1)); }

double Rng::normal() {
  const double u = std::max(uniform(), 1e-300), v = uniform();
  return std::sqrt(-2 * std::log(u)) * std::cos(2 * M_PI * v);
}

namespace {

constexpr int kMajor[7] = {0, 2, 4, 5, 7, 9, 11};
constexpr int kMinor[7] = {0, 2, 3, 5, 7, 8, 11};  // harmonic minor

struct Key {
  int tonic = 0;  // pitch class
  bool minor = false;
  // Pitch of scale degree `d` (any integer) counted from the tonic in octave 4 (C4 = 60).
  int pitch(int d) const {
    const int oct = (d >= 0 ? d / 7 : (d - 6) / 7);
    const int deg = d - oct * 7;
    return 60 + tonic + 12 * oct + (minor ? kMinor : kMajor)[deg];
  }
  // Scale degree nearest to a pitch (at or below).
  int degree(int p) const {
    int d = (p - 60 - tonic) * 7 / 12 - 2;
    while (pitch(d + 1) <= p) ++d;
    while (pitch(d) > p) --d;
    return d;
  }
};

struct Phrase {
  double t0 = 0;           // seconds
  double beat0 = 0, beat1 = 0;  // seconds per beat at the start and the end
  double beats = 8;
  double v0 = 64, v1 = 64; // velocity at the start and the end
  bool subito = false;
  // Seconds at beat b (tempo changing linearly per beat).
  double time(double b) const {
    const double slope = (beat1 - beat0) / beats;
    return t0 + beat0 * b + 0.5 * slope * b * b;
  }
  double velocity(double b, double arch) const {
    const double f = b / beats;
    double v = v0 + (v1 - v0) * f + arch * std::sin(M_PI * f);
    if (subito && f > 0.5) v = v1;
    return v;
  }
};

struct Writer {
  Score& score;
  Rng& rng;
  const Phrase& ph;
  double arch;
  double legato = 0.9;
  int lo = 21, hi = 108;
  void note(double beat, double len, int pitch, int hand, double accent = 0, double vibrato = 0) {
    if (beat >= ph.beats - 1e-9) return;
    len = std::min(len, ph.beats - beat);
    pitch = std::clamp(pitch, lo, hi);
    Note n;
    n.start = ph.time(beat);
    n.end = std::max(n.start + 0.03, ph.time(beat + len * legato));
    n.pitch = pitch;
    const double v = ph.velocity(beat, arch) + accent + 4 * rng.normal();
    n.velocity = std::clamp(static_cast<int>(std::lround(v)), 15, 127);
    n.hand = hand;
    n.vibrato = vibrato;
    score.notes.push_back(n);
  }
};

enum Texture { kScale, kArpeggio, kChords, kMelody, kRun, kRepeated, kRest, kTextures };

// One hand's part over a phrase; `centre` is the register (a pitch) it stays near.
void write_part(Writer& w, const Key& key, int texture, int hand, int& centre, bool violin, bool double_stops) {
  Rng& rng = w.rng;
  const double beats = w.ph.beats;
  int d = key.degree(centre);
  switch (texture) {
    case kScale: {
      const double step = rng.chance(0.5) ? 0.5 : 0.25;
      int dir = rng.chance(0.5) ? 1 : -1;
      for (double b = 0; b < beats; b += step) {
        w.note(b, step, key.pitch(d), hand, std::fmod(b, 1.0) < 1e-9 ? 6 : 0);
        d += dir;
        if (key.pitch(d) > w.hi - 2 || key.pitch(d) < w.lo + 2 || rng.chance(0.08)) dir = -dir;
      }
      break;
    }
    case kArpeggio: {
      const double step = rng.chance(0.5) ? 0.5 : 0.25;
      const int root = d - ((d % 7) + 7) % 7 + rng.integer(0, 6);
      const int span = violin ? 2 : rng.integer(2, 4);  // chord tones up before turning
      int i = 0, dir = 1;
      for (double b = 0; b < beats; b += step) {
        w.note(b, step, key.pitch(root + 2 * i), hand, std::fmod(b, 1.0) < 1e-9 ? 6 : 0);
        i += dir;
        if (i >= 3 * span || i <= 0) dir = -dir;
      }
      d = root + 2 * i;
      break;
    }
    case kChords: {
      const double len = rng.chance(0.5) ? 1 : 2;
      for (double b = 0; b < beats; b += len) {
        const int root = d + rng.integer(-2, 2);
        if (violin) {  // double stop: the note and a third or sixth below, else one long note
          const bool two = double_stops && rng.chance(0.5);
          w.note(b, len, key.pitch(root), hand, 0, rng.chance(0.8) ? rng.uniform(0.3, 1) : 0);
          if (two) w.note(b, len, key.pitch(root - (rng.chance(0.5) ? 2 : 5)), hand, 0, 0);
        } else {
          const int n = rng.integer(2, 4);
          for (int k = 0; k < n; ++k) w.note(b, len, key.pitch(root + 2 * k), hand, 4);
        }
        d = root;
      }
      break;
    }
    case kMelody: {
      double b = 0;
      while (b < beats) {
        static const double lens[] = {0.5, 1, 1, 1.5, 2, 0.5, 3};
        const double len = lens[rng.integer(0, 6)];
        // Long violin notes mostly with vibrato, some senza vibrato.
        const double vib = violin && len >= 1 && rng.chance(0.75) ? rng.uniform(0.35, 1) : 0;
        w.note(b, len, key.pitch(d), hand, len >= 2 ? 4 : 0, vib);
        d += rng.integer(-3, 3);
        if (key.pitch(d) > w.hi - 2) d -= 4;
        if (key.pitch(d) < w.lo + 2) d += 4;
        b += len;
      }
      break;
    }
    case kRun: {
      const double step = rng.chance(0.5) ? 0.25 : 0.125;
      int dir = key.pitch(d) > (w.lo + w.hi) / 2 ? -1 : 1;
      double b = 0;
      while (b < beats) {
        const int n = rng.integer(10, 16);
        for (int k = 0; k < n && b < beats; ++k, b += step) {
          w.note(b, step, key.pitch(d), hand);
          d += dir;
          if (key.pitch(d) > w.hi - 1 || key.pitch(d) < w.lo + 1) dir = -dir;
        }
        w.note(b, 1, key.pitch(d), hand, 8, violin ? 0.6 : 0);
        b += 1;
        dir = -dir;
      }
      break;
    }
    case kRepeated: {
      const double step = rng.chance(0.5) ? 0.5 : 0.25;
      for (double b = 0; b < beats; b += step) {
        if (std::fmod(b, 2.0) < 1e-9) d += rng.integer(-2, 2);
        w.note(b, step, key.pitch(d), hand, std::fmod(b, 1.0) < 1e-9 ? 8 : 0);
      }
      break;
    }
    default: {  // rest, with one short figure to come in
      w.note(beats - 1, 1, key.pitch(d), hand, 0, violin ? 0.5 : 0);
      break;
    }
  }
  centre = std::clamp(key.pitch(d), w.lo + 3, w.hi - 3);
}

}  // namespace

Score generate_score(const GeneratorOptions& o) {
  Rng rng(o.seed);
  Score score;
  score.instrument = o.instrument;
  score.source = score.piece = "generator seed " + std::to_string(o.seed);
  const bool violin = o.instrument == Instrument::violin;
  Key key{rng.integer(0, 11), rng.chance(0.4)};
  double t = 0.25, spb = 60.0 / rng.uniform(70, 140), vel = rng.uniform(50, 95);
  int right = violin ? rng.integer(64, 80) : rng.integer(62, 84), left = rng.integer(36, 55);
  int phrase_no = 0;
  while (t < o.seconds) {
    Phrase ph;
    ph.t0 = t;
    if (rng.chance(0.6)) spb = 60.0 / std::clamp(60.0 / spb + 20 * rng.normal(), 56.0, 168.0);
    ph.beat0 = spb;
    const int shape = rng.integer(0, 5);  // 0 flat, 1 ritardando, 2 accelerando, else steady
    ph.beat1 = shape == 1 ? spb * rng.uniform(1.1, 1.4) : shape == 2 ? spb * rng.uniform(0.75, 0.9) : spb;
    ph.beats = rng.chance(0.5) ? 4 : 8;
    const int dyn = rng.integer(0, 4);  // crescendo, diminuendo, arch, flat, subito
    ph.v0 = vel;
    ph.v1 = dyn == 0 ? vel + rng.uniform(15, 35) : dyn == 1 ? vel - rng.uniform(15, 35)
          : dyn == 4 ? rng.uniform(30, 115) : vel + 6 * rng.normal();
    ph.v1 = std::clamp(ph.v1, 28.0, 120.0);
    ph.subito = dyn == 4;
    const double arch = dyn == 2 ? rng.uniform(10, 25) : 0;
    if (phrase_no > 0 && rng.chance(0.25)) key = Key{(key.tonic + (rng.chance(0.5) ? 7 : 5)) % 12, rng.chance(0.4)};
    // Occasional leaps to the ends of the range.
    if (rng.chance(0.12)) right = violin ? rng.integer(82, 96) : rng.integer(84, 102);
    if (!violin && rng.chance(0.12)) left = rng.integer(24, 40);
    if (violin && rng.chance(0.12)) right = rng.integer(56, 64);

    Writer rw{score, rng, ph, arch};
    rw.legato = violin ? rng.uniform(0.75, 0.98) : rng.uniform(0.6, 0.95);
    if (violin) rw.lo = 55, rw.hi = 100;
    else rw.lo = 50, rw.hi = 108;
    int tex = rng.integer(0, kTextures - 1);
    if (tex == kRest && rng.chance(0.5)) tex = kMelody;  // rests less often than the rest
    write_part(rw, key, tex, kRightHand, right, violin, o.double_stops);
    if (!violin) {
      Writer lw{score, rng, ph, arch};
      lw.legato = rng.uniform(0.6, 0.98);
      lw.lo = 21, lw.hi = 67;
      static const int left_textures[] = {kChords, kArpeggio, kChords, kScale, kRepeated, kRest, kMelody, kRun};
      int ltex = left_textures[rng.integer(0, 7)];
      write_part(lw, key, ltex, kLeftHand, left, false, false);
      if (right - left < 7) right = std::min(108, left + 12);
      // The sustain pedal in slow, chordal phrases.
      if ((ltex == kChords || ltex == kArpeggio) && rng.chance(0.5)) {
        for (double b = 0; b < ph.beats; b += 2) {
          score.controls.push_back({ph.time(b) + 0.02, 64, 127});
          score.controls.push_back({ph.time(b + 2) - 0.02, 64, 0});
        }
      }
    }
    vel = std::clamp(ph.v1 + 5 * rng.normal(), 35.0, 110.0);
    t = ph.time(ph.beats);
    if (rng.chance(0.15)) t += rng.uniform(0.3, 1.2);  // a breath between phrases
    ++phrase_no;
  }
  score.sort();
  return score;
}

}  // namespace a2b::synth
