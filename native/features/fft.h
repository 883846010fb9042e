// Power spectrum of a real frame: the one speed kernel of the MFCC stage.
// A real frame of n = 2m samples is read as m complex values
// z[j] = x[2j] + i x[2j+1], transformed by a self-sorting (Stockham) radix-4
// FFT on split real/imaginary arrays — no bit reversal, and every pass is a
// loop that vectorises — then unpacked into the n/2 + 1 bins of the real
// spectrum.
#pragma once

#include <vector>

namespace a2b {

class PowerSpectrum {
 public:
  explicit PowerSpectrum(int n);  // n: a power of two, 16 or more
  int size() const { return n_; }
  int num_bins() const { return n_ / 2 + 1; }
  // power[k] = |X[k]|^2 for k = 0 .. n/2 of the real frame frame[0..n).
  // Not thread-safe (work arrays): use one object per thread.
  void compute(const float* frame, float* power);

 private:
  struct Pass {
    int length;  // sub-transform length at this pass (4, or 2 for the last one when log2 m is odd)
    int stride;  // s: distance between the elements of one sub-transform
    int twiddle; // offset of this pass's w^p, w^2p, w^3p in the twiddle tables
  };
  int n_, m_;
  std::vector<Pass> passes_;
  std::vector<float> twiddle_re_, twiddle_im_;  // per pass: [w^p | w^2p | w^3p], p < length/4
  std::vector<float> unpack_re_, unpack_im_;    // exp(-2 pi i k / n), k < m
  std::vector<float> re_[2], im_[2];            // ping-pong work arrays, m entries
};

}  // namespace a2b
