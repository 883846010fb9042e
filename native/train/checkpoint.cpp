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
  const int64_t G = 4 * int64_t(n.hidden), H = n.hidden, I = n.input, K = n.output;
  f.tensors[prefix + "lstm.weight_ih_l0"] = Tensor{{G, I}, n.w_ih};
  f.tensors[prefix + "lstm.weight_hh_l0"] = Tensor{{G, H}, n.w_hh};
  f.tensors[prefix + "lstm.bias_ih_l0"] = Tensor{{G}, n.b_ih};
  f.tensors[prefix + "lstm.bias_hh_l0"] = Tensor{{G}, n.b_hh};
  f.tensors[prefix + "fc.weight"] = Tensor{{K, H}, n.fc_w};
  f.tensors[prefix + "fc.bias"] = Tensor{{K}, n.fc_b};
}

[[noreturn]] void refuse(const std::string& path, const std::string& why) {
  throw InvalidInput(path + ": cannot resume training: " + why +
                     "; pass --restart to train from scratch (the checkpoint is replaced)");
}

Network take_network(SafeTensors& f, const std::string& path, const std::string& prefix, int hidden, int k) {
  Network n;
  n.input = 28, n.hidden = hidden, n.output = k;
  const int64_t G = 4 * int64_t(hidden), H = hidden, I = n.input, K = k;
  auto take = [&](const std::string& name, const std::vector<int64_t>& shape) {
    auto it = f.tensors.find(prefix + name);
    if (it == f.tensors.end()) refuse(path, "tensor '" + prefix + name + "' is missing");
    if (it->second.shape != shape)
      refuse(path, "tensor '" + prefix + name + "' has shape " + shape_string(it->second.shape) + ", this run needs " +
                       shape_string(shape));
    return std::move(it->second.data);
  };
  n.w_ih = take("lstm.weight_ih_l0", {G, I});
  n.w_hh = take("lstm.weight_hh_l0", {G, H});
  n.b_ih = take("lstm.bias_ih_l0", {G});
  n.b_hh = take("lstm.bias_hh_l0", {G});
  n.fc_w = take("fc.weight", {K, H});
  n.fc_b = take("fc.bias", {K});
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

Checkpoint read_checkpoint(const std::string& path, const std::map<std::string, std::string>& run, int hidden,
                           int k) {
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
  c.current = take_network(f, path, "current.", hidden, k);
  c.best = take_network(f, path, "best.", hidden, k);
  c.adam_m = take_network(f, path, "adam.m.", hidden, k);
  c.adam_v = take_network(f, path, "adam.v.", hidden, k);
  return c;
}

}  // namespace a2b::train
