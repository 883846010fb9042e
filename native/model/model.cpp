#include "model/model.h"

#include <algorithm>
#include <cmath>
#include <thread>

#include <nlohmann/json.hpp>

#include "common/error.h"
#include "common/limits.h"
#include "common/splitmix64.h"
#include "common/version.h"
#include "features/mfcc.h"
#include "model/safetensors.h"
#include "model/side_by_side.h"

namespace a2b {

namespace {

float uniform(uint64_t& state, float lo, float hi) {
  return lo + (hi - lo) * static_cast<float>((splitmix64(state) >> 40) * (1.0 / 16777216.0));
}

// [W_ih | W_hh], [4H × (I + H)]: each gate row followed by its recurrent row.
std::vector<float> stacked_weights(const std::vector<float>& w_ih, const std::vector<float>& w_hh, int I, int H) {
  std::vector<float> w(size_t(4) * H * (I + H));
  for (int r = 0; r < 4 * H; ++r) {
    std::copy_n(w_ih.data() + size_t(r) * I, I, w.data() + size_t(r) * (I + H));
    std::copy_n(w_hh.data() + size_t(r) * H, H, w.data() + size_t(r) * (I + H) + I);
  }
  return w;
}

// One direction packed; `column` is its first column of fc.weight.
PackedDirection pack_direction(const Network& n, const std::vector<float>& w_ih, const std::vector<float>& w_hh,
                               const std::vector<float>& b_ih, const std::vector<float>& b_hh, int column) {
  const int I = n.input, H = n.hidden;
  PackedDirection p;
  p.w_xh_t = kernels::pack(stacked_weights(w_ih, w_hh, I, H).data(), I + H, 4 * H, I + H, true);
  p.fc_w_t = kernels::pack(n.fc_w.data() + column, H, n.output, n.width(), true);
  p.bias.resize(4 * H);
  for (int j = 0; j < 4 * H; ++j) p.bias[j] = b_ih[j] + b_hh[j];
  return p;
}

}  // namespace

std::vector<NetworkTensor> Network::tensors() {
  const int64_t G = 4 * int64_t(hidden), H = hidden, I = input, K = output;
  std::vector<NetworkTensor> t = {{"lstm.weight_ih_l0", {G, I}, &w_ih},
                                  {"lstm.weight_hh_l0", {G, H}, &w_hh},
                                  {"lstm.bias_ih_l0", {G}, &b_ih},
                                  {"lstm.bias_hh_l0", {G}, &b_hh}};
  if (bidirectional)
    t.insert(t.end(), {{"lstm.weight_ih_l0_reverse", {G, I}, &w_ih_r},
                       {"lstm.weight_hh_l0_reverse", {G, H}, &w_hh_r},
                       {"lstm.bias_ih_l0_reverse", {G}, &b_ih_r},
                       {"lstm.bias_hh_l0_reverse", {G}, &b_hh_r}});
  t.push_back({"fc.weight", {K, int64_t(width())}, &fc_w});
  t.push_back({"fc.bias", {K}, &fc_b});
  return t;
}

std::vector<ConstNetworkTensor> Network::tensors() const {
  std::vector<ConstNetworkTensor> t;
  for (const NetworkTensor& n : const_cast<Network*>(this)->tensors()) t.push_back({n.name, n.shape, n.values});
  return t;
}

Network Network::random(int input, int hidden, int output, uint64_t seed, bool bidirectional) {
  Network n;
  n.input = input, n.hidden = hidden, n.output = output, n.bidirectional = bidirectional;
  uint64_t s = seed;
  const float a_lstm = 1.0f / std::sqrt(static_cast<float>(hidden));
  const float a_fc = 1.0f / std::sqrt(static_cast<float>(n.width()));
  for (NetworkTensor& t : n.tensors()) {
    size_t count = 1;
    for (int64_t d : t.shape) count *= static_cast<size_t>(d);
    const float a = t.name.rfind("fc.", 0) == 0 ? a_fc : a_lstm;
    t.values->resize(count);
    for (float& x : *t.values) x = uniform(s, -a, a);
  }
  return n;
}

PackedNetwork::PackedNetwork(const Network& n)
    : forward(pack_direction(n, n.w_ih, n.w_hh, n.b_ih, n.b_hh, 0)) {
  if (n.bidirectional) backward = pack_direction(n, n.w_ih_r, n.w_hh_r, n.b_ih_r, n.b_hh_r, n.hidden);
}

namespace {

// A run of the network from a zero state: steps [start, start + length) of
// the input, of which the first `skip` are warm-up and are not reported.
struct Chunk {
  int64_t start, length, skip;
};

// Runs a group of chunks in lock step: at local step τ the rows of all chunks
// form one [chunks × (I + H)] · [(I + H) × 4H] product, row b being chunk b's
// [x_τ | h_{τ−1}]. The hidden states of kBlock steps are kept so that the
// output layer is one large GEMM per block; memory stays bounded for any
// recording length.
// `fc_b` is added to the outputs (the backward direction passes zeros: the
// output layer's bias is counted once).
void run_chunks(const Network& net, const PackedDirection& p, const std::vector<float>& fc_b, const float* x,
                const std::vector<Chunk>& chunks, float* y) {
  constexpr int64_t kBlock = 32;
  const int64_t B = static_cast<int64_t>(chunks.size());
  const int I = net.input, H = net.hidden, G = 4 * H, K = net.output, XH = I + H;
  int64_t steps = 0;
  for (const Chunk& c : chunks) steps = std::max(steps, c.length);
  std::vector<float> xh(B * XH, 0.0f), gates(B * G), c(B * H, 0.0f), hb(kBlock * B * H), yb(kBlock * B * K);
  for (int64_t t0 = 0; t0 < steps; t0 += kBlock) {
    const int64_t nb = std::min(kBlock, steps - t0);
    for (int64_t s = 0; s < nb; ++s) {
      const int64_t tau = t0 + s;
      for (int64_t b = 0; b < B; ++b) {
        float* row = xh.data() + b * XH;
        if (tau < chunks[b].length)
          std::copy_n(x + (chunks[b].start + tau) * I, I, row);
        else
          std::fill_n(row, I, 0.0f);  // a shorter chunk idles; its rows are discarded
        std::copy(p.bias.begin(), p.bias.end(), gates.begin() + b * G);
      }
      kernels::gemm(B, xh.data(), XH, p.w_xh_t, gates.data(), G, true);
      // h_τ goes to the block's store and, as the next step's input, into xh.
      float* h = hb.data() + s * B * H;
      kernels::lstm_pointwise(B, H, gates.data(), c.data(), h, H, false, nullptr);
      for (int64_t b = 0; b < B; ++b) std::copy_n(h + b * H, H, xh.data() + b * XH + I);
    }
    // Output layer of the block: [nb·B × H] · [H × k] + bias.
    kernels::gemm(nb * B, hb.data(), H, p.fc_w_t, yb.data(), K, false);
    for (int64_t s = 0; s < nb; ++s)
      for (int64_t b = 0; b < B; ++b) {
        const int64_t tau = t0 + s;
        if (tau < chunks[b].skip || tau >= chunks[b].length) continue;
        const float* src = yb.data() + (s * B + b) * K;
        float* dst = y + (chunks[b].start + tau) * K;
        for (int j = 0; j < K; ++j) dst[j] = src[j] + fc_b[j];
      }
  }
}

// One direction over x [T × I] as chunks with warm-up on `threads` threads.
void run_direction(const Network& net, const PackedDirection& packed, const std::vector<float>& fc_b, const float* x,
                   int64_t T, const InferenceOptions& o, int threads, float* y) {
  const int64_t warmup = std::max(0, o.warmup_steps);
  int64_t n = 1;
  if (!o.sequential) {
    n = std::min<int64_t>(T / std::max<int64_t>(1, o.min_chunk_steps), int64_t(threads) * std::max(1, o.chunks_per_thread));
    n = std::max<int64_t>(n, 1);
  }
  const int64_t length = (T + n - 1) / n;
  std::vector<Chunk> all;
  for (int64_t i = 0; i * length < T; ++i) {
    const int64_t begin = i * length, end = std::min(T, begin + length);
    const int64_t start = std::max<int64_t>(0, begin - warmup);
    all.push_back({start, end - start, begin - start});
  }
  const int groups = static_cast<int>(std::min<int64_t>(threads, static_cast<int64_t>(all.size())));
  if (groups <= 1) {
    run_chunks(net, packed, fc_b, x, all, y);
    return;
  }
  std::vector<std::vector<Chunk>> split(groups);
  for (size_t i = 0; i < all.size(); ++i) split[i * groups / all.size()].push_back(all[i]);
  std::vector<std::thread> pool;
  for (int g = 1; g < groups; ++g) pool.emplace_back([&, g] { run_chunks(net, packed, fc_b, x, split[g], y); });
  run_chunks(net, packed, fc_b, x, split[0], y);
  for (auto& t : pool) t.join();
}

// The backward direction's outputs for x [T × I]: the forward machinery over
// the time-reversed input, reversed back, without the output bias.
std::vector<float> run_backward(const Network& net, const PackedNetwork& packed, const float* x, int64_t T,
                                const InferenceOptions& o, int threads) {
  const int I = net.input, K = net.output;
  std::vector<float> reversed(static_cast<size_t>(T) * I), yr(static_cast<size_t>(T) * K, 0.0f),
      y(static_cast<size_t>(T) * K);
  for (int64_t t = 0; t < T; ++t) std::copy_n(x + (T - 1 - t) * I, I, reversed.data() + t * I);
  run_direction(net, packed.backward, std::vector<float>(K, 0.0f), reversed.data(), T, o, threads, yr.data());
  for (int64_t t = 0; t < T; ++t) std::copy_n(yr.data() + (T - 1 - t) * K, K, y.data() + t * K);
  return y;
}

}  // namespace

std::vector<float> run_network(const Network& net, const PackedNetwork& packed, const float* x, int64_t T,
                               const InferenceOptions& o) {
  std::vector<float> y(static_cast<size_t>(T) * net.output, 0.0f);
  if (T <= 0) return y;
  const int threads = std::max(1, o.threads);
  if (!net.bidirectional) {
    run_direction(net, packed.forward, net.fc_b, x, T, o, threads, y.data());
    return y;
  }
  // y = fc_fwd · h_fwd + fc_b + fc_bwd · h_bwd: the output layer is linear, so
  // each direction applies its half of it and the halves add.
  std::vector<float> y_backward;
  auto backward = [&] { y_backward = run_backward(net, packed, x, T, o, std::max(1, threads / 2)); };
  auto forward = [&] { run_direction(net, packed.forward, net.fc_b, x, T, o, threads - threads / 2, y.data()); };
  if (threads == 1) {  // one thread asked for: the directions one after the other
    backward();
    forward();
  } else {
    side_by_side(backward, forward);
  }
  for (size_t i = 0; i < y.size(); ++i) y[i] += y_backward[i];
  return y;
}

void Model::prepare() { packed = std::make_shared<PackedNetwork>(net); }

std::vector<float> Model::forward(const float* rows, int64_t T, const InferenceOptions& options) const {
  const int I = net.input, D = features.dim();  // a pair's net reads the first 28 of its columns
  std::vector<float> x(static_cast<size_t>(T) * I);
  for (int64_t t = 0; t < T; ++t)
    for (int j = 0; j < I; ++j) x[t * I + j] = (rows[t * D + j] - input_mean[j]) / input_std[j];
  return run_network(net, *packed, x.data(), T, options);
}

// x = μ + c·P, all steps as one matrix product (c [T × k] the de-normalised
// coefficients, P the components [k × 100]).
std::vector<float> Model::decode(const std::vector<float>& y, int64_t T) const {
  const int K = k();
  std::vector<float> coeffs(static_cast<size_t>(T) * K);
  for (int64_t s = 0; s < T; ++s) {
    const int64_t src = std::min(s + delay_steps, T - 1);
    for (int j = 0; j < K; ++j) coeffs[s * K + j] = y[src * K + j] * output_std[j] + output_mean[j];
  }
  std::vector<float> out(static_cast<size_t>(T) * kKeypointDim);
  for (int64_t s = 0; s < T; ++s) std::copy(pca_mean.begin(), pca_mean.end(), out.begin() + s * kKeypointDim);
  const kernels::PackedB P = kernels::pack(pca_components.data(), K, kKeypointDim, kKeypointDim, false);
  kernels::gemm(T, coeffs.data(), K, P, out.data(), kKeypointDim, true);
  return out;
}

std::vector<float> Model::predict(const float* rows, int64_t T, const InferenceOptions& options) const {
  const int D = features.dim();
  for (int64_t i = 0; i < T * D; ++i)
    if (!std::isfinite(rows[i]))
      throw InvalidInput("features are not finite at step " + std::to_string(i / D) + ", column " +
                         std::to_string(i % D));
  std::vector<float> out;
  if (listener) {
    // The two members side by side when there are threads for both, each with half of them.
    std::vector<float> heard;
    InferenceOptions half = options;
    half.threads = std::max(1, options.threads / 2);
    auto mfcc = [&] { out = decode(forward(rows, T, half), T); };
    auto notes = [&] {
      const std::vector<float> roll = listener->hear(rows + net.input, T, D);
      heard = listener->model.predict(roll.data(), T, half);
    };
    if (options.threads >= 2) side_by_side(notes, mfcc);
    else mfcc(), notes();
    for (size_t i = 0; i < out.size(); ++i) out[i] = 0.5f * (out[i] + heard[i]);
  } else {
    out = decode(forward(rows, T, options), T);
  }
  for (size_t i = 0; i < out.size(); ++i)
    if (!std::isfinite(out[i]))
      throw Error(path + ": the prediction is not finite at step " + std::to_string(i / kKeypointDim) +
                  " (keypoint " + std::to_string(i % kKeypointDim / 2) + "); nothing was written");
  return out;
}

std::vector<float> NoteListener::hear(const float* semitone, int64_t T, int stride) const {
  const int keys = templates.bands, lowest = model.features.semitone.lowest_midi;
  const std::vector<float> h = features::key_activations(semitone, T, stride, templates, hearing);
  std::vector<features::HeardNote> notes =
      features::notes_from_activations(h, T, templates, lowest, hearing);
  features::hands_in_context(notes, hearing);
  return features::notes_by_hand(notes, T, keys, lowest);
}

Model make_pair(const Model& mfcc, const Model& notes, const features::KeyTemplates& templates,
                const features::HearingOptions& hearing) {
  auto instrument = [](const Model& m) {
    auto it = m.metadata.find("instrument");
    return it == m.metadata.end() ? std::string() : it->second;
  };
  if (mfcc.features.kind != features::Kind::mfcc28 || mfcc.listener || instrument(mfcc) != "piano")
    throw InvalidInput(mfcc.path + ": the first of a pair must be a piano model of MFCC-28 (a2b train --features mfcc28)");
  if (notes.features.kind != features::Kind::notes_by_hand || notes.listener)
    throw InvalidInput(notes.path + ": the second of a pair must be a model of the notes by hand "
                       "(a2b train --features notes-by-hand)");
  templates.check("key templates");
  if (templates.bands != notes.features.semitone.num_bands())
    throw InvalidInput("key templates: " + std::to_string(templates.bands) + " bands, but the piano has " +
                       std::to_string(notes.features.semitone.num_bands()) + " keys");
  hearing.check();
  Model pair = mfcc;
  pair.features = features::named("mfcc28+semitone", "piano");
  auto listener = std::make_shared<NoteListener>();
  listener->model = notes;
  listener->templates = templates;
  listener->hearing = hearing;
  pair.listener = listener;
  pair.metadata["pair"] = "the mean of two networks' keypoints: MFCC-28 (this file's own tensors) and the notes "
                          "heard by hand (tensors 'listener.*'; models/README.md, session 18)";
  return pair;
}

std::string current_feature_json() { return MfccOptions{}.to_json(); }

namespace {

[[noreturn]] void fail(const std::string& path, const std::string& what) { throw ModelFormatError(path + ": " + what); }

const Tensor& need(const SafeTensors& f, const std::string& path, const std::string& name,
                   const std::vector<int64_t>& shape) {
  auto it = f.tensors.find(name);
  if (it == f.tensors.end()) fail(path, "tensor '" + name + "' is missing");
  if (!shape.empty() && it->second.shape != shape)
    fail(path, "tensor '" + name + "' has shape " + shape_string(it->second.shape) + ", expected " + shape_string(shape));
  for (size_t i = 0; i < it->second.data.size(); ++i)
    if (!std::isfinite(it->second.data[i]))
      fail(path, "tensor '" + name + "' has a non-finite value (" + std::to_string(it->second.data[i]) +
                     ") at index " + std::to_string(i));
  return it->second;
}

std::string meta(const SafeTensors& f, const std::string& path, const std::string& key) {
  auto it = f.metadata.find(key);
  if (it == f.metadata.end()) fail(path, "metadata '" + key + "' is missing: not an a2b model file");
  return it->second;
}

// The feature set a model's record names: a semitone or concatenated record
// through features::from_json, anything else checked key by key against MFCC-28.
features::FeatureSpec check_features(const std::string& path, const std::string& recorded) {
  nlohmann::json have, want = nlohmann::json::parse(current_feature_json());
  const std::string breach = json_limit_breach(recorded, limits::kMaxSafetensorsHeaderBytes, "metadata 'features'");
  if (!breach.empty()) fail(path, breach);
  try {
    have = nlohmann::json::parse(recorded);
  } catch (const std::exception&) {
    fail(path, "metadata 'features' is not JSON");
  }
  if (!have.is_object()) fail(path, "metadata 'features' is not a JSON object");
  const nlohmann::json algorithm = have.value("algorithm", nlohmann::json(""));
  if (algorithm == "semitone-spectrum" || algorithm == "concatenation" || algorithm == "notes-by-hand") {
    try {
      return features::from_json(recorded, "metadata 'features'");
    } catch (const InvalidInput& e) {
      fail(path, e.what());
    }
  }
  for (auto it = want.begin(); it != want.end(); ++it) {
    if (!have.contains(it.key()))
      fail(path, "the model does not record the feature parameter '" + it.key() +
                     "', so it cannot be checked against this a2b's features");
    if (have[it.key()] != it.value())
      fail(path, "the model was trained on features with " + it.key() + " = " + have[it.key()].dump() +
                     " but this a2b computes " + it.key() + " = " + it.value().dump() + "; it cannot be used");
  }
  for (auto it = have.begin(); it != have.end(); ++it)
    if (!want.contains(it.key()))
      fail(path, "the model's features have the parameter '" + it.key() + "', which this a2b does not support");
  return {};
}

// Metadata 'bidirectional': absent or "false" = the causal LSTM, "true" = a
// backward direction too, whose tensors a causal record must not have.
bool check_bidirectional(const SafeTensors& f, const std::string& path) {
  auto it = f.metadata.find("bidirectional");
  const std::string value = it == f.metadata.end() ? "false" : it->second;
  if (value != "true" && value != "false")
    fail(path, "metadata 'bidirectional' is '" + value + "', expected 'true' or 'false'");
  if (value == "false" && f.tensors.count("lstm.weight_ih_l0_reverse"))
    fail(path, "has the tensors of a backward LSTM ('lstm.weight_ih_l0_reverse') but metadata 'bidirectional' "
               "is not 'true'");
  return value == "true";
}

Model model_from(const SafeTensors& f, const std::string& path);

// A pair's second member: its tensors without their prefix, its own metadata, the key templates and the hearing.
std::shared_ptr<const NoteListener> listener_from(const SafeTensors& f, const std::string& path) {
  const std::string prefix = "listener.", where = path + " (its listener)";
  SafeTensors own;
  for (const auto& [name, tensor] : f.tensors)
    if (name.rfind(prefix, 0) == 0 && name != "listener.key_templates") own.tensors[name.substr(prefix.size())] = tensor;
  try {
    const nlohmann::json j = nlohmann::json::parse(meta(f, path, "listener"));
    for (auto it = j.begin(); it != j.end(); ++it) own.metadata[it.key()] = it.value().get<std::string>();
  } catch (const nlohmann::json::exception&) {
    fail(path, "metadata 'listener' is not a JSON object of strings");
  }
  auto listener = std::make_shared<NoteListener>();
  listener->model = model_from(own, where);
  if (listener->model.features.kind != features::Kind::notes_by_hand)
    fail(path, "its listener does not read notes-by-hand");
  const Tensor& w = need(f, path, "listener.key_templates", {});
  if (w.shape.size() != 2) fail(path, "tensor 'listener.key_templates' is not [keys, components]");
  listener->templates.bands = int(w.shape[0]), listener->templates.components = int(w.shape[1]);
  listener->templates.w = w.data;
  try {
    listener->templates.check("tensor 'listener.key_templates'");
    if (listener->templates.bands != listener->model.features.semitone.num_bands())
      throw InvalidInput("tensor 'listener.key_templates' does not have one row per key");
    listener->hearing = features::HearingOptions::from_json(meta(f, path, "hearing"), "metadata 'hearing'");
  } catch (const InvalidInput& e) {
    fail(path, e.what());
  }
  return listener;
}

// The checks of load_model on a read container.
Model model_from(const SafeTensors& f, const std::string& path) {
  Model m;
  m.path = path;
  m.metadata = f.metadata;
  const std::string version = meta(f, path, "format_version");
  if (version != std::to_string(kModelFormatVersion))
    fail(path, "has model format version '" + version + "', but this a2b reads version " +
                   std::to_string(kModelFormatVersion));
  m.features = check_features(path, meta(f, path, "features"));

  const auto whh = f.tensors.find("lstm.weight_hh_l0");
  if (whh == f.tensors.end()) fail(path, "tensor 'lstm.weight_hh_l0' is missing");
  const auto& s = whh->second.shape;
  if (s.size() != 2 || s[1] < 1 || s[0] != 4 * s[1])
    fail(path, "tensor 'lstm.weight_hh_l0' has shape " + shape_string(s) + ", expected [4H, H]");
  if (s[1] > limits::kMaxHidden)
    fail(path, "has an LSTM of " + std::to_string(s[1]) + " hidden units; a2b runs at most " +
                   std::to_string(limits::kMaxHidden));
  // A pair: MFCC-28 and the semitone set, whose net reads the MFCC columns and whose listener the rest.
  const bool pair = f.tensors.count("listener.lstm.weight_hh_l0") > 0;
  if (pair && m.features.kind != features::Kind::mfcc28_semitone)
    fail(path, "has a listener's tensors ('listener.*') but its features are not mfcc28+semitone");
  const int64_t H = s[1], I = pair ? 2 * m.features.mfcc.num_ceps : m.features.dim();
  m.net.bidirectional = check_bidirectional(f, path);
  const int64_t W = m.net.bidirectional ? 2 * H : H;
  const auto fcw = f.tensors.find("fc.weight");
  if (fcw == f.tensors.end()) fail(path, "tensor 'fc.weight' is missing");
  if (fcw->second.shape.size() != 2 || fcw->second.shape[0] < 1 || fcw->second.shape[0] > kKeypointDim)
    fail(path, "tensor 'fc.weight' has shape " + shape_string(fcw->second.shape) + ", expected [k, " +
                   std::to_string(W) + "] with 1 ≤ k ≤ 100");
  const int64_t K = fcw->second.shape[0];

  m.net.input = static_cast<int>(I), m.net.hidden = static_cast<int>(H), m.net.output = static_cast<int>(K);
  for (NetworkTensor& t : m.net.tensors()) *t.values = need(f, path, t.name, t.shape).data;
  m.pca_mean = need(f, path, "pca.mean", {kKeypointDim}).data;
  m.pca_components = need(f, path, "pca.components", {K, kKeypointDim}).data;
  m.input_mean = need(f, path, "norm.input_mean", {I}).data;
  m.input_std = need(f, path, "norm.input_std", {I}).data;
  for (const char* name : {"norm.output_mean", "norm.output_std"}) {
    const Tensor& t = need(f, path, name, {});
    if (!(t.shape == std::vector<int64_t>{K} || t.shape == std::vector<int64_t>{1}))
      fail(path, std::string("tensor '") + name + "' has shape " + shape_string(t.shape) + ", expected [" +
                     std::to_string(K) + "] or [1]");
    std::vector<float> v = t.data;
    if (v.size() == 1) v.assign(K, v[0]);
    (std::string(name) == "norm.output_mean" ? m.output_mean : m.output_std) = v;
    (std::string(name) == "norm.output_mean" ? m.shared_output_mean : m.shared_output_std) = t.shape[0] == 1 && K > 1;
  }
  for (const auto* v : {&m.input_std, &m.output_std})
    for (float x : *v)
      if (!(x > 0))
        fail(path, std::string("tensor '") + (v == &m.input_std ? "norm.input_std" : "norm.output_std") +
                       "' has a scale that is not positive (" + std::to_string(x) + ")");
  const std::string delay = meta(f, path, "delay_steps");
  size_t used = 0;
  int d = -1;
  try {
    d = std::stoi(delay, &used);
  } catch (...) {
  }
  if (used != delay.size() || d < 0 || d > 960)
    fail(path, "metadata 'delay_steps' is '" + delay + "', expected a whole number of 96 Hz steps in [0, 960]");
  m.delay_steps = d;
  m.prepare();
  if (pair) {
    m.listener = listener_from(f, path);
    // The listener hears the semitone columns: they must be its keys (a violin's set has fewer bands).
    const SemitoneOptions& heard = m.listener->model.features.semitone;
    if (m.features.semitone.lowest_midi != heard.lowest_midi || m.features.semitone.num_bands() != heard.num_bands())
      fail(path, "its semitone columns are not the keys its listener hears (MIDI " +
                     std::to_string(heard.lowest_midi) + ".." + std::to_string(heard.highest_midi) + ")");
  }
  return m;
}

}  // namespace

Model load_model(const std::string& path) { return model_from(read_safetensors(path), path); }

Model parse_model(const std::string& bytes, const std::string& name) {
  return model_from(parse_safetensors(bytes, name), name);
}

namespace {

// The file's tensors and metadata of one model (a pair's own network; its listener is added by save_model).
SafeTensors container_of(const Model& m) {
  const int64_t H = m.net.hidden, I = m.net.input, K = m.net.output;
  SafeTensors f;
  auto put = [&](const std::string& name, std::vector<int64_t> shape, const std::vector<float>& v) {
    f.tensors[name] = Tensor{std::move(shape), v};
  };
  for (const ConstNetworkTensor& t : m.net.tensors()) put(t.name, t.shape, *t.values);
  put("pca.mean", {kKeypointDim}, m.pca_mean);
  put("pca.components", {K, kKeypointDim}, m.pca_components);
  put("norm.input_mean", {I}, m.input_mean);
  put("norm.input_std", {I}, m.input_std);
  if (m.shared_output_mean) put("norm.output_mean", {1}, {m.output_mean[0]});
  else put("norm.output_mean", {K}, m.output_mean);
  if (m.shared_output_std) put("norm.output_std", {1}, {m.output_std[0]});
  else put("norm.output_std", {K}, m.output_std);
  f.metadata = m.metadata;
  f.metadata["format"] = "a2b-model";
  f.metadata["format_version"] = std::to_string(kModelFormatVersion);
  f.metadata["a2b_version"] = A2B_VERSION;
  f.metadata["features"] = m.features.to_json();
  f.metadata["feature_set"] = m.features.name();
  f.metadata["frame_rate"] = "96";
  f.metadata["keypoint_layout"] =
      "openpose-50: 0-7 = BODY_25 0-7 (nose, neck, right shoulder, right elbow, right wrist, left shoulder, "
      "left elbow, left wrist), 8-28 = right hand, 29-49 = left hand (OpenPose hand order); pixels of a "
      "1920x1080 frame, x right, y down; 100 values per pose as x0, y0, x1, y1, ...";
  f.metadata["delay_steps"] = std::to_string(m.delay_steps);
  f.metadata["delay_seconds"] = std::to_string(m.delay_steps / 96.0);
  f.metadata["pca_k"] = std::to_string(K);
  f.metadata["hidden"] = std::to_string(H);
  if (m.net.bidirectional) f.metadata["bidirectional"] = "true";
  else f.metadata.erase("bidirectional");
  f.metadata["normalisation"] =
      "network input = (features - norm.input_mean) / norm.input_std; coeffs = output * norm.output_std + "
      "norm.output_mean; keypoints = coeffs @ pca.components + pca.mean";
  return f;
}

}  // namespace

void save_model(const std::string& path, const Model& m) {
  SafeTensors f = container_of(m);
  if (m.listener) {
    const SafeTensors own = container_of(m.listener->model);
    for (const auto& [name, tensor] : own.tensors) f.tensors["listener." + name] = tensor;
    f.tensors["listener.key_templates"] =
        Tensor{{m.listener->templates.bands, m.listener->templates.components}, m.listener->templates.w};
    f.metadata["listener"] = nlohmann::json(own.metadata).dump();
    f.metadata["hearing"] = m.listener->hearing.to_json();
  } else {
    f.metadata.erase("listener"), f.metadata.erase("hearing"), f.metadata.erase("pair");
  }
  write_safetensors(path, f);
}

}  // namespace a2b
