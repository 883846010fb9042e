// A pitch-aware feature set at the MFCC's 96 Hz frame times (DESIGN.md
// "Other feature sets"): the log power of the spectrum in one band per
// semitone over the instrument's range, plus onset strength and loudness.
//
//   frame t, centred at t / frame_rate s (window start round(t·hop − (N−1)/2),
//   samples beyond either end mirrored, as for MFCC-28);
//   x = samples · input_scale, DC removed, times a periodic Hann window of N = fft_size;
//   P[k] = |DFT(x)[k]|², k = 0 .. N/2;
//   band m (MIDI note lowest_midi .. highest_midi), centre f_m = 440 · 2^((m − 69)/12) Hz:
//     a triangle in Hz from f_{m−1} to f_{m+1}, each side at least one bin wide
//     (below about F3 a 4096-point bin is wider than a semitone), weights summing to 1;
//     S[t][m] = ln(1 + Σ_k w_m[k] P[k] / N);
//   flux[t] = mean over bands of max(0, S[t][m] − S[t−1][m])   (0 for t = 0);
//   loudness[t] = ln(1 + mean over bands of exp(S[t][m]) − 1);
//   S and loudness of the frames between every analysis_every-th one are
//   interpolated linearly (the last ones hold the last analysed frame);
//   features [S[t][lowest..highest], flux[t], loudness[t]], or with `relative`
//   [S[t][m] − loudness[t] …, flux[t], loudness[t]].
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace a2b {

struct SemitoneOptions {
  double sample_rate = 44100;  // Hz (audio arrives resampled to this)
  double frame_rate = 96;      // frames per second, as MFCC-28
  int fft_size = 4096;         // window length too (93 ms at 44.1 kHz: semitones resolved from about F3 up)
  int lowest_midi = 21;        // A0 (piano); the violin's set starts at 55 (G3)
  int highest_midi = 108;      // C8 (piano); the violin's set ends at 100 (E7)
  double input_scale = 32768;  // samples in [-1, 1] read as 16-bit units
  // Every analysis_every-th frame is analysed, the ones between interpolated
  // linearly: the window spans 9 frames, so its spectrum changes little from
  // one frame to the next, and analysing every second frame halves the cost
  // (the 4096-point FFT is most of it) to keep extraction ≥ 2000× real time.
  int analysis_every = 2;
  // Bands relative to the frame's loudness, S[t][m] − loudness[t] (after the
  // flux is taken from the absolute S): which semitones sound, whatever the
  // gain, instead of 88 values that mostly rise and fall together.
  bool relative = false;

  // Throws InvalidInput naming the option when one is out of range.
  void check() const;
  int num_bands() const { return highest_midi - lowest_midi + 1; }
  int dim() const { return num_bands() + 2; }
  std::string to_json() const;
  // The instrument's range: piano 21–108, violin 55–100.
  static SemitoneOptions for_instrument(const std::string& instrument);
};

// The centre frequency of MIDI note m.
double midi_hz(double m);

class SemitoneSpectrum {
 public:
  explicit SemitoneSpectrum(const SemitoneOptions& options = {});
  int dim() const { return options_.dim(); }
  const SemitoneOptions& options() const { return options_; }
  double hop() const { return options_.sample_rate / options_.frame_rate; }
  int64_t num_frames(int64_t num_samples) const;  // frames with t · hop < num_samples
  int64_t window_start(int64_t t) const;          // may be negative: mirrored

  // The band weights, for the oracle test: band b covers bins first_bin(b) ..
  // first_bin(b) + weights(b).size() − 1.
  int first_bin(int band) const { return first_bin_[band]; }
  const std::vector<float>& weights(int band) const { return weights_[band]; }

  // features: row-major [num_frames × dim]. Throws InvalidInput when the
  // signal is shorter than one window. Splits the frames over `threads`.
  std::vector<float> compute(const float* samples, int64_t num_samples, int threads = 1) const;
  // The same rows written `row_stride` floats apart into `out` (num_frames rows),
  // so that a feature set of several parts is filled in place.
  void compute_into(const float* samples, int64_t num_samples, int threads, float* out, int64_t row_stride) const;

 private:
  // S and loudness of the analysed frames t = j · analysis_every, j in [begin, end), into `rows`
  // (row t at rows + t · row_stride).
  void compute_bands(const float* samples, int64_t num_samples, int64_t begin, int64_t end, float* rows,
                     int64_t row_stride) const;

  SemitoneOptions options_;
  std::vector<float> window_;  // periodic Hann, fft_size
  std::vector<int> first_bin_;
  std::vector<std::vector<float>> weights_;
  int last_bin_ = 0;
};

}  // namespace a2b
