// Training: the backward pass against finite differences, and "it learns" on a
// synthetic task with a known answer (DESIGN.md, issue 3 "Must show").
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <random>
#include <set>

#include "common/error.h"
#include "model/model.h"
#include "train/chunks.h"
#include "train/dataset.h"
#include "train/lstm_train.h"
#include "train/plot.h"
#include "train/trainer.h"

namespace a2b::train {
namespace {

Batch random_batch(int B, int T, int I, int K, int delay, uint64_t seed) {
  std::mt19937 rng(static_cast<unsigned>(seed));
  std::normal_distribution<float> n(0, 1);
  Batch b;
  b.size = B, b.steps = T;
  b.x.resize(size_t(B) * T * I), b.target.resize(size_t(B) * T * K), b.mask.assign(size_t(B) * T, 1.f);
  for (float& v : b.x) v = n(rng);
  for (float& v : b.target) v = n(rng);
  for (int s = 0; s < B; ++s)
    for (int t = 0; t < delay; ++t) b.mask[size_t(s) * T + t] = 0;
  return b;
}

// Directional derivative per tensor: (L(w + εv) − L(w − εv)) / 2ε against g·v
// for a random direction v (ε = 1e-2, 1 % tolerance).
void expect_gradients_match_finite_differences(float velocity_weight) {
  const int I = 5, H = 7, K = 3;
  Network net = Network::random(I, H, K, 3);
  for (float& v : net.w_hh) v *= 3;  // a livelier recurrence than the initialisation
  const Batch b = random_batch(4, 9, I, K, 2, 4);
  LstmTrainer tr(I, H, K, false, velocity_weight);
  Network grad;
  tr.loss_and_gradients(net, b, 0.0f, 0, &grad);
  std::mt19937 rng(5);
  std::normal_distribution<float> n(0, 1);
  const char* names[] = {"w_ih", "w_hh", "b_ih", "b_hh", "fc_w", "fc_b"};
  for (int which = 0; which < 6; ++which) {
    auto tensor = [which](Network& x) -> std::vector<float>& {
      std::vector<float>* t[] = {&x.w_ih, &x.w_hh, &x.b_ih, &x.b_hh, &x.fc_w, &x.fc_b};
      return *t[which];
    };
    std::vector<float> v(tensor(net).size());
    for (float& x : v) x = n(rng);
    double analytic = 0;
    for (size_t i = 0; i < v.size(); ++i) analytic += double(tensor(grad)[i]) * v[i];
    const float eps = 1e-2f;
    Network plus = net, minus = net;
    for (size_t i = 0; i < v.size(); ++i) tensor(plus)[i] += eps * v[i], tensor(minus)[i] -= eps * v[i];
    const double numeric = (double(tr.loss(plus, b)) - double(tr.loss(minus, b))) / (2 * eps);
    EXPECT_NEAR(numeric, analytic, 1e-2 * std::abs(analytic) + 1e-5) << names[which];
  }
}

TEST(TrainBackward, MatchesFiniteDifferences) { expect_gradients_match_finite_differences(0); }

TEST(TrainBackward, MatchesFiniteDifferencesWithTheVelocityTerm) { expect_gradients_match_finite_differences(2); }

// The velocity term is the error of Δy: zero for a prediction off the target by
// a constant, and λ · mean (Δy − Δtarget)² over the pairs of counted steps.
TEST(TrainLoss, VelocityTermIsTheErrorOfTheStepToStepChange) {
  const int I = 2, H = 3, K = 2;
  const Network net = Network::random(I, H, K, 7);
  Batch b = random_batch(2, 6, I, K, 1, 8);
  LstmTrainer plain(I, H, K), with_velocity(I, H, K, false, 4);
  std::vector<float> y;
  const float position = plain.loss(net, b, &y);
  // Targets = the prediction + 1: the same position error, no velocity error.
  Batch shifted = b;
  for (size_t i = 0; i < y.size(); ++i) shifted.target[i] = y[i] + 1;
  EXPECT_NEAR(with_velocity.loss(net, shifted), plain.loss(net, shifted), 1e-6);
  EXPECT_NEAR(plain.loss(net, shifted), 1.0, 1e-6);
  // By hand on the random targets: pairs (t, t − 1) with both steps counted.
  double v = 0, pairs = 0;
  for (int s = 0; s < b.size; ++s)
    for (int t = 1; t < b.steps; ++t) {
      const size_t r = size_t(s) * b.steps + t;
      if (b.mask[r] == 0 || b.mask[r - 1] == 0) continue;
      ++pairs;
      for (int j = 0; j < K; ++j) {
        const double d = (y[r * K + j] - y[(r - 1) * K + j]) - (b.target[r * K + j] - b.target[(r - 1) * K + j]);
        v += d * d;
      }
    }
  EXPECT_NEAR(with_velocity.loss(net, b), position + 4 * v / (pairs * K), 1e-5);
}

// The task: features are AR(1) noise; the pose at step s is a fixed linear map
// of an exponential moving average (a low-pass filter, time constant 8 steps)
// of the features at step s + d, so the network, having heard d steps ahead,
// can name it exactly.
Dataset synthetic_task(uint64_t seed) {
  std::mt19937 rng(static_cast<unsigned>(seed));
  std::normal_distribution<float> n(0, 1);
  const int d = delay_steps(24);  // 2
  std::vector<float> mix(100 * 4);
  for (float& v : mix) v = 30 * n(rng);
  Dataset data;
  data.path = "synthetic";
  for (int s = 0; s < 4; ++s) {
    Sequence q;
    q.name = "seq" + std::to_string(s);
    q.steps = 2400;
    q.features.resize(size_t(q.steps) * 28);
    std::vector<float> prev(28, 0.f);
    for (int64_t t = 0; t < q.steps; ++t)
      for (int j = 0; j < 28; ++j) prev[j] = q.features[t * 28 + j] = 0.8f * prev[j] + n(rng);
    std::vector<double> ema(4, 0.0), lp(size_t(q.steps) * 4);
    for (int64_t t = 0; t < q.steps; ++t)
      for (int c = 0; c < 4; ++c) {
        ema[c] += (q.features[t * 28 + c] - ema[c]) / 8.0;
        lp[t * 4 + c] = ema[c];
      }
    q.keypoints.resize(size_t(q.steps) * 100);
    for (int64_t t = 0; t < q.steps; ++t) {
      const int64_t src = std::min<int64_t>(t + d, q.steps - 1);
      for (int j = 0; j < 100; ++j) {
        double v = (j % 2 ? 540 : 960);
        for (int c = 0; c < 4; ++c) v += mix[j * 4 + c] * lp[src * 4 + c];
        q.keypoints[t * 100 + j] = static_cast<float>(v);
      }
    }
    data.sequences.push_back(std::move(q));
  }
  return data;
}

// A network and a schedule that learn synthetic_task in a second.
TrainOptions options_for_the_task() {
  TrainOptions o;
  o.hidden = 32, o.batch = 16, o.lr = 1e-2, o.dropout = 0, o.pca_k = 4, o.max_epochs = 25, o.patience = 25;
  o.verbose = false;
  return o;
}

TEST(Train, LearnsADelayedLowPassTaskReproducibly) {
  const Dataset data = synthetic_task(7);
  TrainOptions o = options_for_the_task();
  const TrainResult a = train(data, o);
  EXPECT_EQ(a.model.delay_steps, 2);
  EXPECT_EQ(a.model.k(), 4);
  EXPECT_NE(a.model.metadata.at("hyperparameters").find(" validation=pieces"), std::string::npos);
  EXPECT_LT(a.best_val_loss * 10, a.constant_val_loss)
      << "validation " << a.best_val_loss << " vs constant-mean " << a.constant_val_loss;
  std::printf("validation loss %.6g, constant-mean %.6g (%.0fx lower), %.2f px\n", a.best_val_loss,
              a.constant_val_loss, a.constant_val_loss / a.best_val_loss, a.best_val_px);
  const TrainResult b = train(data, o);
  EXPECT_EQ(a.best_val_loss, b.best_val_loss);  // same seed, same figure, bit for bit
  EXPECT_EQ(a.model.net.w_hh, b.model.net.w_hh);
}

// The constant-mean predictor is scored by the loss the model is: with a
// velocity term its loss grows by λ times the mean square of the targets' own
// step-to-step change, linearly in λ.
TEST(Train, ConstantMeanLossCountsTheVelocityTerm) {
  const Dataset data = synthetic_task(7);
  TrainOptions o;
  o.hidden = 8, o.batch = 16, o.pca_k = 4, o.max_epochs = 1, o.verbose = false;
  auto constant_loss = [&](double lambda) {
    o.velocity_weight = lambda;
    return train(data, o).constant_val_loss;
  };
  const double c0 = constant_loss(0), c3 = constant_loss(3), c6 = constant_loss(6);
  EXPECT_GT(c3 - c0, 1e-3 * c0);
  EXPECT_NEAR(c6 - c0, 2 * (c3 - c0), 1e-6 * c6);
}

// The cosine schedule: lr in the first epoch, half of it halfway, near 0 in
// the last; the run's model names it, and it changes what is learned.
TEST(Train, CosineLearningRateFallsFromLrTowardZero) {
  TrainOptions o;
  o.lr = 0.01, o.max_epochs = 10;
  EXPECT_EQ(lr_in_epoch(o, 1), 0.01);
  EXPECT_EQ(lr_in_epoch(o, 10), 0.01);  // constant, the paper's
  o.cosine_lr = true;
  EXPECT_NEAR(lr_in_epoch(o, 1), 0.01, 1e-15);
  EXPECT_NEAR(lr_in_epoch(o, 6), 0.005, 1e-15);
  EXPECT_NEAR(lr_in_epoch(o, 10), 0.01 * 0.5 * (1 + std::cos(M_PI * 0.9)), 1e-15);
  for (int e = 2; e <= 10; ++e) EXPECT_LT(lr_in_epoch(o, e), lr_in_epoch(o, e - 1));

  const Dataset data = synthetic_task(7);
  TrainOptions t;
  t.hidden = 8, t.batch = 16, t.pca_k = 4, t.max_epochs = 2, t.verbose = false;
  const TrainResult constant = train(data, t);
  t.cosine_lr = true;
  const TrainResult cosine = train(data, t);
  EXPECT_EQ(constant.curve[0].val_loss, cosine.curve[0].val_loss);  // epoch 1: the same lr
  EXPECT_NE(constant.curve[1].val_loss, cosine.curve[1].val_loss);  // epoch 2: half of it
  EXPECT_NE(cosine.model.metadata.at("hyperparameters").find("lr_schedule=cosine"), std::string::npos);
  EXPECT_EQ(constant.model.metadata.at("hyperparameters").find("lr_schedule"), std::string::npos);
}

// The moving average of the weights: β_t = min(β, (1 + t) / (10 + t)), so the
// first updates move it most; then about 1 / (1 − β) steps are averaged.
TEST(Train, WeightAverageFollowsTheWeightsWithAWarmUp) {
  Network avg = Network::random(3, 2, 2, 1), net = avg;
  for (NetworkTensor& t : avg.tensors()) std::fill(t.values->begin(), t.values->end(), 0.f);
  for (NetworkTensor& t : net.tensors()) std::fill(t.values->begin(), t.values->end(), 1.f);
  update_weight_average(avg, net, 0.99, 0);  // β_0 = 0.1
  EXPECT_FLOAT_EQ(avg.w_hh[0], 0.9f);
  update_weight_average(avg, net, 0.99, 1000);  // β = 0.99
  EXPECT_FLOAT_EQ(avg.fc_b[1], 0.9f + 0.01f * 0.1f);
}

// With --ema-decay the optimiser takes the same steps (the training loss is
// the same, bit for bit), but what is validated and kept is the average: the
// validation losses differ, the model file names the decay, and the average
// still learns the task.
TEST(Train, WeightAverageIsWhatIsValidatedAndKept) {
  const Dataset data = synthetic_task(7);
  TrainOptions o = options_for_the_task();
  const TrainResult plain = train(data, o);
  o.ema_decay = 0.9;
  const TrainResult averaged = train(data, o);
  ASSERT_EQ(plain.curve.size(), averaged.curve.size());
  for (size_t e = 0; e < plain.curve.size(); ++e) {
    EXPECT_EQ(plain.curve[e].train_loss, averaged.curve[e].train_loss) << "epoch " << e + 1;
    EXPECT_NE(plain.curve[e].val_loss, averaged.curve[e].val_loss) << "epoch " << e + 1;
  }
  EXPECT_NE(plain.model.net.w_hh, averaged.model.net.w_hh);
  EXPECT_NE(averaged.model.metadata.at("hyperparameters").find("ema_decay=0.9"), std::string::npos);
  EXPECT_LT(averaged.best_val_loss * 10, averaged.constant_val_loss);
  std::printf("validation loss %.6g plain, %.6g averaged (β 0.9)\n", plain.best_val_loss, averaged.best_val_loss);
  o.ema_decay = 1;
  EXPECT_THROW(train(data, o), InvalidInput);
}

// Validation holds out whole pieces: 12 pieces of two renders each (4 and 5
// chunks), each piece's chunks on one side only, a fifth of them validating.
TEST(Chunks, ValidationHoldsOutWholePieces) {
  Dataset data;
  data.path = "pieces";
  for (int p = 0; p < 12; ++p)
    for (int r = 0; r < 2; ++r) {
      Sequence q;
      q.name = "piece" + std::to_string(p) + "_" + std::to_string(r);
      q.piece = "piece" + std::to_string(p);
      q.steps = r == 0 ? 240 : 300 + 59;  // 4 and 5 whole chunks of 60
      data.sequences.push_back(q);
    }
  data.sequences.push_back(Sequence{"held_out_test", "piece0", 600, {}, {}, true});
  const ChunkSplit split = split_chunks(data, 60, 0.2, 1);
  std::map<std::string, int> side;  // piece → 1 train, 2 validation (3: both)
  for (const ChunkRef& c : split.train) side[data.sequences[c.seq].piece] |= 1;
  for (const ChunkRef& c : split.validation) side[data.sequences[c.seq].piece] |= 2;
  for (const auto& [piece, s] : side) EXPECT_NE(s, 3) << piece << " is on both sides";
  for (const ChunkRef& c : split.validation) EXPECT_FALSE(data.sequences[c.seq].test);
  EXPECT_EQ(split.train.size() + split.validation.size(), 12u * 9);
  EXPECT_EQ(split.validation.size(), 3u * 9);  // round(108 · 0.2) = 22 chunks: three pieces
  EXPECT_NE(split_chunks(data, 60, 0.2, 2).validation[0].seq, split.validation[0].seq);  // the seed chooses

  // Without pieces each sequence is its own; one piece splits its chunks.
  for (Sequence& q : data.sequences) q.piece.clear();
  std::map<int, int> seq_side;
  const ChunkSplit by_sequence = split_chunks(data, 60, 0.2, 1);
  for (const ChunkRef& c : by_sequence.train) seq_side[c.seq] |= 1;
  for (const ChunkRef& c : by_sequence.validation) seq_side[c.seq] |= 2;
  for (const auto& [seq, s] : seq_side) EXPECT_NE(s, 3) << data.sequences[seq].name;
  Dataset one;
  one.path = "one-piece";
  one.sequences = {Sequence{"a", "same", 600, {}, {}, false}, Sequence{"b", "same", 600, {}, {}, false}};
  const ChunkSplit chunks = split_chunks(one, 60, 0.2, 1);
  EXPECT_EQ(chunks.train.size(), 16u);
  EXPECT_EQ(chunks.validation.size(), 4u);
  std::set<int> validating;
  for (const ChunkRef& c : chunks.validation) validating.insert(c.seq);
  EXPECT_EQ(validating.size(), 2u);  // chunks of both sequences: a shuffle of chunks, not of sequences
  // Chunks asked for: the pieces are ignored, and a piece's chunks validate beside its trained ones.
  const ChunkSplit mixed = split_chunks(data, 60, 0.2, 1, false);
  EXPECT_EQ(mixed.validation.size(), 22u);  // round(108 · 0.2)
  std::map<int, int> mixed_side;
  for (const ChunkRef& c : mixed.train) mixed_side[c.seq] |= 1;
  for (const ChunkRef& c : mixed.validation) mixed_side[c.seq] |= 2;
  EXPECT_TRUE(std::any_of(mixed_side.begin(), mixed_side.end(), [](const auto& kv) { return kv.second == 3; }));
  // …and it is the split before session 15, chunk for chunk (the shipped piano model was trained on it):
  // every chunk in sequence order, shuffled by the seed, the last round(n · 0.2) validating.
  std::vector<ChunkRef> old;
  for (int s = 0; s < static_cast<int>(data.sequences.size()); ++s)
    if (!data.sequences[s].test)
      for (int64_t a = 0; a + 60 <= data.sequences[s].steps; a += 60) old.push_back({s, a});
  shuffle(old, 1);
  auto same = [](const std::vector<ChunkRef>& x, std::vector<ChunkRef>::const_iterator from) {
    for (const ChunkRef& c : x) {
      if (c.seq != from->seq || c.start != from->start) return false;
      ++from;
    }
    return true;
  };
  EXPECT_TRUE(same(mixed.train, old.cbegin()));
  EXPECT_TRUE(same(mixed.validation, old.cbegin() + static_cast<long>(mixed.train.size())));
  one.sequences = {Sequence{"a", "same", 119, {}, {}, false}};
  EXPECT_THROW(split_chunks(one, 60, 0.2, 1), InvalidInput);  // one whole chunk
}

// index.json carries a sequence's piece when it is not the sequence's own name.
TEST(Chunks, DatasetsKeepEachSequencesPiece) {
  const std::string folder = ::testing::TempDir() + "pieces-dataset";
  Dataset d;
  for (const char* piece : {"bach.mid", ""}) {
    Sequence q;
    q.name = std::string("take") + (*piece ? "1" : "2"), q.piece = piece, q.steps = 3;
    q.features.assign(3 * 28, 1.f), q.keypoints.assign(3 * 100, 2.f);
    d.sequences.push_back(q);
  }
  write_dataset(folder, d);
  const Dataset back = read_dataset(folder);
  EXPECT_EQ(back.sequences[0].piece, "bach.mid");
  EXPECT_EQ(back.sequences[1].piece, "take2");
}

TEST(Train, DelayRoundsToNearestStep) {
  EXPECT_EQ(delay_steps(24), 2);  // 2.304 steps
  EXPECT_EQ(delay_steps(0), 0);
  EXPECT_EQ(delay_steps(100), 10);  // 9.6 steps
}

TEST(Plot, PngHasSignatureAndChunks) {
  std::vector<uint8_t> rgb(3 * 4 * 2, 200);
  const std::string png = encode_png(rgb, 4, 2);
  EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  EXPECT_EQ(png.substr(12, 4), "IHDR");
  EXPECT_EQ(png.substr(png.size() - 8, 4), "IEND");
}

}  // namespace
}  // namespace a2b::train
