#include "features/lanes.h"

#include <immintrin.h>

#include <algorithm>
#include <cstdint>
#include <limits>

namespace a2b {
namespace {

constexpr float kEpsilon = std::numeric_limits<float>::epsilon();  // Kaldi's floor on mel energies

void load_frames8_generic(const float* samples, const int64_t* start, const float* noise, const int64_t* noise_start,
                          float scale, int n, float* raw, double* sum, double* sum_squares) {
  for (int l = 0; l < kLanes; ++l) {
    double s1 = 0, s2 = 0;
    for (int i = 0; i < n; ++i) {
      const float x = samples[start[l] + i] * scale + (noise ? noise[noise_start[l] + i] : 0.0f);
      raw[i * kLanes + l] = x;
      s1 += x;
      s2 += double(x) * x;
    }
    sum[l] = s1;
    sum_squares[l] = s2;
  }
}

// AVX2: each lane's 8 consecutive samples are one load; an 8 × 8 transpose
// turns them into 8 rows of [lane] — no gathers.
__attribute__((target("avx2,fma"))) void transpose8(__m256 r[8]) {
  const __m256 t0 = _mm256_unpacklo_ps(r[0], r[1]), t1 = _mm256_unpackhi_ps(r[0], r[1]);
  const __m256 t2 = _mm256_unpacklo_ps(r[2], r[3]), t3 = _mm256_unpackhi_ps(r[2], r[3]);
  const __m256 t4 = _mm256_unpacklo_ps(r[4], r[5]), t5 = _mm256_unpackhi_ps(r[4], r[5]);
  const __m256 t6 = _mm256_unpacklo_ps(r[6], r[7]), t7 = _mm256_unpackhi_ps(r[6], r[7]);
  const __m256 u0 = _mm256_shuffle_ps(t0, t2, 0x44), u1 = _mm256_shuffle_ps(t0, t2, 0xEE);
  const __m256 u2 = _mm256_shuffle_ps(t1, t3, 0x44), u3 = _mm256_shuffle_ps(t1, t3, 0xEE);
  const __m256 u4 = _mm256_shuffle_ps(t4, t6, 0x44), u5 = _mm256_shuffle_ps(t4, t6, 0xEE);
  const __m256 u6 = _mm256_shuffle_ps(t5, t7, 0x44), u7 = _mm256_shuffle_ps(t5, t7, 0xEE);
  r[0] = _mm256_permute2f128_ps(u0, u4, 0x20);
  r[1] = _mm256_permute2f128_ps(u1, u5, 0x20);
  r[2] = _mm256_permute2f128_ps(u2, u6, 0x20);
  r[3] = _mm256_permute2f128_ps(u3, u7, 0x20);
  r[4] = _mm256_permute2f128_ps(u0, u4, 0x31);
  r[5] = _mm256_permute2f128_ps(u1, u5, 0x31);
  r[6] = _mm256_permute2f128_ps(u2, u6, 0x31);
  r[7] = _mm256_permute2f128_ps(u3, u7, 0x31);
}

__attribute__((target("avx2,fma"))) void load_frames8_avx2(const float* samples, const int64_t* start,
                                                           const float* noise, const int64_t* noise_start,
                                                           float scale, int n, float* raw, double* sum,
                                                           double* sum_squares) {
  const __m256 k = _mm256_set1_ps(scale);
  __m256d s1lo = _mm256_setzero_pd(), s1hi = s1lo, s2lo = s1lo, s2hi = s1lo;
  int i = 0;
  for (; i + 8 <= n; i += 8) {
    __m256 r[8];
    for (int l = 0; l < kLanes; ++l) {
      const __m256 x = _mm256_loadu_ps(samples + start[l] + i);
      r[l] = noise ? _mm256_add_ps(_mm256_mul_ps(x, k), _mm256_loadu_ps(noise + noise_start[l] + i))
                   : _mm256_mul_ps(x, k);
    }
    transpose8(r);
    for (int row = 0; row < 8; ++row) {
      _mm256_storeu_ps(raw + (i + row) * kLanes, r[row]);
      const __m256d lo = _mm256_cvtps_pd(_mm256_castps256_ps128(r[row]));
      const __m256d hi = _mm256_cvtps_pd(_mm256_extractf128_ps(r[row], 1));
      s1lo = _mm256_add_pd(s1lo, lo);
      s1hi = _mm256_add_pd(s1hi, hi);
      s2lo = _mm256_fmadd_pd(lo, lo, s2lo);
      s2hi = _mm256_fmadd_pd(hi, hi, s2hi);
    }
  }
  _mm256_storeu_pd(sum, s1lo);
  _mm256_storeu_pd(sum + 4, s1hi);
  _mm256_storeu_pd(sum_squares, s2lo);
  _mm256_storeu_pd(sum_squares + 4, s2hi);
  for (; i < n; ++i)
    for (int l = 0; l < kLanes; ++l) {
      const float x = samples[start[l] + i] * scale + (noise ? noise[noise_start[l] + i] : 0.0f);
      raw[i * kLanes + l] = x;
      sum[l] += x;
      sum_squares[l] += double(x) * x;
    }
}

}  // namespace

__attribute__((target_clones("arch=x86-64-v3", "default"))) void log_floored(const float* __restrict in,
                                                                             float* __restrict out, int n) {
#pragma omp simd
  for (int i = 0; i < n; ++i) {
    // Integer arithmetic only, so that GCC vectorises it: a float compare or
    // std::memcpy counts as control flow. For positive floats the bit pattern
    // orders like the value, so the floor is an integer max; subtracting √½'s
    // pattern splits v = m · 2^e with m in [√½, √2).
    constexpr int32_t kSqrtHalfBits = 0x3f3504f3;
    const int32_t bits = std::max(__builtin_bit_cast(int32_t, in[i]), __builtin_bit_cast(int32_t, kEpsilon));
    const int32_t offset = bits - kSqrtHalfBits;
    const float e = static_cast<float>(offset >> 23);
    const float x = __builtin_bit_cast(float, (offset & 0x007fffff) + kSqrtHalfBits) - 1.0f;
    const float z = x * x;
    float y = 7.0376836292e-2f;
    y = y * x - 1.1514610310e-1f;
    y = y * x + 1.1676998740e-1f;
    y = y * x - 1.2420140846e-1f;
    y = y * x + 1.4249322787e-1f;
    y = y * x - 1.6668057665e-1f;
    y = y * x + 2.0000714765e-1f;
    y = y * x - 2.4999993993e-1f;
    y = y * x + 3.3333331174e-1f;
    y = y * x * z;
    y += -2.12194440e-4f * e;
    y += -0.5f * z;
    out[i] = x + y + 0.693359375f * e;
  }
}

void load_frames8(const float* samples, const int64_t* start, const float* noise, const int64_t* noise_start,
                  float scale, int n, float* raw, double* sum, double* sum_squares) {
  static const bool avx2 = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  (avx2 ? load_frames8_avx2 : load_frames8_generic)(samples, start, noise, noise_start, scale, n, raw, sum,
                                                     sum_squares);
}

// out[b][l] = Σ_k weights[k] · power[(first + k)][l]
__attribute__((target_clones("arch=x86-64-v3", "default"))) void weighted_sum8(
    const float* __restrict weights, int count, const float* __restrict power, float* __restrict out) {
  float acc[kLanes] = {0};
  for (int k = 0; k < count; ++k) {
    const float w = weights[k];
#pragma omp simd
    for (int l = 0; l < kLanes; ++l) acc[l] += w * power[k * kLanes + l];
  }
  for (int l = 0; l < kLanes; ++l) out[l] = acc[l];
}

__attribute__((target_clones("arch=x86-64-v3", "default"))) void remove_mean_and_window8(
    float* __restrict frames, const float* __restrict mean, const float* __restrict window, int n) {
  for (int i = 0; i < n; ++i) {
    const float w = window[i];
#pragma omp simd
    for (int l = 0; l < kLanes; ++l) frames[i * kLanes + l] = (frames[i * kLanes + l] - mean[l]) * w;
  }
}

__attribute__((target_clones("arch=x86-64-v3", "default"))) void positive_rise(const float* __restrict before,
                                                                               const float* __restrict now, int n,
                                                                               float* __restrict rise) {
#pragma omp simd
  for (int i = 0; i < n; ++i) rise[i] = std::max(0.0f, now[i] - before[i]);
}

}  // namespace a2b
