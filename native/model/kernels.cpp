#include "model/kernels.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "common/fast_exp.h"

namespace a2b::kernels {

// -Wpsabi warns that a 64-byte vector is passed and returned differently with
// and without AVX-512 (in a zmm register vs. in memory). The v16 helpers below
// therefore take their vector by reference, never by value: see A2B_V16_HELPER.
#pragma GCC diagnostic ignored "-Wpsabi"
#define A2B_KERNEL __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
// The v16 helpers are compiled once, for the baseline ISA, where a v16 is
// returned through a hidden pointer and passed on the stack; the x86-64-v4
// clones call them with the AVX-512 convention (argument in rdi, result in
// zmm0). Left out of line, as at -O0 (Debug), the helper then read through
// whatever was in rsi: a wild or null read (ASan: SEGV in load16 called from
// micro_kernel); store16 likewise takes its vector from the stack, not from
// zmm0. always_inline makes each clone get its own copy at every optimisation
// level, and a helper that cannot be inlined becomes a compile error instead
// of a silent ABI mismatch. Optimised builds already inlined them, so the
// Release code does not change. The vector goes by reference as well: clang
// refuses a v16 argument or result in a function without AVX-512 even when
// the call is inlined (the fuzzing build, tests/fuzz, compiles with clang).
#define A2B_V16_HELPER inline __attribute__((always_inline))

namespace {

// 16 floats; compiles to one zmm register on AVX-512, two ymm on AVX2.
typedef float v16 __attribute__((vector_size(64)));

A2B_V16_HELPER void load16(v16& v, const float* p) { std::memcpy(&v, p, sizeof v); }
A2B_V16_HELPER void store16(float* p, const v16& v) { std::memcpy(p, &v, sizeof v); }

// 8 floats: one ymm register on AVX2 (and AVX-512).
typedef float v8 __attribute__((vector_size(32)));

A2B_V16_HELPER void load8(v8& v, const float* p) { std::memcpy(&v, p, sizeof v); }
A2B_V16_HELPER void store8(float* p, const v8& v) { std::memcpy(p, &v, sizeof v); }

// The same tile without AVX-512, in ymm registers: a v16 would take two of the
// 16 and the 12 accumulators not fit (GCC spilled them and assembled each from
// pieces: the model ran at a fifteenth of its AVX-512 speed on an AVX2
// machine). Each 16-column half of the panel in turn: 12 v8 accumulators, two
// panel loads and one broadcast, 15 registers.
A2B_V16_HELPER void micro_kernel_ymm(int K, const float* const (&a)[kRows], const float* __restrict panel,
                                     float* __restrict out, float* __restrict C, int64_t ldc, bool add) {
  for (int h = 0; h < 2; ++h) {
    v8 acc[kRows][2] = {};
    const float* p = panel + 16 * h;
    for (int k = 0; k < K; ++k) {
      v8 b0, b1;
      load8(b0, p + k * kPanel), load8(b1, p + k * kPanel + 8);
      for (int r = 0; r < kRows; ++r) {
        const float x = a[r][k];
        acc[r][0] += x * b0, acc[r][1] += x * b1;
      }
    }
    for (int r = 0; r < kRows; ++r)
      for (int q = 0; q < 2; ++q) {
        float* c = C ? C + r * ldc + 16 * h + 8 * q : out + r * kPanel + 16 * h + 8 * q;
        v8 sum = acc[r][q];
        if (C && add) {
          v8 old;
          load8(old, c);
          sum += old;
        }
        store8(c, sum);
      }
  }
}

// out[r][0..32) = Σ_k a[r][k] · panel[k][0..32) for kRows rows: 12
// accumulators stay in registers, each k costs two loads of the panel and six
// broadcasts (AVX-512; without it micro_kernel_ymm).
A2B_KERNEL void micro_kernel(int K, const float* a0, const float* a1, const float* a2, const float* a3,
                             const float* a4, const float* a5, const float* __restrict panel,
                             float* __restrict out, float* __restrict C, int64_t ldc, bool add) {
  if (!__builtin_cpu_supports("avx512f")) {
    const float* const a[kRows] = {a0, a1, a2, a3, a4, a5};
    micro_kernel_ymm(K, a, panel, out, C, ldc, add);
    return;
  }
  v16 c00 = {}, c01 = {}, c10 = {}, c11 = {}, c20 = {}, c21 = {}, c30 = {}, c31 = {}, c40 = {}, c41 = {},
      c50 = {}, c51 = {};
  for (int k = 0; k < K; ++k) {
    v16 b0, b1;
    load16(b0, panel + k * kPanel), load16(b1, panel + k * kPanel + 16);
    const float x0 = a0[k], x1 = a1[k], x2 = a2[k], x3 = a3[k], x4 = a4[k], x5 = a5[k];
    c00 += x0 * b0, c01 += x0 * b1;
    c10 += x1 * b0, c11 += x1 * b1;
    c20 += x2 * b0, c21 += x2 * b1;
    c30 += x3 * b0, c31 += x3 * b1;
    c40 += x4 * b0, c41 += x4 * b1;
    c50 += x5 * b0, c51 += x5 * b1;
  }
  if (C) {  // a full 6 × 32 tile: straight into C
    const v16 acc[12] = {c00, c01, c10, c11, c20, c21, c30, c31, c40, c41, c50, c51};
    for (int r = 0; r < kRows; ++r)
      for (int h = 0; h < 2; ++h) {
        float* c = C + r * ldc + 16 * h;
        v16 sum = acc[2 * r + h];
        if (add) {
          v16 old;
          load16(old, c);
          sum += old;
        }
        store16(c, sum);
      }
    return;
  }
  store16(out + 0, c00), store16(out + 16, c01);
  store16(out + 32, c10), store16(out + 48, c11);
  store16(out + 64, c20), store16(out + 80, c21);
  store16(out + 96, c30), store16(out + 112, c31);
  store16(out + 128, c40), store16(out + 144, c41);
  store16(out + 160, c50), store16(out + 176, c51);
}

inline float sigmoid_approx(float x) { return 1.0f / (1.0f + exp_approx(-x)); }
// tanh(x) = 1 − 2 / (e^{2x} + 1); absolute error ~1e-7.
inline float tanh_approx(float x) { return 1.0f - 2.0f / (exp_approx(2.0f * x) + 1.0f); }

// Training keeps the activations for the backward pass: they overwrite the
// pre-activations in place, one pass per gate, then c, tanh(c) and h (one
// pass per function for the reason given at pointwise_rows_inference).
A2B_KERNEL void pointwise_rows_training(int64_t batch, int H, float* gates, float* c, float* h, int64_t ldh,
                                        float* tanh_c) {
  for (int64_t b = 0; b < batch; ++b) {
    float* __restrict gi = gates + b * 4 * H;
    float* __restrict gf = gi + H;
    float* __restrict gg = gf + H;
    float* __restrict go = gg + H;
    float* __restrict cb = c + b * H;
    float* __restrict hb = h + b * ldh;
    float* __restrict tb = tanh_c + b * H;
#pragma omp simd
    for (int j = 0; j < H; ++j) gi[j] = sigmoid_approx(gi[j]);
#pragma omp simd
    for (int j = 0; j < H; ++j) gf[j] = sigmoid_approx(gf[j]);
#pragma omp simd
    for (int j = 0; j < H; ++j) gg[j] = tanh_approx(gg[j]);
#pragma omp simd
    for (int j = 0; j < H; ++j) go[j] = sigmoid_approx(go[j]);
#pragma omp simd
    for (int j = 0; j < H; ++j) cb[j] = gf[j] * cb[j] + gi[j] * gg[j];
#pragma omp simd
    for (int j = 0; j < H; ++j) tb[j] = tanh_approx(cb[j]);
#pragma omp simd
    for (int j = 0; j < H; ++j) hb[j] = go[j] * tb[j];
  }
}

// Inference needs only the new c and h, so the gate products are formed as
// single fractions, three divisions per unit instead of five (the divisions,
// not the exponentials, bound this loop):
//   f·c = c / (1 + e^−f),   i·g = (e^2g − 1) / ((1 + e^−i)(e^2g + 1)),
//   h = o·tanh(c') = (e^2c' − 1) / ((1 + e^−o)(e^2c' + 1)).
// Where a denominator (1 + e^−a)(e^2x + 1) overflows to +inf, the fraction
// is 1 / (1 + e^−a), σ(a)·tanh(x) with tanh(x) = 1 (e^2x is clamped at e^88,
// so a numerator never overflows; a tiny tanh(x) needs a huge 1 + e^−a, and
// then both are < 1e-30): without that choice a gate pre-activation g ≥ 44 (or
// |c'| ≥ 44) gave i·g = 0 where it is σ(i). Below the overflow the division is
// the same one, bit for bit.
inline float sigmoid_times_tanh(float one_plus_exp_minus_a, float exp_2x) {
  const float den = one_plus_exp_minus_a * (exp_2x + 1.0f);
  const bool overflow = den == INFINITY;
  return (overflow ? 1.0f : exp_2x - 1.0f) / (overflow ? one_plus_exp_minus_a : den);
}

// The loop is split into one pass per exponential and per combination: one
// pass with all five exponentials and three divisions held more values than
// AVX2's 16 registers and ran at two thirds the speed (model_kernels: 1.31M
// rows of 200 a second against 1.8M). Each value goes through the same
// operations: both shipped models predicted the same files, bit for bit.
A2B_KERNEL void pointwise_rows_inference(int64_t batch, int H, const float* gates, float* c, float* h,
                                         int64_t ldh) {
  constexpr int kChunk = 256;  // units per pass (the exponentials' buffer, 4 KB)
  alignas(64) float e[4][kChunk];
  for (int64_t b = 0; b < batch; ++b) {
    const float* __restrict gi = gates + b * 4 * H;
    const float* __restrict gf = gi + H;
    const float* __restrict gg = gf + H;
    const float* __restrict go = gg + H;
    float* __restrict cb = c + b * H;
    float* __restrict hb = h + b * ldh;
    for (int j0 = 0; j0 < H; j0 += kChunk) {
      const int n = std::min(kChunk, H - j0);
#pragma omp simd
      for (int j = 0; j < n; ++j) e[0][j] = exp_approx(-gi[j0 + j]);
#pragma omp simd
      for (int j = 0; j < n; ++j) e[1][j] = exp_approx(-gf[j0 + j]);
#pragma omp simd
      for (int j = 0; j < n; ++j) e[2][j] = exp_approx(2.0f * gg[j0 + j]);
#pragma omp simd
      for (int j = 0; j < n; ++j) e[3][j] = exp_approx(-go[j0 + j]);
#pragma omp simd
      for (int j = 0; j < n; ++j) cb[j0 + j] = cb[j0 + j] / (1.0f + e[1][j]) + sigmoid_times_tanh(1.0f + e[0][j], e[2][j]);
#pragma omp simd
      for (int j = 0; j < n; ++j) e[2][j] = exp_approx(2.0f * cb[j0 + j]);
#pragma omp simd
      for (int j = 0; j < n; ++j) hb[j0 + j] = sigmoid_times_tanh(1.0f + e[3][j], e[2][j]);
    }
  }
}

}  // namespace

float sigmoid(float x) { return sigmoid_approx(x); }
float tanh(float x) { return tanh_approx(x); }

PackedB pack(const float* src, int K, int N, int ldb, bool transposed) {
  PackedB p;
  p.K = K;
  p.N = N;
  const int panels = (N + kPanel - 1) / kPanel;
  p.data.assign(static_cast<size_t>(panels) * K * kPanel, 0.0f);
  for (int q = 0; q < panels; ++q)
    for (int k = 0; k < K; ++k)
      for (int j = 0; j < kPanel && q * kPanel + j < N; ++j) {
        const int n = q * kPanel + j;
        p.data[(static_cast<size_t>(q) * K + k) * kPanel + j] =
            transposed ? src[static_cast<int64_t>(n) * ldb + k] : src[static_cast<int64_t>(k) * ldb + n];
      }
  return p;
}

void gemm(int64_t M, const float* A, int64_t lda, const PackedB& B, float* C, int64_t ldc, bool accumulate) {
  // GotoBLAS order: a block of kc values of K, then a group of kMc rows of A
  // (kMc·kc floats, in L2), then each packed panel (kc·32 floats, in L1)
  // against every kRows rows of the group.
  constexpr int kKc = 256;
  constexpr int64_t kMc = 120;
  const int K = B.K, N = B.N;
  const int panels = (N + kPanel - 1) / kPanel;
  alignas(64) float out[kRows * kPanel];
  static const float zeros[kKc] = {};
  if (K == 0 && !accumulate)  // an empty sum: C = 0 (the loop below never runs)
    for (int64_t i = 0; i < M; ++i) std::fill_n(C + i * ldc, N, 0.0f);
  for (int k0 = 0; k0 < K; k0 += kKc) {
    const int kc = std::min(kKc, K - k0);
    const bool add = accumulate || k0 > 0;
    for (int64_t m0 = 0; m0 < M; m0 += kMc) {
      const int64_t m1 = std::min(M, m0 + kMc);
      for (int q = 0; q < panels; ++q) {
        const float* panel = B.data.data() + (static_cast<size_t>(q) * K + k0) * kPanel;
        const int cols = std::min(kPanel, N - q * kPanel);
        for (int64_t i = m0; i < m1; i += kRows) {
          const int rows = static_cast<int>(std::min<int64_t>(kRows, m1 - i));
          const float* a[kRows];
          for (int r = 0; r < kRows; ++r) a[r] = r < rows ? A + (i + r) * lda + k0 : zeros;
          if (rows == kRows && cols == kPanel) {
            micro_kernel(kc, a[0], a[1], a[2], a[3], a[4], a[5], panel, out, C + i * ldc + q * kPanel, ldc, add);
            continue;
          }
          micro_kernel(kc, a[0], a[1], a[2], a[3], a[4], a[5], panel, out, nullptr, 0, false);
          for (int r = 0; r < rows; ++r) {
            float* c = C + (i + r) * ldc + q * kPanel;
            const float* o = out + r * kPanel;
            if (add)
              for (int j = 0; j < cols; ++j) c[j] += o[j];
            else
              for (int j = 0; j < cols; ++j) c[j] = o[j];
          }
        }
      }
    }
  }
}

void transpose(const float* src, int64_t rows, int64_t cols, float* dst) {
  constexpr int64_t kBlock = 32;
  for (int64_t i0 = 0; i0 < rows; i0 += kBlock)
    for (int64_t j0 = 0; j0 < cols; j0 += kBlock)
      for (int64_t i = i0; i < std::min(rows, i0 + kBlock); ++i)
        for (int64_t j = j0; j < std::min(cols, j0 + kBlock); ++j) dst[j * rows + i] = src[i * cols + j];
}

void lstm_pointwise(int64_t batch, int H, float* gates, float* c, float* h, int64_t ldh, bool keep,
                    float* tanh_c) {
  if (keep)
    pointwise_rows_training(batch, H, gates, c, h, ldh, tanh_c);
  else
    pointwise_rows_inference(batch, H, gates, c, h, ldh);
}

}  // namespace a2b::kernels
