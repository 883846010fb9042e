#include "eval/inputs.h"

#include <cmath>

#include "synth/generator.h"

namespace a2b::eval {

namespace {

constexpr double kRate = 44100;

std::vector<float> white(size_t n, synth::Rng& rng) {
  std::vector<float> x(n);
  for (float& v : x) v = static_cast<float>(0.1 * rng.normal());
  return x;
}

// Voss–McCartney: row k is redrawn every 2^k samples; their sum has a 1/f spectrum.
std::vector<float> pink(size_t n, synth::Rng& rng) {
  constexpr int kRows = 16;
  double rows[kRows] = {0}, sum = 0;
  std::vector<float> x(n);
  for (size_t i = 0; i < n; ++i) {
    for (int k = 0; k < kRows; ++k)
      if (i % (size_t(1) << k) == 0) sum -= rows[k], rows[k] = rng.normal(), sum += rows[k];
    x[i] = static_cast<float>(0.03 * (sum + rng.normal()));
  }
  return x;
}

std::vector<float> brown(size_t n, synth::Rng& rng) {
  std::vector<float> x(n);
  double y = 0;
  for (size_t i = 0; i < n; ++i) y = 0.999 * y + 0.02 * rng.normal(), x[i] = static_cast<float>(y);
  return x;
}

std::vector<float> sweep(size_t n) {
  std::vector<float> x(n);
  const double f0 = 40, f1 = 8000, T = n / kRate, k = std::log(f1 / f0);
  for (size_t i = 0; i < n; ++i) {
    const double t = i / kRate;
    x[i] = static_cast<float>(0.3 * std::sin(2 * M_PI * f0 * T / k * (std::exp(t / T * k) - 1)));
  }
  return x;
}

// Eighth notes at 120 bpm: kick on 1 and 3 (and the "and" of 3), snare on 2 and 4, hi-hat on every eighth.
std::vector<float> drums(size_t n, synth::Rng& rng) {
  std::vector<float> x(n, 0.f);
  const size_t eighth = static_cast<size_t>(kRate * 0.25);
  for (size_t start = 0, k = 0; start < n; start += eighth, ++k) {
    const int beat = static_cast<int>(k % 8);
    const bool kick = beat == 0 || beat == 4 || beat == 5, snare = beat == 2 || beat == 6;
    for (size_t i = 0; i < eighth && start + i < n; ++i) {
      const double t = i / kRate;
      double v = 0.15 * std::exp(-t / 0.02) * rng.normal();  // hi-hat
      if (kick) v += 0.8 * std::exp(-t / 0.12) * std::sin(2 * M_PI * (50 * t + 60 * 0.03 * (1 - std::exp(-t / 0.03))));
      if (snare) v += std::exp(-t / 0.08) * (0.5 * rng.normal() + 0.3 * std::sin(2 * M_PI * 190 * t));
      x[start + i] += static_cast<float>(0.5 * v);
    }
  }
  return x;
}

}  // namespace

std::vector<UntrainedInput> untrained_inputs(double seconds, uint64_t seed) {
  const size_t n = static_cast<size_t>(seconds * kRate);
  synth::Rng rng(seed);
  std::vector<UntrainedInput> out;
  out.push_back({"white noise", white(n, rng), true});
  out.push_back({"pink noise", pink(n, rng), true});
  out.push_back({"brown noise", brown(n, rng), true});
  out.push_back({"tone sweep 40 Hz - 8 kHz", sweep(n), false});
  out.push_back({"drum loop 120 bpm", drums(n, rng), false});
  out.push_back({"silence", std::vector<float>(n, 0.f), false});
  return out;
}

}  // namespace a2b::eval
