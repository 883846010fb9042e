// Training checkpoints: everything `a2b train` needs to go on after a kill,
// written atomically at the end of every epoch beside the model
// (M.safetensors → M.checkpoint.safetensors). A run started again with the
// same dataset and options resumes after the checkpoint's epoch and ends with
// the same weights as a run that was never stopped: the batch order and the
// dropout masks are functions of the seed and the epoch, and the checkpoint
// holds the rest (the current and best weights, Adam's moments and step
// count, the early-stopping counters and the curve so far).
//
// The file is a safetensors container like a model file (DESIGN.md), with
// tensors "current.*", "best.*", "adam.m.*", "adam.v.*" and, with
// --ema-decay, "average.*" (PyTorch names after the prefix) and metadata format = "a2b-training-checkpoint".
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "model/model.h"
#include "train/trainer.h"

namespace a2b::train {

struct Checkpoint {
  // What makes two runs the same run: the dataset's hash and every option
  // that changes the weights (not --epochs or --patience, which only decide
  // when to stop). Compared key by key on resume.
  std::map<std::string, std::string> run;
  int epoch = 0;  // epochs completed
  Network current, best;
  Network adam_m, adam_v;
  Network average;  // the weights' moving average ("average.*"); empty without --ema-decay
  int64_t adam_steps = 0;
  int best_epoch = 0;
  double best_loss = 0, best_px = 0;
  int since_best = 0;
  std::vector<EpochReport> curve;
};

// The checkpoint path for a model path: M.safetensors → M.checkpoint.safetensors.
std::string checkpoint_path_for(const std::string& model_path);

void write_checkpoint(const std::string& path, const Checkpoint& c);

// Reads a checkpoint and checks that it belongs to `run` and fits networks
// shaped like `shape` (inputs, hidden units, outputs, directions). Throws
// InvalidInput naming the file and the first difference, with what to do
// about it.
Checkpoint read_checkpoint(const std::string& path, const std::map<std::string, std::string>& run,
                           const Network& shape);

}  // namespace a2b::train
