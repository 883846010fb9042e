#include "features/fft.h"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace a2b {

FftPlan::FftPlan(int n_) : n(n_), m(n_ / 2) {
  assert(n >= 16 && (n & (n - 1)) == 0);
  // The sub-transform length shrinks by 4 (or 2 once) while the stride grows
  // by the same factor.
  int stride = 1;
  for (int length = m; length > 1;) {
    const int radix = length >= 4 ? 4 : 2;
    passes.push_back({length, stride, static_cast<int>(twiddle_re.size())});
    if (radix == 4) {
      const int quarter = length / 4;
      for (int power = 1; power <= 3; ++power)
        for (int p = 0; p < quarter; ++p) {
          twiddle_re.push_back(static_cast<float>(std::cos(2 * M_PI * power * p / length)));
          twiddle_im.push_back(static_cast<float>(-std::sin(2 * M_PI * power * p / length)));
        }
    }
    length /= radix;
    stride *= radix;
  }
  unpack_re.resize(m);
  unpack_im.resize(m);
  for (int k = 0; k < m; ++k) {
    unpack_re[k] = static_cast<float>(std::cos(2 * M_PI * k / n));
    unpack_im[k] = static_cast<float>(-std::sin(2 * M_PI * k / n));
  }
}

PowerSpectrum::PowerSpectrum(int n) : plan_(n) {
  for (int b = 0; b < 2; ++b) {
    re_[b].resize(plan_.m);
    im_[b].resize(plan_.m);
  }
}

namespace {

#define A2B_KERNEL __attribute__((target_clones("arch=x86-64-v3", "default")))

// One radix-4 Stockham pass, decimation in frequency. For sub-transform
// length L = 4q, stride s, p < q, j < s, with a, b, c, d the elements at
// j + s(p + {0, q, 2q, 3q}) and w = exp(-2 pi i / L):
//   y[j + s(4p)]     =        (a + c) + (b + d)
//   y[j + s(4p + 1)] = w^p  ((a − c) − i(b − d))
//   y[j + s(4p + 2)] = w^2p ((a + c) − (b + d))
//   y[j + s(4p + 3)] = w^3p ((a − c) + i(b − d))
// `in_stride` is 2 when the input is the real frame read as interleaved
// complex pairs (first pass), 1 for split arrays.
__attribute__((always_inline)) inline void radix4_body(const float* __restrict xr, const float* __restrict xi,
                                                       int in_stride, float* __restrict yr, float* __restrict yi,
                                                       const float* __restrict wr, const float* __restrict wi,
                                                       int length, int s, int p, int j) {
  const int q = length / 4;
  const int ia = in_stride * (j + s * p), step = in_stride * s * q;
  const float ar = xr[ia], ai = xi[ia], br = xr[ia + step], bi = xi[ia + step];
  const float cr = xr[ia + 2 * step], ci = xi[ia + 2 * step], dr = xr[ia + 3 * step], di = xi[ia + 3 * step];
  const float apcr = ar + cr, apci = ai + ci, amcr = ar - cr, amci = ai - ci;
  const float bpdr = br + dr, bpdi = bi + di, bmdr = br - dr, bmdi = bi - di;
  // −i(b − d) = (bmdi, −bmdr)
  const float x1r = amcr + bmdi, x1i = amci - bmdr;
  const float x2r = apcr - bpdr, x2i = apci - bpdi;
  const float x3r = amcr - bmdi, x3i = amci + bmdr;
  const float w1r = wr[p], w1i = wi[p], w2r = wr[q + p], w2i = wi[q + p], w3r = wr[2 * q + p], w3i = wi[2 * q + p];
  const int o = j + s * 4 * p;
  yr[o] = apcr + bpdr;
  yi[o] = apci + bpdi;
  yr[o + s] = x1r * w1r - x1i * w1i;
  yi[o + s] = x1r * w1i + x1i * w1r;
  yr[o + 2 * s] = x2r * w2r - x2i * w2i;
  yi[o + 2 * s] = x2r * w2i + x2i * w2r;
  yr[o + 3 * s] = x3r * w3r - x3i * w3i;
  yi[o + 3 * s] = x3r * w3i + x3i * w3r;
}

A2B_KERNEL void radix4_pass(const float* __restrict xr, const float* __restrict xi, int in_stride,
                            float* __restrict yr, float* __restrict yi, const float* __restrict wr,
                            const float* __restrict wi, int length, int s) {
  const int q = length / 4;
  if (s == 1) {  // first pass: vectorise over p
#pragma omp simd
    for (int p = 0; p < q; ++p) radix4_body(xr, xi, in_stride, yr, yi, wr, wi, length, 1, p, 0);
  } else {  // later passes: vectorise over the contiguous j
    for (int p = 0; p < q; ++p) {
#pragma omp simd
      for (int j = 0; j < s; ++j) radix4_body(xr, xi, in_stride, yr, yi, wr, wi, length, s, p, j);
    }
  }
}

// The last pass when log2 m is odd: length 2, stride s = m / 2, twiddle 1.
A2B_KERNEL void radix2_pass(const float* __restrict xr, const float* __restrict xi, float* __restrict yr,
                            float* __restrict yi, int s) {
#pragma omp simd
  for (int j = 0; j < s; ++j) {
    yr[j] = xr[j] + xr[j + s];
    yi[j] = xi[j] + xi[j + s];
    yr[j + s] = xr[j] - xr[j + s];
    yi[j + s] = xi[j] - xi[j + s];
  }
}

// Unpacks the m-point complex FFT Z of z into the power of the n-point real
// FFT X, for k = 1 .. m-1:
//   E = (Z[k] + conj Z[m-k]) / 2,  O = (Z[k] - conj Z[m-k]) / 2i,
//   X[k] = E + exp(-2 pi i k / n) O.
A2B_KERNEL void unpack_power(const float* __restrict re, const float* __restrict im, const float* __restrict ur,
                             const float* __restrict ui, float* __restrict power, int m, int end) {
#pragma omp simd
  for (int k = 1; k < end; ++k) {
    const float zr = re[k], zi = im[k], cr = re[m - k], ci = -im[m - k];
    const float er = 0.5f * (zr + cr), ei = 0.5f * (zi + ci);
    const float or_ = 0.5f * (zi - ci), oi = -0.5f * (zr - cr);
    const float xr = er + ur[k] * or_ - ui[k] * oi;
    const float xi = ei + ur[k] * oi + ui[k] * or_;
    power[k] = xr * xr + xi * xi;
  }
}

}  // namespace

