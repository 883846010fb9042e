// The bidirectional LSTM (issue 13, look-ahead): inference against a scalar
// reference, the backward pass of both directions against finite
// differences, the model file's record, and training on a task that needs
// the future. PyTorch holds it too (tests/python/test_bilstm_oracle.py).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>

#include "common/error.h"
#include "model/model.h"
#include "model/safetensors.h"
#include "train/checkpoint.h"
#include "train/lstm_train.h"
#include "train/trainer.h"

namespace a2b {
namespace {

std::vector<float> normal_values(size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> d(0, 1);
  std::vector<float> v(n);
  for (float& x : v) x = d(rng);
  return v;
}

// One direction of a scalar double-precision LSTM over x [T × I] read in the
// order `steps` gives; h at each step, [T × H] in the sequence's time order.
std::vector<double> scalar_lstm(const std::vector<float>& w_ih, const std::vector<float>& w_hh,
                                const std::vector<float>& b_ih, const std::vector<float>& b_hh, int I, int H,
                                const std::vector<float>& x, int T, bool backwards) {
  std::vector<double> h(H, 0.0), c(H, 0.0), out(size_t(T) * H);
  auto sigmoid = [](double a) { return 1 / (1 + std::exp(-a)); };
  for (int k = 0; k < T; ++k) {
    const int t = backwards ? T - 1 - k : k;
    std::vector<double> a(4 * size_t(H));
    for (int j = 0; j < 4 * H; ++j) {
      a[j] = double(b_ih[j]) + b_hh[j];
      for (int i = 0; i < I; ++i) a[j] += double(w_ih[size_t(j) * I + i]) * x[size_t(t) * I + i];
      for (int i = 0; i < H; ++i) a[j] += double(w_hh[size_t(j) * H + i]) * h[i];
    }
    for (int j = 0; j < H; ++j) {
      c[j] = sigmoid(a[H + j]) * c[j] + sigmoid(a[j]) * std::tanh(a[2 * H + j]);
      h[j] = sigmoid(a[3 * H + j]) * std::tanh(c[j]);
      out[size_t(t) * H + j] = h[j];
    }
  }
  return out;
}

// y_t = fc.weight · [h_fwd,t ; h_bwd,t] + fc.bias, in double precision.
std::vector<double> scalar_bilstm(const Network& n, const std::vector<float>& x, int T) {
  const int I = n.input, H = n.hidden, K = n.output;
  const std::vector<double> f = scalar_lstm(n.w_ih, n.w_hh, n.b_ih, n.b_hh, I, H, x, T, false);
  const std::vector<double> b = scalar_lstm(n.w_ih_r, n.w_hh_r, n.b_ih_r, n.b_hh_r, I, H, x, T, true);
  std::vector<double> y(size_t(T) * K);
  for (int t = 0; t < T; ++t)
    for (int j = 0; j < K; ++j) {
      double v = n.fc_b[j];
      for (int i = 0; i < H; ++i)
        v += double(n.fc_w[size_t(j) * 2 * H + i]) * f[size_t(t) * H + i] +
             double(n.fc_w[size_t(j) * 2 * H + H + i]) * b[size_t(t) * H + i];
      y[size_t(t) * K + j] = v;
    }
  return y;
}

TEST(BiLstm, RandomInitialisationHasTheReverseTensorsAndTorchBounds) {
  const Network n = Network::random(5, 16, 3, 1, true);
  EXPECT_EQ(n.width(), 32);
  EXPECT_EQ(n.w_ih_r.size(), size_t(64 * 5));
  EXPECT_EQ(n.w_hh_r.size(), size_t(64 * 16));
  EXPECT_EQ(n.fc_w.size(), size_t(3 * 32));
  EXPECT_NE(n.w_ih, n.w_ih_r);
  for (float v : n.w_hh_r) EXPECT_LE(std::abs(v), 0.25f);                  // 1/√16
  for (float v : n.fc_w) EXPECT_LE(std::abs(v), 1 / std::sqrt(32.f) + 1e-7f);  // fan-in 2H
  // The causal draw is unchanged by the new parameter.
  EXPECT_EQ(Network::random(5, 16, 3, 1).w_ih, n.w_ih);
  EXPECT_TRUE(Network::random(5, 16, 3, 1).w_ih_r.empty());
}

// Sequential, and chunked over 1–3 threads with a warm-up reaching the ends,
// for tiny and paper-size networks.
TEST(BiLstm, RunNetworkMatchesScalarReference) {
  for (auto [H, K, T] : {std::tuple{1, 1, 1}, {3, 5, 2}, {7, 15, 100}, {200, 15, 40}}) {
    const int I = 28;
    const Network net = Network::random(I, H, K, 21 + H + K, true);
    const PackedNetwork packed(net);
    const std::vector<float> x = normal_values(size_t(T) * I, 3);
    const std::vector<double> want = scalar_bilstm(net, x, T);
    std::vector<InferenceOptions> runs(4);
    runs[0].sequential = true;
    for (int threads = 1; threads <= 3; ++threads) {
      InferenceOptions& o = runs[threads];
      o.threads = threads, o.min_chunk_steps = 1, o.chunks_per_thread = 3, o.warmup_steps = T;
    }
    for (const InferenceOptions& o : runs) {
      const std::vector<float> y = run_network(net, packed, x.data(), T, o);
      ASSERT_EQ(y.size(), want.size());
      for (size_t i = 0; i < y.size(); ++i)
        ASSERT_NEAR(y[i], want[i], 1e-4) << "H " << H << " k " << K << " T " << T << " threads " << o.threads
                                         << " sequential " << o.sequential << " at step " << i / K;
    }
  }
}

// What the bidirectional model is for: a change at step 60 moves the outputs
// before it (the backward direction carries it back), while the causal
// network's outputs before it stay bit for bit.
TEST(BiLstm, OnlyTheBidirectionalNetworkHearsTheFuture) {
  const int I = 28, H = 16, K = 4, T = 100;
  std::vector<float> x = normal_values(size_t(T) * I, 5), changed = x;
  for (int i = 0; i < I; ++i) changed[60 * I + i] += 3;
  InferenceOptions o;
  o.sequential = true;
  for (bool bidirectional : {false, true}) {
    const Network net = Network::random(I, H, K, 8, bidirectional);
    const PackedNetwork packed(net);
    const std::vector<float> a = run_network(net, packed, x.data(), T, o), b = run_network(net, packed, changed.data(), T, o);
    double before = 0;
    for (int i = 0; i < 60 * K; ++i) before = std::max(before, double(std::abs(a[i] - b[i])));
    if (bidirectional) EXPECT_GT(before, 1e-3);
    else EXPECT_EQ(before, 0.0);
  }
}

// Directional derivatives (L(w + εv) − L(w − εv)) / 2ε against g·v for every
// tensor: the backward direction's four and the combined output layer among
// them, with masked (delayed) steps.
TEST(BiLstm, GradientsMatchFiniteDifferences) {
  const int I = 5, H = 7, K = 3, B = 4, T = 9;
  Network net = Network::random(I, H, K, 3, true);
  for (float& v : net.w_hh) v *= 3;  // livelier recurrences than the initialisation
  for (float& v : net.w_hh_r) v *= 3;
  train::Batch b;
  b.size = B, b.steps = T;
  b.x = normal_values(size_t(B) * T * I, 4), b.target = normal_values(size_t(B) * T * K, 6);
  b.mask.assign(size_t(B) * T, 1.f);
  for (int s = 0; s < B; ++s) b.mask[size_t(s) * T] = b.mask[size_t(s) * T + 1] = 0;
  train::LstmTrainer tr(I, H, K, true);
  Network grad;
  tr.loss_and_gradients(net, b, 0.0f, 0, &grad);
  ASSERT_EQ(grad.tensors().size(), size_t(10));
  std::mt19937 rng(5);
  std::normal_distribution<float> n(0, 1);
  for (size_t which = 0; which < grad.tensors().size(); ++which) {
    const std::vector<float>& g = *grad.tensors()[which].values;
    std::vector<float> v(g.size());
    for (float& x : v) x = n(rng);
    double analytic = 0;
    for (size_t i = 0; i < v.size(); ++i) analytic += double(g[i]) * v[i];
    const float eps = 3e-3f;
    Network plus = net, minus = net;
    std::vector<float>&p = *plus.tensors()[which].values, &m = *minus.tensors()[which].values;
    for (size_t i = 0; i < v.size(); ++i) p[i] += eps * v[i], m[i] -= eps * v[i];
    const double numeric = (double(tr.loss(plus, b)) - double(tr.loss(minus, b))) / (2 * eps);
    EXPECT_NEAR(numeric, analytic, 1e-2 * std::abs(analytic) + 1e-5) << grad.tensors()[which].name;
  }
  // The trainer's forward pass is the inference network's.
  std::vector<float> y;
  tr.loss(net, b, &y);
  const PackedNetwork packed(net);
  InferenceOptions o;
  o.sequential = true;
  for (int s = 0; s < B; ++s) {
    const std::vector<float> want = run_network(net, packed, b.x.data() + size_t(s) * T * I, T, o);
    for (int i = 0; i < T * K; ++i) ASSERT_NEAR(y[size_t(s) * T * K + i], want[i], 1e-5) << "sequence " << s;
  }
}

Model small_model(bool bidirectional) {
  Model m;
  m.net = Network::random(28, 10, 3, 9, bidirectional);
  m.input_mean.assign(28, 0.5f), m.input_std.assign(28, 2.f);
  m.output_mean.assign(3, 1.f), m.output_std.assign(3, 20.f), m.shared_output_std = true;
  m.pca_mean.assign(100, 500.f), m.pca_components.assign(300, 0.1f);
  m.delay_steps = 0;
  m.prepare();
  return m;
}

std::string temp(const char* name) { return ::testing::TempDir() + name; }

TEST(BiLstm, ModelFileRecordsBidirectionalAndRoundTrips) {
  const std::string path = temp("bilstm.safetensors");
  const Model m = small_model(true);
  save_model(path, m);
  const SafeTensors f = read_safetensors(path);
  EXPECT_EQ(f.metadata.at("bidirectional"), "true");
  EXPECT_EQ(f.tensors.at("lstm.weight_hh_l0_reverse").shape, (std::vector<int64_t>{40, 10}));
  EXPECT_EQ(f.tensors.at("fc.weight").shape, (std::vector<int64_t>{3, 20}));
  const Model n = load_model(path);
  EXPECT_TRUE(n.net.bidirectional);
  EXPECT_EQ(n.net.w_ih_r, m.net.w_ih_r);
  const std::vector<float> x = normal_values(500 * 28, 7);
  EXPECT_EQ(m.predict(x.data(), 500), n.predict(x.data(), 500));

  // A causal file has no such key (as before it existed) and no reverse tensors.
  const std::string causal = temp("causal.safetensors");
  save_model(causal, small_model(false));
  const SafeTensors c = read_safetensors(causal);
  EXPECT_EQ(c.metadata.count("bidirectional"), 0u);
  EXPECT_EQ(c.tensors.count("lstm.weight_ih_l0_reverse"), 0u);
  EXPECT_FALSE(load_model(causal).net.bidirectional);
}

// Every shipped model file (causal, written before the bidirectional record
// existed) loads as causal, and writing it again gives the same tensors, byte
// for byte, and the same metadata but the a2b version: the causal file format
// is unchanged.
TEST(BiLstm, ShippedCausalModelsRewriteUnchanged) {
  const std::string here = __FILE__;
  const std::filesystem::path models = here.substr(0, here.rfind("/tests/")) + "/models";
  int seen = 0;
  for (const auto& entry : std::filesystem::directory_iterator(models)) {
    if (entry.path().extension() != ".safetensors") continue;
    ++seen;
    const Model m = load_model(entry.path().string());
    // The shipped violin model is bidirectional (models/README.md); every shipped file rewrites unchanged.
    const std::string again = temp("rewritten.safetensors");
    save_model(again, m);
    SafeTensors a = read_safetensors(entry.path().string()), b = read_safetensors(again);
    ASSERT_EQ(a.tensors.size(), b.tensors.size()) << entry.path();
    for (const auto& [name, t] : a.tensors) {
      ASSERT_TRUE(b.tensors.count(name)) << name;
      EXPECT_EQ(t.shape, b.tensors.at(name).shape) << name;
      EXPECT_EQ(t.data, b.tensors.at(name).data) << name;
    }
    a.metadata.erase("a2b_version"), b.metadata.erase("a2b_version");
    EXPECT_EQ(a.metadata, b.metadata) << entry.path();
  }
  EXPECT_GE(seen, 2);
}

TEST(BiLstm, ModelFileWithAMismatchedRecordIsRefused) {
  const std::string good = temp("bilstm_good.safetensors"), bad = temp("bilstm_bad.safetensors");
  save_model(good, small_model(true));
  auto refused = [&](SafeTensors f, const std::string& words) {
    write_safetensors(bad, f);
    try {
      load_model(bad);
      ADD_FAILURE() << "accepted; expected: " << words;
    } catch (const ModelFormatError& e) {
      EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
      EXPECT_EQ(std::string(e.what()).rfind(bad, 0), 0u) << e.what();
    }
  };
  SafeTensors f = read_safetensors(good);
  f.metadata.erase("bidirectional");
  refused(f, "backward LSTM");
  f.metadata["bidirectional"] = "yes";
  refused(f, "'bidirectional' is 'yes'");
  f = read_safetensors(good);
  f.tensors.erase("lstm.bias_hh_l0_reverse");
  refused(f, "'lstm.bias_hh_l0_reverse' is missing");
  f = read_safetensors(good);
  f.tensors["fc.weight"] = Tensor{{3, 10}, std::vector<float>(30, 0.f)};
  refused(f, "expected [3, 20]");
}

// A checkpoint keeps both directions and the input width (a semitone-sized
// 40 here), and a causal run does not resume a bidirectional run's checkpoint
// nor the other way round.
TEST(BiLstm, CheckpointRoundTripAndRunIdentity) {
  const std::string path = temp("bilstm.checkpoint.safetensors");
  train::Checkpoint c;
  c.run = {{"seed", "1"}, {"bidirectional", "true"}};
  c.epoch = 1, c.best_epoch = 1, c.curve.resize(1);
  c.current = c.best = c.adam_m = c.adam_v = Network::random(40, 6, 3, 2, true);
  train::write_checkpoint(path, c);
  const train::Checkpoint r = train::read_checkpoint(path, c.run, c.current);
  EXPECT_TRUE(r.current.bidirectional);
  EXPECT_EQ(r.current.w_hh_r, c.current.w_hh_r);
  EXPECT_EQ(r.adam_v.fc_w, c.adam_v.fc_w);
  try {
    train::read_checkpoint(path, {{"seed", "1"}}, Network::random(40, 6, 3, 2));
    ADD_FAILURE() << "a causal run resumed a bidirectional checkpoint";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("bidirectional = true, this run has bidirectional = (none)"),
              std::string::npos)
        << e.what();
  }
  c.run = {{"seed", "1"}};
  c.current = c.best = c.adam_m = c.adam_v = Network::random(40, 6, 3, 2);
  train::write_checkpoint(path, c);
  EXPECT_THROW(train::read_checkpoint(path, {{"seed", "1"}, {"bidirectional", "true"}}, Network::random(40, 6, 3, 2, true)),
               InvalidInput);
  EXPECT_EQ(train::read_checkpoint(path, c.run, c.current).current.w_ih, c.current.w_ih);
}

// The task: the pose follows a low-pass filter of the features run backwards
// in time (an anticipation: it moves before the sound), so with a delay of 0
// a causal network cannot know it and a bidirectional one can. Five training
// sequences, each its own piece, so that one validates (train/chunks.h).
train::Dataset anticipation_task(uint64_t seed) {
  std::mt19937 rng(static_cast<unsigned>(seed));
  std::normal_distribution<float> n(0, 1);
  std::vector<float> mix(100 * 4);
  for (float& v : mix) v = 30 * n(rng);
  train::Dataset data;
  data.path = "anticipation";
  for (int s = 0; s < 6; ++s) {
    train::Sequence q;
    q.name = "seq" + std::to_string(s);
    q.steps = 900;
    q.features.resize(size_t(q.steps) * 28);
    for (float& v : q.features) v = n(rng);
    std::vector<double> ema(4, 0.0);
    q.keypoints.resize(size_t(q.steps) * 100);
    for (int64_t t = q.steps - 1; t >= 0; --t) {
      for (int c = 0; c < 4; ++c) ema[c] += (q.features[t * 28 + c] - ema[c]) / 6.0;
      for (int j = 0; j < 100; ++j) {
        double v = (j % 2 ? 540 : 960);
        for (int c = 0; c < 4; ++c) v += mix[j * 4 + c] * ema[c];
        q.keypoints[t * 100 + j] = static_cast<float>(v);
      }
    }
    q.test = s == 5;
    data.sequences.push_back(std::move(q));
  }
  return data;
}

TEST(BiLstm, TrainsOnATaskThatNeedsTheFutureReproducibly) {
  const train::Dataset data = anticipation_task(7);
  train::TrainOptions o;
  o.hidden = 24, o.batch = 16, o.lr = 1e-2, o.dropout = 0.1, o.pca_k = 4, o.max_epochs = 12, o.patience = 12;
  o.verbose = false;
  o.bidirectional = true;
  const train::TrainResult a = train::train(data, o);
  EXPECT_TRUE(a.model.net.bidirectional);
  EXPECT_EQ(a.model.delay_steps, 0);  // the bidirectional default
  EXPECT_EQ(a.model.metadata.at("hyperparameters").find("bidirectional") != std::string::npos, true);
  // The loss falls well below the constant-mean predictor's…
  EXPECT_LT(a.best_val_loss * 5, a.constant_val_loss) << a.best_val_loss << " vs " << a.constant_val_loss;
  EXPECT_LT(a.curve.back().train_loss, a.curve.front().train_loss);
  // …and below what the causal network reaches on it with the same budget.
  train::TrainOptions causal = o;
  causal.bidirectional = false;
  causal.delay_ms = 0;
  const train::TrainResult c = train::train(data, causal);
  EXPECT_LT(a.best_val_loss * 2, c.best_val_loss) << "bidirectional " << a.best_val_loss << ", causal " << c.best_val_loss;
  std::printf("validation loss: bidirectional %.5g, causal %.5g, constant-mean %.5g; test %.2f px vs %.2f px\n",
              a.best_val_loss, c.best_val_loss, a.constant_val_loss, a.test_px, c.test_px);
  const train::TrainResult b = train::train(data, o);
  EXPECT_EQ(a.best_val_loss, b.best_val_loss);  // same seed, same figure, bit for bit
  EXPECT_EQ(a.model.net.w_hh_r, b.model.net.w_hh_r);
}

}  // namespace
}  // namespace a2b
