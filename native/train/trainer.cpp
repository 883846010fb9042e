#include "train/trainer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include <Eigen/Dense>

#include "common/atomic_file.h"
#include "common/error.h"
#include "common/splitmix64.h"
#include "train/checkpoint.h"
#include "train/lstm_train.h"
#include "train/plot.h"

namespace a2b::train {

namespace {

template <class T>
void shuffle(std::vector<T>& v, uint64_t seed) {
  uint64_t s = seed;
  for (size_t i = v.size(); i > 1; --i) std::swap(v[i - 1], v[splitmix64(s) % i]);
}

struct ChunkRef {
  int seq;
  int64_t start;
};

// Everything a batch needs, precomputed per sequence: normalised inputs and
// normalised PCA targets.
struct Prepared {
  std::vector<std::vector<float>> x, y;  // [steps × 28], [steps × k]
};

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

}  // namespace

int delay_steps(double delay_ms) { return static_cast<int>(std::lround(delay_ms * 96.0 / 1000.0)); }

TrainResult train(const Dataset& data, TrainOptions o) {
  if (o.instrument != "piano" && o.instrument != "violin")
    throw InvalidInput("option --instrument: '" + o.instrument + "' is not one of piano, violin");
  if (o.lr <= 0) o.lr = o.instrument == "violin" ? 2e-3 : 1e-3;
  if (o.dropout < 0) o.dropout = o.instrument == "violin" ? 0.15 : 0.1;
  if (!(o.dropout < 1)) throw InvalidInput("option --dropout must be below 1");
  const int d = delay_steps(o.delay_ms);
  if (d >= o.seq_len) throw InvalidInput("the delay (" + std::to_string(d) + " steps) must be shorter than --seq-len");
  const int I = 28, H = o.hidden, L = o.seq_len;

  // Chunks of the training sequences, split 80/20 by a seeded shuffle.
  std::vector<ChunkRef> chunks;
  for (int s = 0; s < static_cast<int>(data.sequences.size()); ++s)
    if (!data.sequences[s].test)
      for (int64_t a = 0; a + L <= data.sequences[s].steps; a += L) chunks.push_back({s, a});
  if (chunks.size() < 2)
    throw InvalidInput(data.path + ": the training sequences give " + std::to_string(chunks.size()) +
                       " chunks of " + std::to_string(L) + " steps; at least 2 are needed");
  shuffle(chunks, o.seed);
  const size_t n_val = std::max<size_t>(1, static_cast<size_t>(std::lround(chunks.size() * o.val_fraction)));
  std::vector<ChunkRef> val(chunks.end() - n_val, chunks.end()), tr(chunks.begin(), chunks.end() - n_val);

  // Normalisation and PCA from the training chunks only.
  Eigen::VectorXd fsum = Eigen::VectorXd::Zero(I), fsq = Eigen::VectorXd::Zero(I), ksum = Eigen::VectorXd::Zero(100);
  Eigen::MatrixXd kk = Eigen::MatrixXd::Zero(100, 100);
  double frames = 0;
  for (const ChunkRef& c : tr) {
    const Sequence& q = data.sequences[c.seq];
    for (int64_t t = c.start; t < c.start + L; ++t) {
      Eigen::Map<const Eigen::VectorXf> f(q.features.data() + t * I, I), k(q.keypoints.data() + t * 100, 100);
      fsum += f.cast<double>(), fsq += f.cast<double>().cwiseAbs2(), ksum += k.cast<double>();
      kk.selfadjointView<Eigen::Lower>().rankUpdate(k.cast<double>());
      frames += 1;
    }
  }
  Model m;
  m.net = Network::random(I, H, 1, o.seed);  // output size fixed below, once k is known
  m.input_mean.resize(I), m.input_std.resize(I);
  for (int j = 0; j < I; ++j) {
    const double mean = fsum[j] / frames, var = std::max(0.0, fsq[j] / frames - mean * mean);
    m.input_mean[j] = static_cast<float>(mean);
    m.input_std[j] = static_cast<float>(var > 1e-12 ? std::sqrt(var) : 1.0);
  }
  const Eigen::VectorXd kmean = ksum / frames;
  Eigen::MatrixXd cov = kk.selfadjointView<Eigen::Lower>();
  cov = cov / frames - kmean * kmean.transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(cov);
  const Eigen::VectorXd values = eig.eigenvalues().reverse().cwiseMax(0.0);
  const Eigen::MatrixXd vectors = eig.eigenvectors().rowwise().reverse();
  const double total = std::max(values.sum(), 1e-300);
  int K = o.pca_k;
  if (K <= 0) {
    double acc = 0;
    for (K = 0; K < 100;) {
      acc += values[K++];
      if (acc >= o.pca_variance * total) break;
    }
  }
  K = std::min(K, 100);
  m.pca_mean.assign(100, 0.f);
  for (int j = 0; j < 100; ++j) m.pca_mean[j] = static_cast<float>(kmean[j]);
  m.pca_components.assign(size_t(K) * 100, 0.f);
  for (int c = 0; c < K; ++c) {
    Eigen::VectorXd v = vectors.col(c);
    Eigen::Index big;
    v.cwiseAbs().maxCoeff(&big);
    if (v[big] < 0) v = -v;  // deterministic sign: the largest entry is positive
    for (int j = 0; j < 100; ++j) m.pca_components[size_t(c) * 100 + j] = static_cast<float>(v[j]);
  }
  const double explained = values.head(K).sum() / total;
  m.net = Network::random(I, H, K, o.seed);
  m.delay_steps = d;

  // Coefficients of every frame; one shared scale for all coefficients (so the
  // loss stays proportional to the squared pixel error) and a mean per coefficient.
  Prepared p;
  p.x.resize(data.sequences.size()), p.y.resize(data.sequences.size());
  std::vector<double> csum(K, 0.0);
  double csq = 0;
  for (size_t s = 0; s < data.sequences.size(); ++s) {
    const Sequence& q = data.sequences[s];
    p.x[s].resize(size_t(q.steps) * I), p.y[s].resize(size_t(q.steps) * K);
    for (int64_t t = 0; t < q.steps; ++t) {
      for (int j = 0; j < I; ++j)
        p.x[s][t * I + j] = (q.features[t * I + j] - m.input_mean[j]) / m.input_std[j];
      for (int c = 0; c < K; ++c) {
        double v = 0;
        for (int j = 0; j < 100; ++j) v += (q.keypoints[t * 100 + j] - kmean[j]) * m.pca_components[size_t(c) * 100 + j];
        p.y[s][t * K + c] = static_cast<float>(v);
      }
    }
  }
  for (const ChunkRef& c : tr)
    for (int64_t t = c.start; t < c.start + L; ++t)
      for (int j = 0; j < K; ++j) {
        const double v = p.y[c.seq][t * K + j];
        csum[j] += v, csq += v * v;
      }
  m.output_mean.resize(K), m.output_std.assign(K, 0.f);
  double var = csq / (frames * K);  // about the PCA mean, around which coefficients are centred
  for (int j = 0; j < K; ++j) m.output_mean[j] = static_cast<float>(csum[j] / frames);
  const float ostd = static_cast<float>(std::sqrt(std::max(var, 1e-12)));
  m.output_std.assign(K, ostd);
  m.shared_output_std = true;
  for (auto& y : p.y)
    for (size_t i = 0; i < y.size(); ++i) y[i] = (y[i] - m.output_mean[i % K]) / ostd;

  // Batch assembly: x[τ] at step a + τ, target[τ] = pose at a + τ − d, masked for τ < d.
  auto fill = [&](const std::vector<ChunkRef>& list, size_t begin, size_t end, Batch& b) {
    b.size = static_cast<int>(end - begin), b.steps = L;
    b.x.resize(size_t(b.size) * L * I), b.target.assign(size_t(b.size) * L * K, 0.f), b.mask.assign(size_t(b.size) * L, 0.f);
    for (size_t i = begin; i < end; ++i) {
      const ChunkRef& c = list[i];
      const size_t r = i - begin;
      std::copy_n(p.x[c.seq].begin() + c.start * I, size_t(L) * I, b.x.begin() + r * L * I);
      for (int t = d; t < L; ++t) {
        std::copy_n(p.y[c.seq].begin() + (c.start + t - d) * K, K, b.target.begin() + (r * L + t) * K);
        b.mask[r * L + t] = 1;
      }
    }
  };
  // Pixel error of the outputs just computed for list[begin, end): Σ over masked frames.
  auto pixel_error = [&](const LstmTrainer& tr_, const std::vector<ChunkRef>& list, size_t begin, size_t end) {
    double sum = 0;
    std::vector<float> coeffs(K);
    for (size_t i = begin; i < end; ++i) {
      const ChunkRef& c = list[i];
      const Sequence& q = data.sequences[c.seq];
      for (int t = d; t < L; ++t) {
        const float* y = tr_.output_row(static_cast<int>(i - begin), t);
        const float* truth = q.keypoints.data() + (c.start + t - d) * 100;
        double e = 0;
        for (int j = 0; j < 100; ++j) {
          double v = m.pca_mean[j];
          for (int k = 0; k < K; ++k) v += (y[k] * ostd + m.output_mean[k]) * m.pca_components[size_t(k) * 100 + j];
          e += (v - truth[j]) * (v - truth[j]);
        }
        sum += std::sqrt(e / 100);
      }
    }
    return sum;
  };

  LstmTrainer trainer(I, H, K);
  Adam adam(m.net, o.lr);
  TrainResult result;
  result.train_chunks = static_cast<int>(tr.size()), result.val_chunks = static_cast<int>(val.size());
  {
    double s = 0, n = 0;  // the constant-mean predictor outputs 0 in normalised units
    Batch b;
    fill(val, 0, val.size(), b);
    for (size_t i = 0; i < b.target.size(); ++i) s += b.mask[i / K] * double(b.target[i]) * b.target[i], n += b.mask[i / K];
    result.constant_val_loss = s / n;
  }
  if (o.verbose)
    std::fprintf(stderr,
                 "a2b: train: %zu train / %zu validation chunks of %d steps, PCA k = %d (%.1f %% of the variance), "
                 "delay %d steps, lr %g, dropout %g; constant-mean validation loss %.5f\n",
                 tr.size(), val.size(), L, K, 100 * explained, d, o.lr, o.dropout, result.constant_val_loss);

  auto evaluate = [&](const Network& net, double* px) {
    double loss = 0, pxs = 0, frames_ = 0;
    Batch b;
    for (size_t i = 0; i < val.size(); i += o.batch) {
      const size_t e = std::min(val.size(), i + o.batch);
      fill(val, i, e, b);
      loss += trainer.loss(net, b) * double(e - i);
      pxs += pixel_error(trainer, val, i, e);
      frames_ += double(e - i) * (L - d);
    }
    *px = pxs / frames_;
    return loss / double(val.size());
  };

  auto metadata = [&](Model& mm, const EpochReport& r) {
    mm.metadata["instrument"] = o.instrument;
    mm.metadata["training_command"] = o.command;
    mm.metadata["dataset"] = data.path;
    mm.metadata["dataset_hash"] = data.hash;
    mm.metadata["pca_variance"] = fmt("%.4f", explained);
    mm.metadata["hyperparameters"] = "hidden=" + std::to_string(H) + " seq_len=" + std::to_string(L) + " batch=" +
                                     std::to_string(o.batch) + " lr=" + fmt("%g", o.lr) + " dropout=" +
                                     fmt("%g", o.dropout) + " clip=" + fmt("%g", o.clip) + " seed=" +
                                     std::to_string(o.seed) + " delay_ms=" + fmt("%g", o.delay_ms);
    mm.metadata["epoch"] = std::to_string(r.epoch);
    mm.metadata["validation_loss"] = fmt("%.6g", r.val_loss);
    mm.metadata["validation_error_px"] = fmt("%.4f", r.val_px);
  };

  Network best = m.net, grad;
  double best_loss = INFINITY;
  int since_best = 0;
  std::vector<size_t> order(tr.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  // Each epoch shuffles the previous epoch's order with its own seed.
  auto shuffle_for_epoch = [&](int epoch) { shuffle(order, o.seed * 1000003 + epoch); };

  const std::map<std::string, std::string> run = {
      {"dataset_hash", data.hash}, {"instrument", o.instrument}, {"hidden", std::to_string(H)},
      {"seq_len", std::to_string(L)}, {"batch", std::to_string(o.batch)}, {"lr", fmt("%.17g", o.lr)},
      {"dropout", fmt("%.17g", o.dropout)}, {"delay_steps", std::to_string(d)}, {"pca_k", std::to_string(K)},
      {"val_fraction", fmt("%.17g", o.val_fraction)}, {"seed", std::to_string(o.seed)}, {"clip", fmt("%.17g", o.clip)}};
  for (const std::string* out : {&o.output, &o.checkpoint})
    if (!out->empty()) remove_stale_temp_files(*out);
  int first_epoch = 1;
  std::error_code exists_ec;
  if (!o.checkpoint.empty() && !o.restart && std::filesystem::exists(o.checkpoint, exists_ec)) {
    Checkpoint c = read_checkpoint(o.checkpoint, run, H, K);
    m.net = std::move(c.current), best = std::move(c.best);
    adam.restore(std::move(c.adam_m), std::move(c.adam_v), c.adam_steps);
    best_loss = c.best_loss, since_best = c.since_best;
    result.best_epoch = c.best_epoch, result.best_val_loss = c.best_loss, result.best_val_px = c.best_px;
    result.curve = std::move(c.curve);
    for (int e = 1; e <= c.epoch; ++e) shuffle_for_epoch(e);
    first_epoch = c.epoch + 1;
    result.resumed_after = c.epoch;
    if (o.verbose)
      std::fprintf(stderr, "a2b: train: resuming from %s after epoch %d (best epoch %d, validation %.5f)\n",
                   o.checkpoint.c_str(), c.epoch, c.best_epoch, c.best_loss);
  }
  const bool stopped_already = since_best >= o.patience;
  const auto t_start = std::chrono::steady_clock::now();
  Batch b;
  for (int epoch = first_epoch; epoch <= o.max_epochs && !stopped_already; ++epoch) {
    const auto t0 = std::chrono::steady_clock::now();
    shuffle_for_epoch(epoch);
    std::vector<ChunkRef> shuffled(tr.size());
    for (size_t i = 0; i < order.size(); ++i) shuffled[i] = tr[order[i]];
    double tl = 0, tp = 0;
    for (size_t i = 0; i < shuffled.size(); i += o.batch) {
      const size_t e = std::min(shuffled.size(), i + o.batch);
      fill(shuffled, i, e, b);
      tl += trainer.loss_and_gradients(m.net, b, static_cast<float>(o.dropout), o.seed ^ (uint64_t(epoch) << 32 | i), &grad) *
            double(e - i);
      tp += pixel_error(trainer, shuffled, i, e);
      const double norm = gradient_norm(grad);
      if (!std::isfinite(norm)) throw Error("training diverged: the gradient is not finite in epoch " + std::to_string(epoch));
      if (o.clip > 0 && norm > o.clip) scale(grad, static_cast<float>(o.clip / norm));
      adam.step(m.net, grad);
    }
    EpochReport r;
    r.epoch = epoch;
    r.train_loss = tl / double(tr.size());
    r.train_px = tp / (double(tr.size()) * (L - d));
    r.val_loss = evaluate(m.net, &r.val_px);
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    result.curve.push_back(r);
    const bool improved = r.val_loss < best_loss;
    if (improved) {
      best_loss = r.val_loss, best = m.net, since_best = 0;
      result.best_epoch = epoch, result.best_val_loss = r.val_loss, result.best_val_px = r.val_px;
      if (!o.output.empty()) {
        Model ck = m;
        metadata(ck, r);
        save_model(o.output, ck);  // atomic: the previous best stays until this one is complete
      }
    } else {
      ++since_best;
    }
    if (!o.curve.empty()) {
      std::string csv = "epoch,train_loss,val_loss,train_px,val_px,seconds\n";
      for (const EpochReport& e : result.curve)
        csv += std::to_string(e.epoch) + "," + fmt("%.6g", e.train_loss) + "," + fmt("%.6g", e.val_loss) + "," +
               fmt("%.4f", e.train_px) + "," + fmt("%.4f", e.val_px) + "," + fmt("%.3f", e.seconds) + "\n";
      AtomicFile f(o.curve + ".csv");
      f.write(csv);
      f.commit();
      std::vector<Series> s(2);
      s[0] = {{}, 0x1f77b4, "train"}, s[1] = {{}, 0xff7f0e, "validation"};
      for (const EpochReport& e : result.curve) s[0].values.push_back(e.train_loss), s[1].values.push_back(e.val_loss);
      write_curve_png(o.curve + ".png", s);
    }
    if (!o.checkpoint.empty()) {
      // Written last: the model and the curve above never run ahead of it, so
      // a run killed anywhere in this epoch redoes the epoch from here.
      Checkpoint c;
      c.run = run, c.epoch = epoch, c.current = m.net, c.best = best;
      c.adam_m = adam.first_moment(), c.adam_v = adam.second_moment(), c.adam_steps = adam.steps();
      c.best_epoch = result.best_epoch, c.best_loss = best_loss, c.best_px = result.best_val_px;
      c.since_best = since_best, c.curve = result.curve;
      write_checkpoint(o.checkpoint, c);
    }
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
    const int left = std::min(o.max_epochs - epoch, o.patience - since_best);
    if (o.verbose)
      std::fprintf(stderr,
                   "epoch %3d  train %.5f (%.2f px)  val %.5f (%.2f px)%s  %.2f s  ETA ≤ %.0f s\n", epoch,
                   r.train_loss, r.train_px, r.val_loss, r.val_px, improved ? " *" : "  ", r.seconds,
                   elapsed / (epoch - first_epoch + 1) * std::max(0, left));
    if (since_best >= o.patience) break;
  }
  m.net = best;
  m.prepare();
  metadata(m, result.curve[result.best_epoch - 1]);

  // Test error on held-out sequences: whole-recording inference, the paper's error.
  double tsum = 0, tframes = 0;
  for (const Sequence& q : data.sequences) {
    if (!q.test) continue;
    const std::vector<float> k = m.predict(q.features.data(), q.steps);
    for (int64_t t = 0; t < q.steps; ++t) {
      double e = 0;
      for (int j = 0; j < 100; ++j) e += (k[t * 100 + j] - q.keypoints[t * 100 + j]) * double(k[t * 100 + j] - q.keypoints[t * 100 + j]);
      tsum += std::sqrt(e / 100), tframes += 1;
    }
  }
  if (tframes > 0) {
    result.test_px = tsum / tframes;
    m.metadata["test_error_px"] = fmt("%.4f", result.test_px);
    if (o.verbose) std::fprintf(stderr, "a2b: train: test error %.3f px over %.0f frames\n", result.test_px, tframes);
  }
  if (!o.output.empty()) save_model(o.output, m);
  // The run is complete: its checkpoint has served (running the command
  // again trains again, from scratch).
  if (!o.checkpoint.empty()) std::filesystem::remove(o.checkpoint, exists_ec);
  result.model = std::move(m);
  return result;
}

}  // namespace a2b::train
