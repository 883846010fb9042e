#include "features/fft.h"

#include <cassert>
#include <cmath>

namespace a2b {

PowerSpectrum::PowerSpectrum(int n) : n_(n), m_(n / 2) {
  assert(n >= 16 && (n & (n - 1)) == 0);
  log2m_ = 0;
  while ((1 << log2m_) < m_) ++log2m_;
  bit_reverse_.resize(m_);
  for (int i = 0; i < m_; ++i) {
    int r = 0;
    for (int b = 0; b < log2m_; ++b) r |= ((i >> b) & 1) << (log2m_ - 1 - b);
    bit_reverse_[i] = r;
  }
  twiddle_re_.assign(m_, 0.f);
  twiddle_im_.assign(m_, 0.f);
  for (int h = 1; h < m_; h *= 2)
    for (int j = 0; j < h; ++j) {
      twiddle_re_[h + j] = static_cast<float>(std::cos(M_PI * j / h));
      twiddle_im_[h + j] = static_cast<float>(-std::sin(M_PI * j / h));
    }
  unpack_re_.resize(m_);
  unpack_im_.resize(m_);
  for (int k = 0; k < m_; ++k) {
    unpack_re_[k] = static_cast<float>(std::cos(2 * M_PI * k / n_));
    unpack_im_[k] = static_cast<float>(-std::sin(2 * M_PI * k / n_));
  }
  re_.resize(m_);
  im_.resize(m_);
}

namespace {

#define A2B_KERNEL __attribute__((target_clones("arch=x86-64-v3", "default")))

// Two decimation-in-time stages in one pass, spans h then 2h, over blocks of
// 4h on split arrays. With w(s, j) = exp(-i pi j / s) and t = w(h, j):
//   b0 = a0 + t a1,  b1 = a0 - t a1,  b2 = a2 + t a3,  b3 = a2 - t a3,
//   a0' = b0 + u b2, a2' = b0 - u b2,  a1' = b1 + v b3, a3' = b1 - v b3,
// where u = w(2h, j) and v = w(2h, j + h) = -i u.
A2B_KERNEL void dit_radix4_pass(float* __restrict re, float* __restrict im, const float* __restrict wr1,
                                const float* __restrict wi1, const float* __restrict wr2,
                                const float* __restrict wi2, int m, int h) {
  for (int block = 0; block < m; block += 4 * h) {
    float *r0 = re + block, *r1 = r0 + h, *r2 = r1 + h, *r3 = r2 + h;
    float *i0 = im + block, *i1 = i0 + h, *i2 = i1 + h, *i3 = i2 + h;
    // The four quarters of a block are disjoint, so the lanes are independent.
#pragma omp simd
    for (int j = 0; j < h; ++j) {
      const float t1r = r1[j] * wr1[j] - i1[j] * wi1[j], t1i = r1[j] * wi1[j] + i1[j] * wr1[j];
      const float t3r = r3[j] * wr1[j] - i3[j] * wi1[j], t3i = r3[j] * wi1[j] + i3[j] * wr1[j];
      const float b0r = r0[j] + t1r, b0i = i0[j] + t1i, b1r = r0[j] - t1r, b1i = i0[j] - t1i;
      const float b2r = r2[j] + t3r, b2i = i2[j] + t3i, b3r = r2[j] - t3r, b3i = i2[j] - t3i;
      const float ur = b2r * wr2[j] - b2i * wi2[j], ui = b2r * wi2[j] + b2i * wr2[j];
      // v b3 = -i (u' b3) with u' = w(2h, j):  (x + iy)(-i) = y - ix
      const float sr = b3r * wr2[j] - b3i * wi2[j], si = b3r * wi2[j] + b3i * wr2[j];
      const float vr = si, vi = -sr;
      r0[j] = b0r + ur;
      i0[j] = b0i + ui;
      r2[j] = b0r - ur;
      i2[j] = b0i - ui;
      r1[j] = b1r + vr;
      i1[j] = b1i + vi;
      r3[j] = b1r - vr;
      i3[j] = b1i - vi;
    }
  }
}

// One decimation-in-time stage of span h (the last one when log2 m is odd).
A2B_KERNEL void dit_radix2_pass(float* __restrict re, float* __restrict im, const float* __restrict wr,
                                const float* __restrict wi, int m, int h) {
  for (int block = 0; block < m; block += 2 * h) {
    float *ar = re + block, *br = ar + h, *ai = im + block, *bi = ai + h;
#pragma omp simd
    for (int j = 0; j < h; ++j) {
      const float tr = br[j] * wr[j] - bi[j] * wi[j], ti = br[j] * wi[j] + bi[j] * wr[j];
      br[j] = ar[j] - tr;
      bi[j] = ai[j] - ti;
      ar[j] += tr;
      ai[j] += ti;
    }
  }
}

// z[j] = x[2r] + i x[2r+1] with r = rev[j]: packs the real frame as complex
// values in the bit-reversed order that decimation in time wants.
A2B_KERNEL void pack_bit_reversed(const float* __restrict frame, const int* __restrict rev,
                                  float* __restrict re, float* __restrict im, int m) {
#pragma omp simd
  for (int j = 0; j < m; ++j) {
    re[j] = frame[2 * rev[j]];
    im[j] = frame[2 * rev[j] + 1];
  }
}

// Unpacks the m-point complex FFT Z of z into the power of the n-point real
// FFT X, for k = 1 .. m-1:
//   E = (Z[k] + conj Z[m-k]) / 2,  O = (Z[k] - conj Z[m-k]) / 2i,
//   X[k] = E + exp(-2 pi i k / n) O.
A2B_KERNEL void unpack_power(const float* __restrict re, const float* __restrict im, const float* __restrict ur,
                             const float* __restrict ui, float* __restrict power, int m) {
#pragma omp simd
  for (int k = 1; k < m; ++k) {
    const float zr = re[k], zi = im[k], cr = re[m - k], ci = -im[m - k];
    const float er = 0.5f * (zr + cr), ei = 0.5f * (zi + ci);
    const float or_ = 0.5f * (zi - ci), oi = -0.5f * (zr - cr);
    const float xr = er + ur[k] * or_ - ui[k] * oi;
    const float xi = ei + ur[k] * oi + ui[k] * or_;
    power[k] = xr * xr + xi * xi;
  }
}

}  // namespace

void PowerSpectrum::compute(const float* frame, float* power) {
  float* re = re_.data();
  float* im = im_.data();
  const int m = m_;
  const float* wr = twiddle_re_.data();
  const float* wi = twiddle_im_.data();
  pack_bit_reversed(frame, bit_reverse_.data(), re, im, m);
  // Spans 1 and 2 in one scalar pass: their twiddles are 1 and -i only.
  for (int b = 0; b < m; b += 4) {
    const float r0 = re[b] + re[b + 1], i0 = im[b] + im[b + 1];
    const float r1 = re[b] - re[b + 1], i1 = im[b] - im[b + 1];
    const float r2 = re[b + 2] + re[b + 3], i2 = im[b + 2] + im[b + 3];
    const float r3 = re[b + 2] - re[b + 3], i3 = im[b + 2] - im[b + 3];
    re[b] = r0 + r2;
    im[b] = i0 + i2;
    re[b + 2] = r0 - r2;
    im[b + 2] = i0 - i2;
    re[b + 1] = r1 + i3;  // r1 + (-i)(r3 + i i3)
    im[b + 1] = i1 - r3;
    re[b + 3] = r1 - i3;
    im[b + 3] = i1 + r3;
  }
  int h = 4;
  for (; 4 * h <= m; h *= 4) dit_radix4_pass(re, im, wr + h, wi + h, wr + 2 * h, wi + 2 * h, m, h);
  if (h < m) dit_radix2_pass(re, im, wr + h, wi + h, m, h);

  power[0] = (re[0] + im[0]) * (re[0] + im[0]);  // X[0] = Re Z[0] + Im Z[0]
  power[m] = (re[0] - im[0]) * (re[0] - im[0]);  // X[m] = Re Z[0] - Im Z[0]
  unpack_power(re, im, unpack_re_.data(), unpack_im_.data(), power, m);
}

}  // namespace a2b