void PowerSpectrum::compute(const float* frame, float* power, int last_bin) {
  const int m = plan_.m;
  // The first pass reads the frame itself: z[j] = frame[2j] + i frame[2j+1].
  const float* xr = frame;
  const float* xi = frame + 1;
  int in_stride = 2, out = 0;
  for (const FftPlan::Pass& pass : plan_.passes) {
    float* yr = re_[out].data();
    float* yi = im_[out].data();
    if (pass.length >= 4) {
      radix4_pass(xr, xi, in_stride, yr, yi, plan_.twiddle_re.data() + pass.twiddle, plan_.twiddle_im.data() + pass.twiddle,
                  pass.length, pass.stride);
    } else if (in_stride == 1) {
      radix2_pass(xr, xi, yr, yi, pass.stride);
    } else {
      assert(false && "a radix-2 first pass needs m = 2, below the minimum size");
    }
    xr = yr;
    xi = yi;
    in_stride = 1;
    out ^= 1;
  }
  const float* re = xr;
  const float* im = xi;
  power[0] = (re[0] + im[0]) * (re[0] + im[0]);  // X[0] = Re Z[0] + Im Z[0]
  if (last_bin >= m) power[m] = (re[0] - im[0]) * (re[0] - im[0]);  // X[m] = Re Z[0] - Im Z[0]
  unpack_power(re, im, plan_.unpack_re.data(), plan_.unpack_im.data(), power, m, std::min(last_bin + 1, m));
}

// ---------------------------------------------------------------------------
// Eight frames at once. The passes are PowerSpectrum's, with each scalar
// replaced by the 8 lanes at [index][lane].

PowerSpectrum8::PowerSpectrum8(int n) : plan_(n) {
  for (int b = 0; b < 2; ++b) {
    re_[b].resize(static_cast<size_t>(plan_.m) * kLanes);
    im_[b].resize(static_cast<size_t>(plan_.m) * kLanes);
  }
}

