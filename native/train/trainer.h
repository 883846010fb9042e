// `a2b train`, paper §3.3–3.4: PCA of the keypoints (90 % of the variance or
// k components), z-normalised features, chunks of 60 steps split 80/20 with a
// fixed seed (whole pieces on one side), targets delayed by d steps (the first d steps of each chunk
// masked out of the loss, as in the original code), Adam on mini-batches of
// 100, dropout on the LSTM output, gradient-norm clipping, early stopping on
// the validation loss, and the best-on-validation model written atomically;
// a checkpoint after every epoch lets a killed run resume (train/checkpoint.h).
// With `bidirectional` the same chunks train both directions of the
// bidirectional LSTM (each chunk's backward direction starts from a zero state
// at its last step, as the forward one does at its first).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "model/model.h"
#include "train/dataset.h"

namespace a2b::train {

struct TrainOptions {
  std::string instrument = "piano";  // piano | violin: picks the paper's lr and dropout
  std::string features;              // mfcc28 | semitone: must be the dataset's set; empty = the dataset's
  int hidden = 200;                  // LSTM units
  int seq_len = 60;                  // steps per training chunk (truncated BPTT length)
  int batch = 100;                   // chunks per mini-batch
  double lr = 0;                     // 0: 1e-3 piano, 2e-3 violin (Adam)
  // false: lr in every epoch (the paper's); true: lr · ½ (1 + cos(π (e − 1) / epochs))
  // in epoch e of max_epochs, from lr down toward 0 at the last epoch.
  bool cosine_lr = false;
  double dropout = -1;               // < 0: 0.1 piano, 0.15 violin
  // Rounded to the nearest 96 Hz step: 24 ms → 2 steps. < 0: 24 ms for the
  // causal LSTM, 0 when bidirectional (it hears the future already).
  double delay_ms = -1;
  // A second LSTM over the reversed sequence (model.h): look-ahead for bakes
  // of whole recordings. The causal LSTM (false) is the one for streaming.
  bool bidirectional = false;
  // λ of the velocity term in the loss (lstm_train.h): the error of the
  // step-to-step change beside the error of the pose; 0 = the paper's loss.
  // The validation loss that picks the best epoch includes it.
  double velocity_weight = 0;
  // β of an exponential moving average of the weights over the optimiser's
  // steps (lstm_train.h update_weight_average); 0 = off. When on, the average
  // is what is validated, kept as the best and written: the weights' noise
  // from step to step is averaged out over about 1 / (1 − β) steps.
  double ema_decay = 0;
  int pca_k = 0;                     // > 0: this many components, else by pca_variance
  double pca_variance = 0.9;         // smallest k explaining this fraction of the variance
  double val_fraction = 0.2;         // of the chunks, chosen by a seeded shuffle
  // Whole pieces validate (train/chunks.h); false: a random fraction of all
  // chunks, pieces on both sides (the trainer's only split before session 15).
  bool validate_whole_pieces = true;
  uint64_t seed = 1;                 // split, initialisation, batch order and dropout
  double clip = 5;                   // gradient-norm clipping (L2 over all tensors); 0 = off
  int patience = 10;                 // stop after this many epochs without a better validation loss
  int max_epochs = 200;
  std::string output;                // model file (best-on-validation checkpoint); empty = none
  // Training checkpoint (train/checkpoint.h), written after every epoch and
  // removed when the run ends; empty = none. When the file exists and
  // belongs to this run, training resumes after its epoch, unless `restart`.
  std::string checkpoint;
  bool restart = false;
  std::string curve;                 // prefix for <curve>.csv and <curve>.png; empty = none
  std::string command;               // recorded in the metadata
  bool verbose = true;               // one line per epoch on stderr
};

struct EpochReport {
  int epoch = 0;
  double train_loss = 0, val_loss = 0;  // mean squared error of the normalised PCA coefficients
  double train_px = 0, val_px = 0;      // paper's error: per-frame RMS over keypoint coords, px
  double seconds = 0;
};

struct TrainResult {
  Model model;  // the best-on-validation weights
  std::vector<EpochReport> curve;
  int best_epoch = 0;
  double best_val_loss = 0, best_val_px = 0;
  double constant_val_loss = 0;  // the constant-mean predictor's validation loss
  double test_px = -1;           // < 0: no test sequences
  int train_chunks = 0, val_chunks = 0;
  int resumed_after = 0;  // > 0: the epoch of the checkpoint this run resumed from
};

// The learning rate of epoch `epoch` (1-based) of a run: o.lr, or with
// o.cosine_lr o.lr · ½ (1 + cos(π (epoch − 1) / o.max_epochs)).
double lr_in_epoch(const TrainOptions& o, int epoch);

// Steps of delay for a delay in milliseconds: round(ms · 96 / 1000).
int delay_steps(double delay_ms);

TrainResult train(const Dataset& data, TrainOptions options);

}  // namespace a2b::train
