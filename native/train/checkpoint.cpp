#include "train/checkpoint.h"

#include <cstdio>
#include <sstream>

#include "common/error.h"
#include "model/safetensors.h"

namespace a2b::train {

namespace {

constexpr const char* kFormat = "a2b-training-checkpoint";
constexpr const char* kVersion = "1";

std::string exact(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

void put_network(SafeTensors& f, const std::string& prefix, const Network& n) {
  for (const ConstNetworkTensor& t : n.tensors()) f.tensors[prefix + t.name] = Tensor{t.shape, *t.values};
}

[[noreturn]] void refuse(const std::string& path, const std::string& why) {
  throw InvalidInput(path + ": cannot resume training: " + why +
                     "; pass --restart to train from scratch (the checkpoint is replaced)");
}

// A network shaped like `shape` (input, hidden, output, directions) from the tensors under `prefix`.
Network take_network(SafeTensors& f, const std::string& path, const std::string& prefix, const Network& shape) {
  Network n;
  n.input = shape.input, n.hidden = shape.hidden, n.output = shape.output, n.bidirectional = shape.bidirectional;
  for (NetworkTensor& t : n.tensors()) {
    auto it = f.tensors.find(prefix + t.name);
    if (it == f.tensors.end()) refuse(path, "tensor '" + prefix + t.name + "' is missing");
    if (it->second.shape != t.shape)
      refuse(path, "tensor '" + prefix + t.name + "' has shape " + shape_string(it->second.shape) +
                       ", this run needs " + shape_string(t.shape));
    *t.values = std::move(it->second.data);
  }
  return n;
}

std::string curve_text(const std::vector<EpochReport>& curve) {
  std::string s;
  for (const EpochReport& r : curve)
    s += std::to_string(r.epoch) + " " + exact(r.train_loss) + " " + exact(r.val_loss) + " " + exact(r.train_px) +
         " " + exact(r.val_px) + " " + exact(r.seconds) + "\n";
  return s;
}

}  // namespace

std::string checkpoint_path_for(const std::string& model_path) {
  std::string stem = model_path;
  const std::string ext = ".safetensors";
  if (stem.size() > ext.size() && stem.compare(stem.size() - ext.size(), ext.size(), ext) == 0)
    stem.resize(stem.size() - ext.size());
  return stem + ".checkpoint.safetensors";
}

void write_checkpoint(const std::string& path, const Checkpoint& c) {
  SafeTensors f;
  put_network(f, "current.", c.current);
  put_network(f, "best.", c.best);
  put_network(f, "adam.m.", c.adam_m);
  put_network(f, "adam.v.", c.adam_v);
  if (!c.average.w_ih.empty()) put_network(f, "average.", c.average);
  for (const auto& [key, value] : c.run) f.metadata["run." + key] = value;
  f.metadata["format"] = kFormat;
  f.metadata["checkpoint_version"] = kVersion;
  f.metadata["epoch"] = std::to_string(c.epoch);
  f.metadata["adam_steps"] = std::to_string(c.adam_steps);
  f.metadata["best_epoch"] = std::to_string(c.best_epoch);
  f.metadata["best_loss"] = exact(c.best_loss);
  f.metadata["best_px"] = exact(c.best_px);
  f.metadata["since_best"] = std::to_string(c.since_best);
  f.metadata["curve"] = curve_text(c.curve);
  write_safetensors(path, f);  // atomic: the previous checkpoint stays until this one is complete
}

Checkpoint read_checkpoint(const std::string& path, const std::map<std::string, std::string>& run,
                           const Network& shape) {
  SafeTensors f;
  try {
    f = read_safetensors(path);
  } catch (const InvalidInput& e) {
    throw InvalidInput(std::string(e.what()) + "; cannot resume training from it: delete it or pass --restart");
  }
  auto meta = [&](const std::string& key) {
    auto it = f.metadata.find(key);
    if (it == f.metadata.end()) refuse(path, "metadata '" + key + "' is missing");
    return it->second;
  };
  if (meta("format") != kFormat) refuse(path, "not an a2b training checkpoint (format '" + meta("format") + "')");
  if (meta("checkpoint_version") != kVersion)
    refuse(path, "checkpoint version '" + meta("checkpoint_version") + "', this a2b reads version " + kVersion);
  for (const auto& [key, value] : run) {
    auto it = f.metadata.find("run." + key);
    const std::string had = it == f.metadata.end() ? "(none)" : it->second;
    if (had != value)
      refuse(path, "it was written by a run with " + key + " = " + had + ", this run has " + key + " = " + value);
  }
  // A key of the file's run that this run lacks (an option this run leaves at its default) differs too.
  for (const auto& [key, value] : f.metadata)
    if (key.rfind("run.", 0) == 0 && !run.count(key.substr(4)))
      refuse(path, "it was written by a run with " + key.substr(4) + " = " + value + ", this run has " +
                       key.substr(4) + " = (none)");
  Checkpoint c;
  c.run = run;
  try {
    c.epoch = std::stoi(meta("epoch"));
    c.adam_steps = std::stoll(meta("adam_steps"));
    c.best_epoch = std::stoi(meta("best_epoch"));
    c.best_loss = std::stod(meta("best_loss"));
    c.best_px = std::stod(meta("best_px"));
    c.since_best = std::stoi(meta("since_best"));
    std::istringstream lines(meta("curve"));
    EpochReport r;
    while (lines >> r.epoch >> r.train_loss >> r.val_loss >> r.train_px >> r.val_px >> r.seconds) c.curve.push_back(r);
  } catch (const std::exception&) {
    refuse(path, "its epoch counters are not numbers");
  }
  if (c.epoch < 1 || static_cast<int>(c.curve.size()) != c.epoch || c.best_epoch < 1 || c.best_epoch > c.epoch)
    refuse(path, "its epoch counters disagree (epoch " + std::to_string(c.epoch) + ", " +
                     std::to_string(c.curve.size()) + " curve rows, best epoch " + std::to_string(c.best_epoch) + ")");
  c.current = take_network(f, path, "current.", shape);
  c.best = take_network(f, path, "best.", shape);
  c.adam_m = take_network(f, path, "adam.m.", shape);
  c.adam_v = take_network(f, path, "adam.v.", shape);
  // The run's identity holds ema_decay exactly when it keeps an average.
  if (run.count("ema_decay")) c.average = take_network(f, path, "average.", shape);
  return c;
}

}  // namespace a2b::train
