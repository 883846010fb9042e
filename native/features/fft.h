// Power spectrum of a real frame by a radix-2 FFT: the one speed kernel of the
// MFCC stage. A real frame of n = 2m samples is packed as m complex values,
// transformed by an iterative decimation-in-time FFT on split real/imaginary
// arrays (so the inner butterfly loops vectorise), and unpacked into the n/2+1
// bins of the real spectrum.
#pragma once

#include <vector>

namespace a2b {

class PowerSpectrum {
 public:
  explicit PowerSpectrum(int n);  // n: a power of two, 16 or more
  int size() const { return n_; }
  int num_bins() const { return n_ / 2 + 1; }
  // |X[k]|^2 for k = 0 .. n/2 of the real frame `frame[0..n)`.
  // Not thread-safe (work arrays): use one object per thread.
  void compute(const float* frame, float* power);

 private:
  int n_, m_, log2m_;
  std::vector<int> bit_reverse_;            // m entries
  std::vector<float> twiddle_re_, twiddle_im_;  // stage h at [h, 2h): exp(-i pi j / h)
  std::vector<float> unpack_re_, unpack_im_;    // exp(-2 pi i k / n), k < m
  std::vector<float> re_, im_;              // work arrays, m entries
};

}  // namespace a2b