namespace {

constexpr int L = PowerSpectrum8::kLanes;

// radix4_body for 8 lanes; element e of a split array is at [e * L + lane],
// of the interleaved first-pass input at [(2e) * L + lane] and [(2e + 1) * L + lane].
A2B_KERNEL void radix4_pass8(const float* __restrict xr, const float* __restrict xi, int in_stride,
                             float* __restrict yr, float* __restrict yi, const float* __restrict wr,
                             const float* __restrict wi, int length, int s) {
  const int q = length / 4;
  for (int p = 0; p < q; ++p) {
    const float w1r = wr[p], w1i = wi[p], w2r = wr[q + p], w2i = wi[q + p], w3r = wr[2 * q + p], w3i = wi[2 * q + p];
    for (int j = 0; j < s; ++j) {
      const int ia = in_stride * (j + s * p) * L, step = in_stride * s * q * L;
      const int o = (j + s * 4 * p) * L, os = s * L;
#pragma omp simd
      for (int l = 0; l < L; ++l) {
        const float ar = xr[ia + l], ai = xi[ia + l], br = xr[ia + step + l], bi = xi[ia + step + l];
        const float cr = xr[ia + 2 * step + l], ci = xi[ia + 2 * step + l];
        const float dr = xr[ia + 3 * step + l], di = xi[ia + 3 * step + l];
        const float apcr = ar + cr, apci = ai + ci, amcr = ar - cr, amci = ai - ci;
        const float bpdr = br + dr, bpdi = bi + di, bmdr = br - dr, bmdi = bi - di;
        const float x1r = amcr + bmdi, x1i = amci - bmdr;
        const float x2r = apcr - bpdr, x2i = apci - bpdi;
        const float x3r = amcr - bmdi, x3i = amci + bmdr;
        yr[o + l] = apcr + bpdr;
        yi[o + l] = apci + bpdi;
        yr[o + os + l] = x1r * w1r - x1i * w1i;
        yi[o + os + l] = x1r * w1i + x1i * w1r;
        yr[o + 2 * os + l] = x2r * w2r - x2i * w2i;
        yi[o + 2 * os + l] = x2r * w2i + x2i * w2r;
        yr[o + 3 * os + l] = x3r * w3r - x3i * w3i;
        yi[o + 3 * os + l] = x3r * w3i + x3i * w3r;
      }
    }
  }
}

A2B_KERNEL void radix2_pass8(const float* __restrict xr, const float* __restrict xi, float* __restrict yr,
                             float* __restrict yi, int s) {
  for (int j = 0; j < s; ++j) {
    const int a = j * L, b = (j + s) * L;
#pragma omp simd
    for (int l = 0; l < L; ++l) {
      yr[a + l] = xr[a + l] + xr[b + l];
      yi[a + l] = xi[a + l] + xi[b + l];
      yr[b + l] = xr[a + l] - xr[b + l];
      yi[b + l] = xi[a + l] - xi[b + l];
    }
  }
}

A2B_KERNEL void unpack_power8(const float* __restrict re, const float* __restrict im, const float* __restrict ur,
                              const float* __restrict ui, float* __restrict power, int m, int end) {
  for (int k = 1; k < end; ++k) {
    const float wr = ur[k], wi = ui[k];
    const int a = k * L, b = (m - k) * L;
#pragma omp simd
    for (int l = 0; l < L; ++l) {
      const float zr = re[a + l], zi = im[a + l], cr = re[b + l], ci = -im[b + l];
      const float er = 0.5f * (zr + cr), ei = 0.5f * (zi + ci);
      const float or_ = 0.5f * (zi - ci), oi = -0.5f * (zr - cr);
      const float xr = er + wr * or_ - wi * oi;
      const float xi = ei + wr * oi + wi * or_;
      power[a + l] = xr * xr + xi * xi;
    }
  }
}

}  // namespace

void PowerSpectrum8::compute(const float* frames, float* power, int last_bin) {
  const int m = plan_.m;
  const float* xr = frames;
  const float* xi = frames + L;
  int in_stride = 2, out = 0;
  for (const FftPlan::Pass& pass : plan_.passes) {
    float* yr = re_[out].data();
    float* yi = im_[out].data();
    if (pass.length >= 4) {
      radix4_pass8(xr, xi, in_stride, yr, yi, plan_.twiddle_re.data() + pass.twiddle, plan_.twiddle_im.data() + pass.twiddle,
                   pass.length, pass.stride);
    } else {
      assert(in_stride == 1);
      radix2_pass8(xr, xi, yr, yi, pass.stride);
    }
    xr = yr;
    xi = yi;
    in_stride = 1;
    out ^= 1;
  }
  for (int l = 0; l < L; ++l) {
    power[l] = (xr[l] + xi[l]) * (xr[l] + xi[l]);
    if (last_bin >= m) power[m * L + l] = (xr[l] - xi[l]) * (xr[l] - xi[l]);
  }
  unpack_power8(xr, xi, plan_.unpack_re.data(), plan_.unpack_im.data(), power, m, std::min(last_bin + 1, m));
}

}  // namespace a2b
