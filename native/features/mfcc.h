// MFCC-28 at 96 Hz, paper §3.2 and DESIGN.md "Features": Kaldi's MFCC recipe
// with num_ceps = 14 and use_energy (c0 replaced by the raw log energy), then
// deltas by regression over ±2 frames:
//   [logE, c1..c13, ΔlogE, Δc1..Δc13].
// Frame t is centred at t / frame_rate seconds, computed from the exact
// fractional hop (459.375 samples at 44.1 kHz) for every t, so that frame
// times never drift; its window starts at round(t·hop − (N−1)/2). Samples
// beyond either end are mirrored, as Kaldi does with snip_edges = false.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "features/fft.h"

namespace a2b {

struct MfccOptions {
  double sample_rate = 44100;       // Hz; audio is resampled to this first
  double frame_rate = 96;           // frames per second (paper: 4 × 24 fps video)
  double window_seconds = 1.0 / 24; // Hamming window: floor(44100 / 24) = 1837 samples
  int fft_size = 2048;              // zero-padded window, a power of two ≥ the window
  int num_mel_bins = 40;            // triangular filters, equally spaced on Kaldi's mel scale
  double low_freq = 20;             // Hz, lowest filter edge
  // Hz, highest filter edge: under the 8 kHz Nyquist of a 16 kHz recording,
  // so that a phone recording, a 22.05 kHz file or a band-limited MP3 gives
  // the same features as a 44.1 kHz one (piano and violin fundamentals end
  // at 4.2 and 2.6 kHz; the band keeps their first harmonics and the attacks).
  double high_freq = 7600;
  int num_ceps = 14;                // c0..c13; c0 is replaced by log energy
  double cepstral_lifter = 22;      // c_i *= 1 + L/2 sin(pi i / L)
  double preemphasis = 0.97;        // x[i] -= 0.97 x[i-1] within each frame
  bool remove_dc_offset = true;     // subtract each frame's mean first
  // Samples are in [-1, 1]; Kaldi reads 16-bit WAV as integers, so frames are
  // scaled by 32768 to give Kaldi's numbers and its energy floor its meaning.
  double input_scale = 32768;
  double energy_floor = 1.0;        // log energy ≥ log(1)
  // Deterministic dither, Kaldi's remedy for empty bands: triangular noise of
  // this peak amplitude (in the 16-bit units above; 0 turns it off) is added
  // to each frame before DC removal. It sets a floor 80 dB under the
  // normalised loudness, so that bands a recording leaves empty (above a
  // 16 kHz file's Nyquist, between a tone's partials) read the same whatever
  // the file's rate, bit depth or codec. The noise is a fixed table made by
  // splitmix64 (see dither_table()); frame t reads it from offset
  // (t · 7919) mod 65536, so features are reproducible bit for bit.
  double dither = 8.0;
  int delta_window = 2;             // Δ by regression over ±2 frames, ends replicated

  // Throws InvalidInput naming the option when one is out of range.
  void check() const;
  // The options as a JSON object (for .json sidecars and model metadata).
  std::string to_json() const;
};

class Mfcc {
 public:
  explicit Mfcc(const MfccOptions& options = {});

  int dim() const { return 2 * options_.num_ceps; }
  int window_length() const { return window_length_; }
  double hop() const { return options_.sample_rate / options_.frame_rate; }
  // Frames whose centre lies inside the signal: t · hop < num_samples.
  int64_t num_frames(int64_t num_samples) const;
  // First sample of frame t's window (may be negative: mirrored).
  int64_t window_start(int64_t t) const;
  const MfccOptions& options() const { return options_; }

  // features: row-major [num_frames × dim]. Throws InvalidInput when the
  // signal is shorter than one window. Splits the frames over `threads`.
  std::vector<float> compute(const float* samples, int64_t num_samples, int threads = 1) const;
  // The same rows written `row_stride` floats apart into `out` (num_frames rows),
  // so that a feature set of several parts is filled in place.
  void compute_into(const float* samples, int64_t num_samples, int threads, float* out, int64_t row_stride) const;

  // Static coefficients [logE, c1..c13] of frames [begin, end) into ceps
  // (row-major, num_ceps per frame).
  // Frames whose windows lie inside the signal go 8 at a time, one per SIMD
  // lane (compute_block8); the few at the ends, mirrored, one at a time
  // (compute_single). Both give the same numbers up to float rounding.
  void compute_static(const float* samples, int64_t num_samples, int64_t begin, int64_t end,
                      float* ceps) const;

 private:
  struct Work;
  void compute_single(const float* samples, int64_t num_samples, int64_t t, Work& work, float* ceps) const;
  void compute_block8(const float* samples, int64_t t0, Work& work, float* ceps) const;

  MfccOptions options_;
  int window_length_;
  std::vector<float> window_;             // Hamming, window_length_
  std::vector<int> mel_first_bin_;        // per filter: first FFT bin with weight > 0
  int last_bin_ = 0;                      // the highest FFT bin any filter weighs
  float log_energy_floor_ = 0;            // log(energy_floor), or -inf
  std::vector<std::vector<float>> mel_weights_;
  std::vector<float> dct_;                // [num_ceps × num_mel_bins], lifter folded in
  std::vector<float> dither_;             // dither_table(), scaled by options.dither
};

// The dither table: entry k = (u1 + u2 − 1) with u1, u2 the top and middle
// 24 bits of splitmix64(k) as fractions in [0, 1); length 65536 + fft_size.
std::vector<float> dither_table(int fft_size);
constexpr int64_t kDitherPeriod = 65536;
constexpr int64_t kDitherStride = 7919;

// The vectorised ln(max(x, FLT_EPSILON)) the MFCC uses, exposed for its test.
void log_floored_for_tests(const float* in, float* out, int n);

// Δ by regression over ±w frames with the first and last frame replicated:
//   Δc[t] = Σ_{n=1..w} n (c[t+n] − c[t−n]) / (2 Σ n²).
// Row t of `features` ([c, Δc], 2 · num_ceps values) starts at features + t · row_stride.
void append_deltas(const float* ceps, int64_t frames, int num_ceps, int window, float* features,
                   int64_t row_stride);

}  // namespace a2b
