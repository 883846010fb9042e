// The model's building blocks: the GEMM kernel against a naive product, the
// activations against libm, safetensors round trips and container errors.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>

#include "common/error.h"
#include "model/kernels.h"
#include "model/model.h"
#include "model/safetensors.h"

namespace a2b {
namespace {

TEST(Kernels, GemmMatchesNaiveProductOnOddSizes) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> u(-1, 1);
  for (auto [M, K, N] : {std::tuple{1, 1, 1}, {7, 13, 33}, {13, 300, 65}, {125, 28, 800}}) {
    std::vector<float> A(size_t(M) * K), W(size_t(N) * K), C(size_t(M) * N, 0.5f);
    for (float& v : A) v = u(rng);
    for (float& v : W) v = u(rng);
    const kernels::PackedB p = kernels::pack(W.data(), K, N, K, true);  // C += A·Wᵀ
    kernels::gemm(M, A.data(), K, p, C.data(), N, true);
    for (int i = 0; i < M; ++i)
      for (int j = 0; j < N; ++j) {
        double want = 0.5;
        for (int k = 0; k < K; ++k) want += double(A[size_t(i) * K + k]) * W[size_t(j) * K + k];
        ASSERT_NEAR(C[size_t(i) * N + j], want, 1e-4) << "M " << M << " K " << K << " N " << N << " at " << i << "," << j;
      }
  }
}

TEST(Kernels, ActivationsMatchLibm) {
  for (float x = -30; x <= 30; x += 0.01f) {
    ASSERT_NEAR(kernels::sigmoid(x), 1 / (1 + std::exp(-double(x))), 2e-7) << x;
    ASSERT_NEAR(kernels::tanh(x), std::tanh(double(x)), 3e-7) << x;
  }
}

std::string temp(const char* name) { return ::testing::TempDir() + name; }

TEST(SafeTensors, RoundTripAndMetadata) {
  SafeTensors f;
  f.tensors["b"] = Tensor{{2, 3}, {1, 2, 3, 4, 5, 6}};
  f.tensors["a"] = Tensor{{1}, {7}};
  f.metadata["k"] = "v";
  const std::string path = temp("rt.safetensors");
  write_safetensors(path, f);
  const SafeTensors g = read_safetensors(path);
  EXPECT_EQ(g.tensors.at("b").data, f.tensors.at("b").data);
  EXPECT_EQ(g.tensors.at("b").shape, (std::vector<int64_t>{2, 3}));
  EXPECT_EQ(g.metadata.at("k"), "v");
}

void write_raw(const std::string& path, const std::string& header, size_t data_bytes) {
  std::ofstream out(path, std::ios::binary);
  uint64_t n = header.size();
  out.write(reinterpret_cast<const char*>(&n), 8);
  out << header << std::string(data_bytes, '\0');
}

TEST(SafeTensors, RefusesOverlapDtypeAndByteCount) {
  const std::string path = temp("bad.safetensors");
  write_raw(path, R"({"a":{"dtype":"F32","shape":[2],"data_offsets":[0,8]},"b":{"dtype":"F32","shape":[2],"data_offsets":[4,12]}})", 12);
  EXPECT_THROW(
      try { read_safetensors(path); } catch (const ModelFormatError& e) {
        EXPECT_NE(std::string(e.what()).find("overlap"), std::string::npos) << e.what();
        throw;
      },
      ModelFormatError);
  write_raw(path, R"({"a":{"dtype":"F16","shape":[2],"data_offsets":[0,4]}})", 4);
  EXPECT_THROW(read_safetensors(path), ModelFormatError);
  write_raw(path, R"({"a":{"dtype":"F32","shape":[3],"data_offsets":[0,8]}})", 8);
  EXPECT_THROW(read_safetensors(path), ModelFormatError);
  write_raw(path, R"({"a":{"dtype":"F32","shape":[2],"data_offsets":[0,8]}})", 4);  // truncated
  EXPECT_THROW(read_safetensors(path), ModelFormatError);
}

TEST(Model, SaveLoadRoundTripKeepsPredictions) {
  Model m;
  m.net = Network::random(28, 10, 3, 9);
  m.input_mean.assign(28, 0.5f), m.input_std.assign(28, 2.f);
  m.output_mean.assign(3, 1.f), m.output_std.assign(3, 20.f), m.shared_output_std = true;
  m.pca_mean.assign(100, 500.f), m.pca_components.assign(300, 0.1f);
  m.delay_steps = 2;
  m.prepare();
  const std::string path = temp("m.safetensors");
  save_model(path, m);
  const Model n = load_model(path);
  std::vector<float> f(50 * 28);
  for (size_t i = 0; i < f.size(); ++i) f[i] = std::sin(0.1f * i);
  EXPECT_EQ(m.predict(f.data(), 50), n.predict(f.data(), 50));
  EXPECT_EQ(n.metadata.at("delay_steps"), "2");
}

}  // namespace
}  // namespace a2b
