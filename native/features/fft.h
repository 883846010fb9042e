// Power spectrum of a real frame: the one speed kernel of the feature sets.
// A real frame of n = 2m samples is read as m complex values
// z[j] = x[2j] + i x[2j+1], transformed by an in-place radix-4 FFT
// (decimation in frequency), then unpacked into the n/2 + 1 bins of the real
// spectrum. The FFT works in place in the frames, leaves Z in digit-reversed
// order, which the unpacking reads through a table, so no reordering pass is
// needed, and goes depth first: after the first pass the quarters are
// independent transforms, each small enough to stay in the L1 cache for the
// rest of its passes (a pass over the whole frame set at a time runs from L2).
#pragma once

#include <cstddef>
#include <vector>

namespace a2b {

// The passes, twiddles and output order of the FFT of a real frame of
// n = 2m samples (an m-point complex FFT), shared by every lane count.
struct FftPlan {
  struct Pass {
    int length;   // block length at this pass (4, or 2 for the last one when log2 m is odd)
    int twiddle;  // offset of this pass's w^p, w^2p, w^3p in the twiddle tables
  };
  explicit FftPlan(int n);
  int n, m;
  std::vector<Pass> passes;
  std::vector<float> twiddle_re, twiddle_im;  // per pass: [w^p | w^2p | w^3p], p < length/4
  std::vector<float> unpack_re, unpack_im;    // exp(-2 pi i k / n), k < m
  std::vector<int> position;                  // Z[k] ends at element position[k]
};

// The power spectrum of 8 frames at once, one per SIMD lane. Arrays are
// [index][lane], so every step is a loop over 8 contiguous floats; read as
// complex pairs, the frames hold element e of lane l at [e][re|im][lane] (the
// real part at 16 e + l, the imaginary part 8 floats after it), and the FFT
// keeps that layout. This is what makes the feature sets run at thousands of
// times real time on one thread.
class PowerSpectrum8 {
 public:
  static constexpr int kLanes = 8;
  explicit PowerSpectrum8(int n);  // n: a power of two, 16 or more
  int size() const { return plan_.n; }
  int num_bins() const { return plan_.n / 2 + 1; }
  // frames: [n][8] (sample i of lane l at frames[8 i + l]), overwritten:
  // the FFT works in them, as a second buffer of their size would double
  // what goes through the cache (64 KB for MFCC-28, 128 KB for the semitone
  // set); power: [min(last_bin, n/2) + 1][8], power[8 k + l] = |X_l[k]|^2
  // (the filters stop well below Nyquist, so the bins above them are not
  // unpacked).
  void compute(float* frames, float* power, int last_bin = 1 << 30);

 private:
  void transform_block(std::size_t pass, float* z) const;

  FftPlan plan_;
};

// The power spectrum of one frame, for the few frames at the ends of a
// recording: the frame goes through lane 0 of PowerSpectrum8 (the other lanes
// zero), so a frame gets the same bits whichever way it is computed.
class PowerSpectrum {
 public:
  explicit PowerSpectrum(int n);  // n: a power of two, 16 or more
  int size() const { return lanes_.size(); }
  int num_bins() const { return lanes_.num_bins(); }
  // power[k] = |X[k]|^2 for k = 0 .. min(last_bin, n/2) of the real frame
  // frame[0..n). Not thread-safe (work arrays): use one object per thread.
  void compute(const float* frame, float* power, int last_bin = 1 << 30);

 private:
  PowerSpectrum8 lanes_;
  std::vector<float> frames_, power_;  // [n][8] and [n/2 + 1][8]
};

}  // namespace a2b
