#include "train/trainer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "common/atomic_file.h"
#include "common/error.h"
#include "train/checkpoint.h"
#include "train/chunks.h"
#include "train/lstm_train.h"
#include "train/normalisation.h"
#include "train/plot.h"

namespace a2b::train {

namespace {

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// The paper's lr and dropout per instrument where the options leave them open.
TrainOptions checked_options(TrainOptions o) {
  if (o.instrument != "piano" && o.instrument != "violin")
    throw InvalidInput("option --instrument: '" + o.instrument + "' is not one of piano, violin");
  if (o.lr <= 0) o.lr = o.instrument == "violin" ? 2e-3 : 1e-3;
  if (o.dropout < 0) o.dropout = o.instrument == "violin" ? 0.15 : 0.1;
  if (!(o.dropout < 1)) throw InvalidInput("option --dropout must be below 1");
  if (o.ema_decay != 0 && !(o.ema_decay > 0 && o.ema_decay < 1))
    throw InvalidInput("option --ema-decay must be 0 (off) or between 0 and 1, e.g. 0.999");
  if (o.delay_ms < 0) o.delay_ms = o.bidirectional ? 0 : 24;
  const int d = delay_steps(o.delay_ms);
  if (d >= o.seq_len) throw InvalidInput("the delay (" + std::to_string(d) + " steps) must be shorter than --seq-len");
  return o;
}

// Everything the epoch loop reads and updates.
struct Run {
  Run(const Dataset& data_, const TrainOptions& o_, ChunkSplit chunks_, Prepared p_, Model m_, double explained_)
      : data(data_), o(o_), L(o_.seq_len), d(m_.delay_steps), K(p_.k), chunks(std::move(chunks_)), p(std::move(p_)),
        m(std::move(m_)), explained(explained_), trainer(p.input, o.hidden, K, o_.bidirectional, static_cast<float>(o_.velocity_weight)), adam(m.net, o.lr), best(m.net) {
    if (o.ema_decay > 0) average = m.net;
  }
  const Dataset& data;
  const TrainOptions& o;
  int L, d, K;
  ChunkSplit chunks;
  Prepared p;
  Model m;
  double explained;
  LstmTrainer trainer;
  Adam adam;
  TrainResult result;
  Network best, grad;
  Network average;  // the weights' moving average (--ema-decay), else empty
  double best_loss = INFINITY;
  int since_best = 0;
  std::vector<size_t> order;  // the training chunks' order, reshuffled every epoch
  std::map<std::string, std::string> identity;  // what makes a checkpoint belong to this run
};

// The weights an epoch is judged by and, when best, kept: the moving
// average with --ema-decay, else the optimiser's own.
const Network& judged_weights(const Run& r) { return r.o.ema_decay > 0 ? r.average : r.m.net; }

// Each epoch shuffles the previous epoch's order with its own seed.
void shuffle_for_epoch(Run& r, int epoch) { shuffle(r.order, r.o.seed * 1000003 + epoch); }

// The paper's error summed over the masked frames of list[begin, end), from
// the outputs the trainer has just computed for them.
double pixel_error_sum(const Run& r, const std::vector<ChunkRef>& list, size_t begin, size_t end) {
  const Model& m = r.m;
  const int K = r.K, D = kKeypointDim;
  const float ostd = m.output_std[0];
  double sum = 0;
  for (size_t i = begin; i < end; ++i) {
    const ChunkRef& c = list[i];
    const Sequence& q = r.data.sequences[c.seq];
    for (int t = r.d; t < r.L; ++t) {
      const float* y = r.trainer.output_row(static_cast<int>(i - begin), t);
      const float* truth = q.keypoints.data() + (c.start + t - r.d) * D;
      double e = 0;
      for (int j = 0; j < D; ++j) {
        double v = m.pca_mean[j];
        for (int k = 0; k < K; ++k) v += (y[k] * ostd + m.output_mean[k]) * m.pca_components[size_t(k) * D + j];
        e += (v - truth[j]) * (v - truth[j]);
      }
      sum += std::sqrt(e / D);
    }
  }
  return sum;
}

// Validation loss of `net` (and its pixel error in *px), in batches.
double validate(Run& r, const Network& net, double* px) {
  const std::vector<ChunkRef>& val = r.chunks.validation;
  double loss = 0, pxs = 0, frames = 0;
  Batch b;
  for (size_t i = 0; i < val.size(); i += r.o.batch) {
    const size_t e = std::min(val.size(), i + r.o.batch);
    fill_batch(r.p, val, i, e, r.L, r.d, b);
    loss += r.trainer.loss(net, b) * double(e - i);
    pxs += pixel_error_sum(r, val, i, e);
    frames += double(e - i) * (r.L - r.d);
  }
  *px = pxs / frames;
  return loss / double(val.size());
}

// The validation loss of the constant-mean predictor, which outputs 0 in
// normalised units: a network of zeros does (its LSTM's h stays 0), so the
// trainer's own loss, velocity term included, scores it as it scores the model.
double constant_mean_loss(Run& r) {
  double px = 0;
  return validate(r, zeros_like(r.m.net), &px);
}

// One pass over the training chunks in this epoch's order: Adam steps with
// gradient-norm clipping; the report's training loss and pixel error.
EpochReport train_epoch(Run& r, int epoch) {
  const TrainOptions& o = r.o;
  r.adam.lr = lr_in_epoch(o, epoch);
  const std::vector<ChunkRef>& tr = r.chunks.train;
  shuffle_for_epoch(r, epoch);
  std::vector<ChunkRef> shuffled(tr.size());
  for (size_t i = 0; i < r.order.size(); ++i) shuffled[i] = tr[r.order[i]];
  double tl = 0, tp = 0;
  Batch b;
  for (size_t i = 0; i < shuffled.size(); i += o.batch) {
    const size_t e = std::min(shuffled.size(), i + o.batch);
    fill_batch(r.p, shuffled, i, e, r.L, r.d, b);
    tl += r.trainer.loss_and_gradients(r.m.net, b, static_cast<float>(o.dropout), o.seed ^ (uint64_t(epoch) << 32 | i),
                                       &r.grad) *
          double(e - i);
    tp += pixel_error_sum(r, shuffled, i, e);
    const double norm = gradient_norm(r.grad);
    if (!std::isfinite(norm)) throw Error("training diverged: the gradient is not finite in epoch " + std::to_string(epoch));
    if (o.clip > 0 && norm > o.clip) scale(r.grad, static_cast<float>(o.clip / norm));
    r.adam.step(r.m.net, r.grad);
    if (o.ema_decay > 0) update_weight_average(r.average, r.m.net, o.ema_decay, r.adam.steps());
  }
  EpochReport rep;
  rep.epoch = epoch;
  rep.train_loss = tl / double(tr.size());
  rep.train_px = tp / (double(tr.size()) * (r.L - r.d));
  return rep;
}

void set_metadata(const Run& r, const EpochReport& e, Model& mm) {
  const TrainOptions& o = r.o;
  mm.metadata["instrument"] = o.instrument;
  mm.metadata["training_command"] = o.command;
  mm.metadata["dataset"] = r.data.path;
  mm.metadata["dataset_hash"] = r.data.hash;
  mm.metadata["pca_variance"] = fmt("%.4f", r.explained);
  mm.metadata["hyperparameters"] = "hidden=" + std::to_string(o.hidden) + " seq_len=" + std::to_string(r.L) +
                                   " batch=" + std::to_string(o.batch) + " lr=" + fmt("%g", o.lr) +
                                   (o.cosine_lr ? " lr_schedule=cosine" : "") + " dropout=" + fmt("%g", o.dropout) + " clip=" + fmt("%g", o.clip) + " seed=" +
                                   std::to_string(o.seed) + " delay_ms=" + fmt("%g", o.delay_ms) +
                                   (o.bidirectional ? " bidirectional" : "") +
                                   (o.velocity_weight > 0 ? " velocity_weight=" + fmt("%g", o.velocity_weight) : "") +
                                   (o.ema_decay > 0 ? " ema_decay=" + fmt("%g", o.ema_decay) : "") +
                                   (o.validate_whole_pieces ? " validation=pieces" : " validation=chunks");  // older files: chunks, unnamed
  mm.metadata["epoch"] = std::to_string(e.epoch);
  mm.metadata["validation_loss"] = fmt("%.6g", e.val_loss);
  mm.metadata["validation_error_px"] = fmt("%.4f", e.val_px);
}

// <prefix>.csv and <prefix>.png of the curve so far.
void write_curve(const std::string& prefix, const std::vector<EpochReport>& curve) {
  std::string csv = "epoch,train_loss,val_loss,train_px,val_px,seconds\n";
  for (const EpochReport& e : curve)
    csv += std::to_string(e.epoch) + "," + fmt("%.6g", e.train_loss) + "," + fmt("%.6g", e.val_loss) + "," +
           fmt("%.4f", e.train_px) + "," + fmt("%.4f", e.val_px) + "," + fmt("%.3f", e.seconds) + "\n";
  AtomicFile f(prefix + ".csv");
  f.write(csv);
  f.commit();
  std::vector<Series> s(2);
  s[0] = {{}, 0x1f77b4, "train"}, s[1] = {{}, 0xff7f0e, "validation"};
  for (const EpochReport& e : curve) s[0].values.push_back(e.train_loss), s[1].values.push_back(e.val_loss);
  write_curve_png(prefix + ".png", s);
}

void save_checkpoint(const Run& r, int epoch) {
  Checkpoint c;
  c.run = r.identity, c.epoch = epoch, c.current = r.m.net, c.best = r.best, c.average = r.average;
  c.adam_m = r.adam.first_moment(), c.adam_v = r.adam.second_moment(), c.adam_steps = r.adam.steps();
  c.best_epoch = r.result.best_epoch, c.best_loss = r.best_loss, c.best_px = r.result.best_val_px;
  c.since_best = r.since_best, c.curve = r.result.curve;
  write_checkpoint(r.o.checkpoint, c);
}

// Resumes from the run's checkpoint when it exists (and not --restart);
// returns the first epoch still to train.
int resume_from_checkpoint(Run& r) {
  const TrainOptions& o = r.o;
  std::error_code ec;
  if (o.checkpoint.empty() || o.restart || !std::filesystem::exists(o.checkpoint, ec)) return 1;
  Checkpoint c = read_checkpoint(o.checkpoint, r.identity, r.m.net);
  r.m.net = std::move(c.current), r.best = std::move(c.best), r.average = std::move(c.average);
  r.adam.restore(std::move(c.adam_m), std::move(c.adam_v), c.adam_steps);
  r.best_loss = c.best_loss, r.since_best = c.since_best;
  r.result.best_epoch = c.best_epoch, r.result.best_val_loss = c.best_loss, r.result.best_val_px = c.best_px;
  r.result.curve = std::move(c.curve);
  for (int e = 1; e <= c.epoch; ++e) shuffle_for_epoch(r, e);
  r.result.resumed_after = c.epoch;
  if (o.verbose)
    std::fprintf(stderr, "a2b: train: resuming from %s after epoch %d (best epoch %d, validation %.5f)\n",
                 o.checkpoint.c_str(), c.epoch, c.best_epoch, c.best_loss);
  return c.epoch + 1;
}

// After an epoch: keeps the best weights (and writes them at once, atomically:
// the previous best stays until this one is complete), the curve and then the
// checkpoint. Returns whether the epoch improved on the best validation loss.
bool record_epoch(Run& r, const EpochReport& e) {
  r.result.curve.push_back(e);
  const bool improved = e.val_loss < r.best_loss;
  if (improved) {
    r.best_loss = e.val_loss, r.best = judged_weights(r), r.since_best = 0;
    r.result.best_epoch = e.epoch, r.result.best_val_loss = e.val_loss, r.result.best_val_px = e.val_px;
    if (!r.o.output.empty()) {
      Model ck = r.m;
      ck.net = r.best;
      set_metadata(r, e, ck);
      save_model(r.o.output, ck);
    }
  } else {
    ++r.since_best;
  }
  if (!r.o.curve.empty()) write_curve(r.o.curve, r.result.curve);
  // Written last: the model and the curve above never run ahead of it, so a
  // run killed anywhere in this epoch redoes the epoch from here.
  if (!r.o.checkpoint.empty()) save_checkpoint(r, e.epoch);
  return improved;
}

// Epochs until --epochs or until --patience epochs bring no better validation loss.
void epoch_loop(Run& r) {
  const TrainOptions& o = r.o;
  for (const std::string* out : {&o.output, &o.checkpoint})
    if (!out->empty()) remove_stale_temp_files(*out);
  const int first_epoch = resume_from_checkpoint(r);
  if (r.since_best >= o.patience) return;  // the checkpoint had stopped already
  const auto t_start = std::chrono::steady_clock::now();
  for (int epoch = first_epoch; epoch <= o.max_epochs; ++epoch) {
    const auto t0 = std::chrono::steady_clock::now();
    EpochReport e = train_epoch(r, epoch);
    e.val_loss = validate(r, judged_weights(r), &e.val_px);
    e.seconds = seconds_since(t0);
    const bool improved = record_epoch(r, e);
    const int left = std::min(o.max_epochs - epoch, o.patience - r.since_best);
    if (o.verbose)
      std::fprintf(stderr, "epoch %3d  train %.5f (%.2f px)  val %.5f (%.2f px)%s  %.2f s  ETA ≤ %.0f s\n", epoch,
                   e.train_loss, e.train_px, e.val_loss, e.val_px, improved ? " *" : "  ", e.seconds,
                   seconds_since(t_start) / (epoch - first_epoch + 1) * std::max(0, left));
    if (r.since_best >= o.patience) break;
  }
}

// Whole-recording inference on the held-out sequences: the paper's error
// over their frames (*frames of them; < 0 when there are none).
double test_error(const Model& m, const Dataset& data, double* frames_out) {
  const int D = kKeypointDim;
  double sum = 0, frames = 0;
  for (const Sequence& q : data.sequences) {
    if (!q.test) continue;
    const std::vector<float> k = m.predict(q.features.data(), q.steps);
    for (int64_t t = 0; t < q.steps; ++t) {
      double e = 0;
      for (int j = 0; j < D; ++j) e += (k[t * D + j] - q.keypoints[t * D + j]) * double(k[t * D + j] - q.keypoints[t * D + j]);
      sum += std::sqrt(e / D), frames += 1;
    }
  }
  *frames_out = frames;
  return frames > 0 ? sum / frames : -1;
}

}  // namespace

double lr_in_epoch(const TrainOptions& o, int epoch) {
  if (!o.cosine_lr) return o.lr;
  return o.lr * 0.5 * (1 + std::cos(M_PI * (epoch - 1) / o.max_epochs));
}

int delay_steps(double delay_ms) { return static_cast<int>(std::lround(delay_ms * 96.0 / 1000.0)); }

TrainResult train(const Dataset& data, TrainOptions options) {
  const TrainOptions o = checked_options(std::move(options));
  if (!o.features.empty() && o.features != data.features.name())
    throw InvalidInput("option --features: the dataset " + data.path + " holds " + data.features.name() +
                       " features, not " + o.features + "; make it with a2b dataset --features " + o.features);
  const int I = data.features.dim(), H = o.hidden, L = o.seq_len, d = delay_steps(o.delay_ms);
  ChunkSplit chunks = split_chunks(data, L, o.val_fraction, o.seed, o.validate_whole_pieces);
  const FrameSums sums = sum_training_frames(data, chunks.train, L, I);
  Model m;
  m.features = data.features;
  fit_input_normalisation(sums, m);
  const PcaFit pca = fit_pca(sums, o.pca_k, o.pca_variance, m);
  const int K = pca.k;
  m.net = Network::random(I, H, K, o.seed, o.bidirectional);
  m.delay_steps = d;
  Prepared p = project_sequences(data, m, pca);
  fit_output_normalisation(chunks.train, L, sums.frames, p, m);

  Run r(data, o, std::move(chunks), std::move(p), std::move(m), pca.explained);
  r.order.resize(r.chunks.train.size());
  for (size_t i = 0; i < r.order.size(); ++i) r.order[i] = i;
  r.identity = {{"dataset_hash", data.hash}, {"instrument", o.instrument}, {"hidden", std::to_string(H)},
                {"seq_len", std::to_string(L)}, {"batch", std::to_string(o.batch)}, {"lr", fmt("%.17g", o.lr)},
                {"dropout", fmt("%.17g", o.dropout)}, {"delay_steps", std::to_string(d)}, {"pca_k", std::to_string(K)},
                {"val_fraction", fmt("%.17g", o.val_fraction)}, {"seed", std::to_string(o.seed)},
                {"clip", fmt("%.17g", o.clip)}};
  // Absent for chunks: the checkpoints of runs from before session 15 stay valid.
  if (o.validate_whole_pieces) r.identity["validation"] = "whole pieces";
  if (o.bidirectional) r.identity["bidirectional"] = "true";  // absent: the causal runs' checkpoints stay valid
  if (o.velocity_weight > 0) r.identity["velocity_weight"] = fmt("%.17g", o.velocity_weight);
  if (o.ema_decay > 0) r.identity["ema_decay"] = fmt("%.17g", o.ema_decay);
  // The schedule reads the epoch count: a cosine run resumes only with the same --epochs.
  if (o.cosine_lr) r.identity["lr_schedule"] = "cosine " + std::to_string(o.max_epochs);
  r.result.train_chunks = static_cast<int>(r.chunks.train.size());
  r.result.val_chunks = static_cast<int>(r.chunks.validation.size());
  r.result.constant_val_loss = constant_mean_loss(r);
  if (o.verbose)
    std::fprintf(stderr,
                 "a2b: train: %zu train / %zu validation chunks of %d steps, PCA k = %d (%.1f %% of the variance), "
                 "%sdelay %d steps, lr %g%s, dropout %g%s; constant-mean validation loss %.5f\n",
                 r.chunks.train.size(), r.chunks.validation.size(), L, K, 100 * pca.explained,
                 o.bidirectional ? "bidirectional LSTM, " : "", d, o.lr, o.cosine_lr ? " (cosine to 0)" : "", o.dropout,
                 o.velocity_weight > 0 ? fmt(", velocity weight %g", o.velocity_weight).c_str() : "",
                 r.result.constant_val_loss);

  epoch_loop(r);

  Model& best = r.m;
  best.net = r.best;
  best.prepare();
  set_metadata(r, r.result.curve[r.result.best_epoch - 1], best);
  double test_frames = 0;
  r.result.test_px = test_error(best, data, &test_frames);
  if (r.result.test_px >= 0) {
    best.metadata["test_error_px"] = fmt("%.4f", r.result.test_px);
    if (o.verbose) std::fprintf(stderr, "a2b: train: test error %.3f px over %.0f frames\n", r.result.test_px, test_frames);
  }
  if (!o.output.empty()) save_model(o.output, best);
  // The run is complete: its checkpoint has served (running the command
  // again trains again, from scratch).
  std::error_code ec;
  if (!o.checkpoint.empty()) std::filesystem::remove(o.checkpoint, ec);
  r.result.model = std::move(best);
  return std::move(r.result);
}

}  // namespace a2b::train
