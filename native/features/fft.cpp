#include "features/fft.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstddef>

namespace a2b {
namespace {

// The element of Z that position `pos` of a block of `length` holds after the
// passes: a radix-R pass leaves in sub-block r (of length/R) the transform
// whose k-th output is Z[R k + r], so the digits of the position come out
// reversed.
int output_index(int pos, int length) {
  if (length == 1) return 0;
  const int radix = length >= 4 ? 4 : 2, sub = length / radix;
  return radix * output_index(pos % sub, sub) + pos / sub;
}

}  // namespace

FftPlan::FftPlan(int n_) : n(n_), m(n_ / 2) {
  assert(n >= 16 && (n & (n - 1)) == 0);
  // The block length shrinks by 4 each pass (by 2 for a last pass of length 2).
  for (int length = m; length > 1; length /= length >= 4 ? 4 : 2) {
    passes.push_back({length, static_cast<int>(twiddle_re.size())});
    if (length >= 4) {
      const int quarter = length / 4;
      for (int power = 1; power <= 3; ++power)
        for (int p = 0; p < quarter; ++p) {
          twiddle_re.push_back(static_cast<float>(std::cos(2 * M_PI * power * p / length)));
          twiddle_im.push_back(static_cast<float>(-std::sin(2 * M_PI * power * p / length)));
        }
    }
  }
  unpack_re.resize(m);
  unpack_im.resize(m);
  for (int k = 0; k < m; ++k) {
    unpack_re[k] = static_cast<float>(std::cos(2 * M_PI * k / n));
    unpack_im[k] = static_cast<float>(-std::sin(2 * M_PI * k / n));
  }
  position.resize(m);
  for (int pos = 0; pos < m; ++pos) position[output_index(pos, m)] = pos;
}

namespace {

#define A2B_KERNEL __attribute__((target_clones("arch=x86-64-v3", "default")))

constexpr int L = PowerSpectrum8::kLanes;
constexpr int kElement = 2 * L;  // floats per complex element: [re|im][lane]

// One radix-4 pass, decimation in frequency, on `blocks` consecutive blocks
// of length = 4q elements. For p < q, with a, b, c, d the elements
// p + {0, q, 2q, 3q} of a block and w = exp(-2 pi i / length), in place:
//   a ←        (a + c) + (b + d)
//   b ← w^p  ((a − c) − i(b − d))
//   c ← w^2p ((a + c) − (b + d))
//   d ← w^3p ((a − c) + i(b − d))
// after which quarter r of the block is the length-q transform whose outputs
// are the block's outputs 4k + r.
A2B_KERNEL void radix4_pass(float* z, int length, int blocks, const float* __restrict wr, const float* __restrict wi) {
  const int q = length / 4;
  const size_t step = size_t(kElement) * q;
  for (int p = 0; p < q; ++p) {
    const float w1r = wr[p], w1i = wi[p], w2r = wr[q + p], w2i = wi[q + p], w3r = wr[2 * q + p], w3i = wi[2 * q + p];
    for (int block = 0; block < blocks; ++block) {
      float* y = z + size_t(kElement) * (size_t(block) * length + p);
      const float* x = y;  // in place: the butterfly reads its four elements, then writes them
#pragma omp simd
      for (int l = 0; l < L; ++l) {
        const float ar = x[l], ai = x[L + l], br = x[step + l], bi = x[step + L + l];
        const float cr = x[2 * step + l], ci = x[2 * step + L + l];
        const float dr = x[3 * step + l], di = x[3 * step + L + l];
        const float apcr = ar + cr, apci = ai + ci, amcr = ar - cr, amci = ai - ci;
        const float bpdr = br + dr, bpdi = bi + di, bmdr = br - dr, bmdi = bi - di;
        // −i(b − d) = (bmdi, −bmdr)
        const float x1r = amcr + bmdi, x1i = amci - bmdr;
        const float x2r = apcr - bpdr, x2i = apci - bpdi;
        const float x3r = amcr - bmdi, x3i = amci + bmdr;
        y[l] = apcr + bpdr;
        y[L + l] = apci + bpdi;
        y[step + l] = x1r * w1r - x1i * w1i;
        y[step + L + l] = x1r * w1i + x1i * w1r;
        y[2 * step + l] = x2r * w2r - x2i * w2i;
        y[2 * step + L + l] = x2r * w2i + x2i * w2r;
        y[3 * step + l] = x3r * w3r - x3i * w3i;
        y[3 * step + L + l] = x3r * w3i + x3i * w3r;
      }
    }
  }
}

// The last pass when log2 m is odd, in place: blocks of length 2, twiddle 1.
A2B_KERNEL void radix2_pass(float* z, int blocks) {
  for (int block = 0; block < blocks; ++block) {
    float* a = z + size_t(2 * kElement) * block;
#pragma omp simd
    for (int i = 0; i < kElement; ++i) {  // real and imaginary parts alike
      const float u = a[i], v = a[kElement + i];
      a[i] = u + v;
      a[kElement + i] = u - v;
    }
  }
}

// Unpacks the m-point complex FFT Z of z into the power of the n-point real
// FFT X, for k = 1 .. end-1:
//   E = (Z[k] + conj Z[m-k]) / 2,  O = (Z[k] - conj Z[m-k]) / 2i,
//   X[k] = E + exp(-2 pi i k / n) O.
A2B_KERNEL void unpack_power(const float* __restrict z, const int* __restrict position, const float* __restrict ur,
                             const float* __restrict ui, float* __restrict power, int m, int end) {
  for (int k = 1; k < end; ++k) {
    const float wr = ur[k], wi = ui[k];
    const float* a = z + size_t(kElement) * position[k];
    const float* b = z + size_t(kElement) * position[m - k];
#pragma omp simd
    for (int l = 0; l < L; ++l) {
      const float zr = a[l], zi = a[L + l], cr = b[l], ci = -b[L + l];
      const float er = 0.5f * (zr + cr), ei = 0.5f * (zi + ci);
      const float or_ = 0.5f * (zi - ci), oi = -0.5f * (zr - cr);
      const float xr = er + wr * or_ - wi * oi;
      const float xi = ei + wr * oi + wi * or_;
      power[size_t(L) * k + l] = xr * xr + xi * xi;
    }
  }
}

// Pass `i` of the plan on `blocks` consecutive blocks of its length.
void run_pass(const FftPlan& plan, size_t i, float* z, int blocks) {
  const FftPlan::Pass& pass = plan.passes[i];
  if (pass.length >= 4)
    radix4_pass(z, pass.length, blocks, plan.twiddle_re.data() + pass.twiddle, plan.twiddle_im.data() + pass.twiddle);
  else
    radix2_pass(z, blocks);
}

}  // namespace

PowerSpectrum8::PowerSpectrum8(int n) : plan_(n) {}

// Pass `i` on the block z of passes[i].length elements, then the passes
// after it, depth first: while the block is larger than the L1 cache,
// one pass over it and then each quarter on its own; a block that fits takes
// its remaining passes one after another. Every element sees the same
// arithmetic in any order, so the schedule changes only the speed.
void PowerSpectrum8::transform_block(size_t i, float* z) const {
  constexpr size_t kCacheFloats = 4096;  // 16 KB: under any x86-64 L1 data cache
  const int length = plan_.passes[i].length;
  if (size_t(length) * kElement <= kCacheFloats) {
    for (size_t k = i; k < plan_.passes.size(); ++k) run_pass(plan_, k, z, length / plan_.passes[k].length);
    return;
  }
  run_pass(plan_, i, z, 1);
  const size_t quarter = size_t(length / 4) * kElement;
  for (int r = 0; r < 4; ++r) transform_block(i + 1, z + r * quarter);
}

void PowerSpectrum8::compute(float* frames, float* power, int last_bin) {
  const int m = plan_.m;
  float* z = frames;  // read as [m][re|im][8]: z[j] = x[2j] + i x[2j+1]
  transform_block(0, z);
  for (int l = 0; l < L; ++l) {  // Z[0] stays at position 0
    power[l] = (z[l] + z[L + l]) * (z[l] + z[L + l]);                                    // X[0] = Re Z[0] + Im Z[0]
    if (last_bin >= m) power[size_t(L) * m + l] = (z[l] - z[L + l]) * (z[l] - z[L + l]);  // X[m] = Re Z[0] − Im Z[0]
  }
  unpack_power(z, plan_.position.data(), plan_.unpack_re.data(), plan_.unpack_im.data(), power, m,
               std::min(last_bin + 1, m));
}

PowerSpectrum::PowerSpectrum(int n)
    : lanes_(n), frames_(size_t(n) * PowerSpectrum8::kLanes), power_(size_t(n / 2 + 1) * PowerSpectrum8::kLanes) {}

void PowerSpectrum::compute(const float* frame, float* power, int last_bin) {
  constexpr int kLanes = PowerSpectrum8::kLanes;
  const int n = size(), bins = std::min(last_bin, n / 2) + 1;
  std::fill(frames_.begin(), frames_.end(), 0.f);  // the last call's FFT is in it
  for (int i = 0; i < n; ++i) frames_[size_t(kLanes) * i] = frame[i];  // lane 0
  lanes_.compute(frames_.data(), power_.data(), last_bin);
  for (int k = 0; k < bins; ++k) power[k] = power_[size_t(kLanes) * k];
}

}  // namespace a2b
