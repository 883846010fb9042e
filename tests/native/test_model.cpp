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

// Every path of gemm: full 6 × 32 tiles written straight into C (with and
// without accumulate), short row and column tiles, several 256-deep K blocks
// and 120-row M blocks. Regression: in a build without optimisation (Debug)
// the v16 load/store helpers were real calls whose ABI differs between the
// AVX-512 clone and the baseline helper, so on an AVX-512 machine gemm read
// through a junk pointer (ASan: SEGV in load16 from micro_kernel).
TEST(Kernels, GemmEveryTilePathMatchesNaiveProduct) {
  std::mt19937 rng(2);
  std::uniform_real_distribution<float> u(-1, 1);
  for (auto [M, K, N] : {std::tuple{6, 1, 32}, {1, 28, 1}, {3, 0, 40}, {5, 3, 31}, {12, 257, 64}, {127, 530, 70}, {6, 200, 800}})
    for (bool accumulate : {false, true}) {
      std::vector<float> A(size_t(M) * K), W(size_t(N) * K), C(size_t(M) * N);
      for (float& v : A) v = u(rng);
      for (float& v : W) v = u(rng);
      for (float& v : C) v = u(rng);
      const std::vector<float> C0 = C;
      const kernels::PackedB p = kernels::pack(W.data(), K, N, K, true);
      kernels::gemm(M, A.data(), K, p, C.data(), N, accumulate);
      for (int i = 0; i < M; ++i)
        for (int j = 0; j < N; ++j) {
          double want = accumulate ? C0[size_t(i) * N + j] : 0.0;
          for (int k = 0; k < K; ++k) want += double(A[size_t(i) * K + k]) * W[size_t(j) * K + k];
          ASSERT_NEAR(C[size_t(i) * N + j], want, 1e-4)
              << "M " << M << " K " << K << " N " << N << " accumulate " << accumulate << " at " << i << "," << j;
        }
    }
}

// run_network against a scalar double-precision LSTM + linear layer, for
// tiny and full-size hidden layers, several k and short and long inputs, run
// sequentially and as chunks over two threads (with a warm-up that reaches
// back to step 0, so the chunked run computes the same function).
TEST(Model, RunNetworkMatchesScalarLstmOnSmallAndOddShapes) {
  for (auto [H, K, T] : {std::tuple{1, 1, 1}, {1, 15, 100}, {3, 5, 2}, {7, 15, 5}, {7, 1, 100}, {200, 5, 1}, {200, 15, 40}}) {
    const int I = 28;
    const Network net = Network::random(I, H, K, 11 + H + K);
    const PackedNetwork packed(net);
    std::mt19937 rng(3);
    std::normal_distribution<float> n(0, 1);
    std::vector<float> x(size_t(T) * I);
    for (float& v : x) v = n(rng);
    std::vector<double> h(H, 0.0), c(H, 0.0), want(size_t(T) * K);
    auto sigmoid = [](double a) { return 1 / (1 + std::exp(-a)); };
    for (int t = 0; t < T; ++t) {
      std::vector<double> a(4 * size_t(H));
      for (int j = 0; j < 4 * H; ++j) {
        a[j] = double(net.b_ih[j]) + net.b_hh[j];
        for (int i = 0; i < I; ++i) a[j] += double(net.w_ih[size_t(j) * I + i]) * x[size_t(t) * I + i];
        for (int i = 0; i < H; ++i) a[j] += double(net.w_hh[size_t(j) * H + i]) * h[i];
      }
      for (int j = 0; j < H; ++j) {
        c[j] = sigmoid(a[H + j]) * c[j] + sigmoid(a[j]) * std::tanh(a[2 * H + j]);
        h[j] = sigmoid(a[3 * H + j]) * std::tanh(c[j]);
      }
      for (int j = 0; j < K; ++j) {
        double y = net.fc_b[j];
        for (int i = 0; i < H; ++i) y += double(net.fc_w[size_t(j) * H + i]) * h[i];
        want[size_t(t) * K + j] = y;
      }
    }
    InferenceOptions sequential, chunked;
    sequential.sequential = true;
    chunked.threads = 2, chunked.min_chunk_steps = 1, chunked.chunks_per_thread = 4, chunked.warmup_steps = T;
    for (const InferenceOptions* o : {&sequential, &chunked}) {
      const std::vector<float> y = run_network(net, packed, x.data(), T, *o);
      ASSERT_EQ(y.size(), want.size());
      for (size_t i = 0; i < y.size(); ++i)
        ASSERT_NEAR(y[i], want[i], 1e-4) << "H " << H << " k " << K << " T " << T << " sequential "
                                         << o->sequential << " at step " << i / K << ", output " << i % K;
    }
  }
}

