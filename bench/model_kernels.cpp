// Throughput of the model's kernels alone (no PyTorch): the recurrent GEMM
// [chunks × 200]·[200 × 800] and the pointwise LSTM step, per 96 Hz step.
#include <chrono>
#include <cstdio>
#include <vector>

#include "model/kernels.h"

int main() {
  using clock = std::chrono::steady_clock;
  const int H = 200, G = 800;
  std::vector<float> w(size_t(G) * H, 0.01f);
  const a2b::kernels::PackedB p = a2b::kernels::pack(w.data(), H, G, H, true);
  for (int M : {6, 24, 48, 96}) {
    std::vector<float> a(size_t(M) * H, 0.1f), c(size_t(M) * G, 0.f), cs(size_t(M) * H, 0.f), h(size_t(M) * H);
    const int reps = 200000 / M;
    auto t0 = clock::now();
    for (int r = 0; r < reps; ++r) a2b::kernels::gemm(M, a.data(), H, p, c.data(), G, true);
    const double tg = std::chrono::duration<double>(clock::now() - t0).count();
    t0 = clock::now();
    for (int r = 0; r < reps; ++r) a2b::kernels::lstm_pointwise(M, H, c.data(), cs.data(), h.data(), H, false, nullptr);
    const double tp = std::chrono::duration<double>(clock::now() - t0).count();
    std::printf("M %3d: gemm %.1f GFLOP/s (%.0f rows/s), pointwise %.0f rows/s\n", M,
                2.0 * M * H * G * reps / tg * 1e-9, double(M) * reps / tg, double(M) * reps / tp);
  }
}
