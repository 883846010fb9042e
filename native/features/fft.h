// Power spectrum of a real frame: the one speed kernel of the MFCC stage.
// A real frame of n = 2m samples is read as m complex values
// z[j] = x[2j] + i x[2j+1], transformed by a self-sorting (Stockham) radix-4
// FFT on split real/imaginary arrays — no bit reversal, and every pass is a
// loop that vectorises — then unpacked into the n/2 + 1 bins of the real
// spectrum.
#pragma once

#include <vector>

namespace a2b {

// The passes and twiddles of the Stockham FFT of a real frame of n = 2m
// samples (an m-point complex FFT), shared by both spectrum classes.
struct FftPlan {
  struct Pass {
    int length;   // sub-transform length at this pass (4, or 2 for the last one when log2 m is odd)
    int stride;   // distance between the elements of one sub-transform
    int twiddle;  // offset of this pass's w^p, w^2p, w^3p in the twiddle tables
  };
  explicit FftPlan(int n);
  int n, m;
  std::vector<Pass> passes;
  std::vector<float> twiddle_re, twiddle_im;  // per pass: [w^p | w^2p | w^3p], p < length/4
  std::vector<float> unpack_re, unpack_im;    // exp(-2 pi i k / n), k < m
};

class PowerSpectrum {
 public:
  explicit PowerSpectrum(int n);  // n: a power of two, 16 or more
  int size() const { return plan_.n; }
  int num_bins() const { return plan_.n / 2 + 1; }
  // power[k] = |X[k]|^2 for k = 0 .. min(last_bin, n/2) of the real frame
  // frame[0..n) (the mel filters of the MFCC stop well below Nyquist, so
  // the bins above them are not unpacked). Not thread-safe (work arrays):
  // use one object per thread.
  void compute(const float* frame, float* power, int last_bin = 1 << 30);

 private:
  FftPlan plan_;
  std::vector<float> re_[2], im_[2];  // ping-pong work arrays, m entries
};

}  // namespace a2b

namespace a2b {

// The same power spectrum for 8 frames at once, one per SIMD lane: arrays are
// [index][lane], so every pass of the FFT is a loop over 8 contiguous floats
// whatever its stride. This is what makes the MFCC run at thousands of times
// real time on one thread; PowerSpectrum serves the odd frames at the ends.
class PowerSpectrum8 {
 public:
  static constexpr int kLanes = 8;
  explicit PowerSpectrum8(int n);
  int size() const { return plan_.n; }
  // frames: [n][8] (sample i of lane l at frames[8 i + l]);
  // power: [last_bin + 1][8], power[8 k + l] = |X_l[k]|^2 for k ≤ min(last_bin, n/2).
  void compute(const float* frames, float* power, int last_bin);

 private:
  FftPlan plan_;
  std::vector<float> re_[2], im_[2];  // [m][8] each
};

}  // namespace a2b