TEST(Kernels, ActivationsMatchLibm) {
  for (float x = -30; x <= 30; x += 0.01f) {
    ASSERT_NEAR(kernels::sigmoid(x), 1 / (1 + std::exp(-double(x))), 2e-7) << x;
    ASSERT_NEAR(kernels::tanh(x), std::tanh(double(x)), 3e-7) << x;
  }
}

// The inference step (fused fractions) against the training step (separate
// activations) over ordinary and saturated pre-activations, where a fused
// denominator once overflowed: g = 50, i = −1 gave c = 0 instead of σ(−1).
TEST(Kernels, InferenceStepMatchesTrainingStepWhenSaturated) {
  const int H = 1;
  const float values[] = {-90, -50, -44.5f, -20, -1, -0.06f, 0, 0.5f, 3, 22.5f, 44.5f, 50, 90};
  for (float a_i : values)
    for (float a_g : values)
      for (float a_o : values)
        for (float c0 : {0.0f, -0.7f, 30.0f, 60.0f}) {
          float g1[4] = {a_i, 2.0f, a_g, a_o}, g2[4] = {a_i, 2.0f, a_g, a_o};
          float c1 = c0, c2 = c0, h1 = 0, h2 = 0, tc = 0;
          kernels::lstm_pointwise(1, H, g1, &c1, &h1, H, false, nullptr);
          kernels::lstm_pointwise(1, H, g2, &c2, &h2, H, true, &tc);
          ASSERT_NEAR(c1, c2, 1e-6 * std::max(1.0f, std::abs(c2))) << a_i << " " << a_g << " " << a_o << " " << c0;
          ASSERT_NEAR(h1, h2, 1e-6) << a_i << " " << a_g << " " << a_o << " " << c0;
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

// A small model of `input` features, its metadata as a2b train writes the instrument.
Model small_model(int input, uint64_t seed, const features::FeatureSpec& features) {
  Model m;
  m.net = Network::random(input, 8, 3, seed);
  m.input_mean.assign(input, 0.1f), m.input_std.assign(input, 1.5f);
  m.output_mean.assign(3, 0.f), m.output_std.assign(3, 30.f);
  m.pca_mean.assign(100, 400.f), m.pca_components.assign(300, 0.2f);
  m.delay_steps = 3;
  m.features = features;
  m.metadata["instrument"] = "piano";
  m.prepare();
  return m;
}

// Templates of a pair: key k sounds in band k, plus four flat noise components.
features::KeyTemplates diagonal_templates() {
  features::KeyTemplates w;
  w.bands = 88, w.components = 92;
  w.w.assign(88 * 92, 0.001f);
  for (int k = 0; k < 88; ++k) w.w[k * 92 + k] = 1.0f;
  for (int k = 0; k < 88; ++k)
    for (int c = 88; c < 92; ++c) w.w[k * 92 + c] = 0.1f;
  return w;
}

// A pair predicts the mean of its two members, each given what it reads (the MFCC
// columns; the notes heard in the semitone columns), and keeps it through its file.
TEST(Model, PairIsTheMeanOfItsMembersAndSurvivesItsFile) {
  const Model mfcc = small_model(28, 3, features::named("mfcc28", "piano"));
  const Model notes = small_model(90, 4, features::named("notes-by-hand", "piano"));
  const Model pair = make_pair(mfcc, notes, diagonal_templates());
  ASSERT_EQ(pair.features.dim(), 28 + 90);
  const int64_t T = 200;
  std::vector<float> rows(T * 118, 0.0f), mfcc_rows(T * 28), semitone(T * 90, 0.0f);
  for (int64_t t = 0; t < T; ++t) {
    for (int j = 0; j < 28; ++j) rows[t * 118 + j] = mfcc_rows[t * 28 + j] = std::sin(0.05f * (t + 7 * j));
    for (int m = 0; m < 88; ++m) {
      const bool sounding = (m == 20 || m == 60) && t >= 50;  // two keys from step 50
      rows[t * 118 + 28 + m] = semitone[t * 90 + m] = sounding ? 14.0f : 1.0f;  // S = ln(1 + power)
    }
  }
  const features::HearingOptions hearing;
  const auto& listener = *pair.listener;
  const std::vector<float> roll = listener.hear(semitone.data(), T, 90);
  float sounding = 0;
  for (int64_t t = 60; t < T; ++t) sounding += roll[t * 90 + 89];
  EXPECT_EQ(sounding, 2.0f * (T - 60)) << "both keys heard, each in its own hand's bin";
  const std::vector<float> a = mfcc.predict(mfcc_rows.data(), T), b = notes.predict(roll.data(), T);
  const std::vector<float> p = pair.predict(rows.data(), T);
  for (size_t i = 0; i < p.size(); ++i) ASSERT_FLOAT_EQ(p[i], 0.5f * (a[i] + b[i])) << i;

  const std::string path = temp("pair_mean.safetensors");
  save_model(path, pair);
  const Model back = load_model(path);
  ASSERT_TRUE(back.listener);
  EXPECT_EQ(back.listener->model.features.name(), "notes-by-hand");
  EXPECT_EQ(back.listener->hearing.to_json(), hearing.to_json());
  EXPECT_EQ(back.predict(rows.data(), T), p);
  // Saved again without its listener, the file is a plain model of MFCC-28 and the semitone set's width.
  Model plain = back;
  plain.listener.reset();
  plain.features = features::named("mfcc28", "piano");
  save_model(path, plain);
  EXPECT_FALSE(load_model(path).listener);
  EXPECT_EQ(load_model(path).metadata.count("hearing"), 0u);
}

// The hearing record of a pair: today's names the keys it ignores and reads back the same; a
// session 18 record, which has no such field, hears every key; a record out of order is refused.
TEST(Model, HearingRecordKeepsItsIgnoredKeys) {
  const features::HearingOptions today;
  ASSERT_FALSE(today.ignored_keys.empty());
  EXPECT_EQ(features::HearingOptions::from_json(today.to_json(), "here").ignored_keys, today.ignored_keys);
  features::HearingOptions all_keys = today;
  all_keys.ignored_keys.clear();
  const std::string session18 = all_keys.to_json();
  EXPECT_EQ(session18.find("ignored_keys"), std::string::npos);
  const features::HearingOptions back = features::HearingOptions::from_json(session18, "here");
  EXPECT_TRUE(back.ignored_keys.empty());
  EXPECT_EQ(back.to_json(), session18);
  std::string unsorted = today.to_json();
  unsorted.replace(unsorted.find("[21,22"), 6, "[22,21");
  EXPECT_THROW(features::HearingOptions::from_json(unsorted, "here"), InvalidInput);
}

TEST(Model, PairRefusesMembersInTheWrongPlaceAndBadTemplates) {
  const Model mfcc = small_model(28, 3, features::named("mfcc28", "piano"));
  const Model notes = small_model(90, 4, features::named("notes-by-hand", "piano"));
  EXPECT_THROW(make_pair(notes, mfcc, diagonal_templates()), InvalidInput);
  EXPECT_THROW(make_pair(mfcc, mfcc, diagonal_templates()), InvalidInput);
  Model violin = mfcc;
  violin.metadata["instrument"] = "violin";
  EXPECT_THROW(make_pair(violin, notes, diagonal_templates()), InvalidInput);
  features::KeyTemplates bad = diagonal_templates();
  bad.w[5] = -1;
  EXPECT_THROW(make_pair(mfcc, notes, bad), InvalidInput);
  bad = diagonal_templates();
  bad.bands = 87, bad.w.resize(87 * 92);
  EXPECT_THROW(make_pair(mfcc, notes, bad), InvalidInput);
  // A file with a listener's tensors but another feature record is refused as it loads.
  Model pair = make_pair(mfcc, notes, diagonal_templates());
  const std::string path = temp("pair_refused.safetensors");
  save_model(path, pair);
  const SafeTensors saved = read_safetensors(path);
  // The file with its feature record replaced is refused as it loads, in a sentence holding `why`.
  auto refused_with = [&](const features::FeatureSpec& record, const std::string& why) {
    SafeTensors f = saved;
    f.metadata["features"] = record.to_json();
    write_safetensors(path, f);
    try {
      load_model(path);
      ADD_FAILURE() << "loaded with " << record.to_json();
    } catch (const ModelFormatError& e) {
      EXPECT_NE(std::string(e.what()).find(why), std::string::npos) << e.what();
    }
  };
  refused_with(features::named("mfcc28", "piano"), "listener");
  // Nor may its semitone columns be another range than the keys its listener hears (the violin's 48).
  refused_with(features::named("mfcc28+semitone", "violin"), "keys its listener hears");
}

}  // namespace
}  // namespace a2b
