// The few kernels where a2b's network spends its time: a register-blocked
// single-precision GEMM against a pre-packed right operand, and the LSTM's
// pointwise gate step. Both are compiled for AVX-512, AVX2 and baseline x86-64
// (target_clones) and pick one at load time, like native/features/fft.cpp.
#pragma once

#include <cstdint>
#include <vector>

namespace a2b::kernels {

// The right operand of C = A·B packed in panels of kPanel columns:
// panel p holds B[k][p·kPanel + j] at data[(p·K + k)·kPanel + j], zero-padded.
constexpr int kPanel = 32;
constexpr int kRows = 6;  // rows of A per micro-kernel call

struct PackedB {
  int K = 0, N = 0;
  std::vector<float> data;
};

// Packs B [K × N] (row stride ldb). With transposed = true the source is Bᵀ
// stored [N × K] (stride ldb), i.e. the product becomes A·srcᵀ, the layout of
// PyTorch's weights (out_features × in_features).
PackedB pack(const float* src, int K, int N, int ldb, bool transposed);

// C [M × N] (stride ldc) = (accumulate ? C : 0) + A [M × K] (stride lda) · B.
void gemm(int64_t M, const float* A, int64_t lda, const PackedB& B, float* C, int64_t ldc, bool accumulate);

// Plain transpose: dst [cols × rows] = src [rows × cols]ᵀ.
void transpose(const float* src, int64_t rows, int64_t cols, float* dst);

// One LSTM step for `batch` rows, PyTorch's gate order (i, f, g, o):
//   i = σ(a_i), f = σ(a_f), g = tanh(a_g), o = σ(a_o)
//   c ← f ⊙ c + i ⊙ g,  h = o ⊙ tanh(c)
// gates [batch × 4H] holds the pre-activations a; with keep = true they are
// overwritten by the activations (i, f, g, o) and tanh(c) goes to tanh_c
// [batch × H] (training needs both for the backward pass).
void lstm_pointwise(int64_t batch, int H, float* gates, float* c, float* h, int64_t ldh, bool keep,
                    float* tanh_c);

// σ and tanh as used by lstm_pointwise (for tests): relative error < 1e-6.
float sigmoid(float x);
float tanh(float x);

}  // namespace a2b::kernels
