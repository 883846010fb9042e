// The paper's network (§3.3) and its model file: z-normalised MFCC-28 → one
// LSTM layer → (dropout, training only) → fully connected → k normalised PCA
// coefficients; then de-normalisation, the delay shift and the PCA inverse
// give 50 keypoints in pixels of the 1920 × 1080 reference frame
// (DESIGN.md, "Model file" and "Keypoints").
//
// The bidirectional variant (issue 13, look-ahead for bakes) adds a second
// LSTM that reads the sequence backwards; the output layer reads
// [h_fwd,t ; h_bwd,t], as torch.nn.LSTM(bidirectional=True) + Linear(2H, k).
// It needs the whole recording, so streaming use keeps the causal model.
//
// Inference of a long recording runs as chunks with a warm-up overlap (see
// InferenceOptions): each chunk starts from a zero state `warmup_steps` before
// the first step it reports, so that the recurrent step of all chunks becomes
// one matrix-matrix product, and chunks split over threads.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "features/feature_set.h"
#include "features/heard_notes.h"
#include "model/kernels.h"

namespace a2b {

constexpr int kModelFormatVersion = 1;
constexpr int kNumKeypoints = 50;
constexpr int kKeypointDim = 2 * kNumKeypoints;  // x0, y0, x1, y1, …
constexpr double kReferenceWidth = 1920, kReferenceHeight = 1080;

// One parameter tensor of a Network: its PyTorch name, shape and values.
template <class Values>
struct TensorOf {
  std::string name;
  std::vector<int64_t> shape;
  Values* values;
};
using NetworkTensor = TensorOf<std::vector<float>>;
using ConstNetworkTensor = TensorOf<const std::vector<float>>;

// The weights, in PyTorch's layout (torch.nn.LSTM, torch.nn.Linear).
struct Network {
  int input = 28, hidden = 0, output = 0;
  bool bidirectional = false;  // a second LSTM over the reversed sequence
  std::vector<float> w_ih;  // [4H × input], gate order i, f, g, o
  std::vector<float> w_hh;  // [4H × H]
  std::vector<float> b_ih;  // [4H]
  std::vector<float> b_hh;  // [4H]
  // The backward direction (PyTorch's *_l0_reverse), empty when causal.
  std::vector<float> w_ih_r, w_hh_r, b_ih_r, b_hh_r;
  std::vector<float> fc_w;  // [output × width()]: columns [0, H) read h_fwd, [H, 2H) h_bwd
  std::vector<float> fc_b;  // [output]

  int directions() const { return bidirectional ? 2 : 1; }
  int width() const { return directions() * hidden; }  // what the output layer reads

  // Every parameter tensor with its PyTorch name and shape, in PyTorch's
  // order (the backward direction's only when bidirectional): the one list
  // the model file, the checkpoint, the optimiser and the bindings walk.
  std::vector<NetworkTensor> tensors();
  std::vector<ConstNetworkTensor> tensors() const;

  // Random initialisation as PyTorch does it: U(−1/√H, 1/√H) for the LSTM,
  // U(−1/√W, 1/√W) for the linear layer (fan-in W = width()), from a seeded
  // generator, drawn in the order of tensors().
  static Network random(int input, int hidden, int output, uint64_t seed, bool bidirectional = false);
};

// One direction's operands packed for kernels::gemm.
struct PackedDirection {
  // [W_ih | W_hh]ᵀ stacked, [(I + H) × 4H]: a step's gates are one product
  // [x_t | h_{t−1}] · w_xh_t, so nothing of a block's input projection has to
  // wait in memory for its step.
  kernels::PackedB w_xh_t;
  kernels::PackedB fc_w_t;  // this direction's H columns of fc.weight, transposed
  std::vector<float> bias;  // b_ih + b_hh, [4H]
};

struct PackedNetwork {
  PackedDirection forward, backward;  // backward is empty when causal
  explicit PackedNetwork(const Network& net);
};

// Warm-up of a chunk, in 96 Hz steps, chosen by measuring how fast the state
// forgets (bench/model_forgetting.py): the largest keypoint difference between
// a run started from a zero state W steps early and the sequential run falls
// below 1e-3 px at W = 96 for PyTorch-initialised weights (LSTM 200) and at
// W = 256 (4.9e-4 px; 1.1e-2 px at 192) for an LSTM 200 trained by a2b train
// on a task with a 16-step memory; from W = 384 both sit at the float
// rounding floor of 1.2e-4 px. 384 steps = 4 s of audio. A bidirectional
// model's backward direction warms up from the future side of each chunk by
// the same W: trained on the same task it reaches the floor at W = 256
// (3.1e-3 px at 192), PyTorch-initialised at W = 128.
constexpr int kDefaultWarmupSteps = 384;

// A bidirectional network runs its two directions (the backward one over the
// reversed input) one after the other on one thread, and side by side from
// two threads, each with half of the chunk threads.
struct InferenceOptions {
  int threads = 1;                       // chunks are split over this many threads
  int warmup_steps = kDefaultWarmupSteps;
  int64_t min_chunk_steps = 4 * kDefaultWarmupSteps;  // shortest chunk (keeps the warm-up overhead ≤ 25 %)
  // Rows of the recurrent GEMM per thread. One micro-kernel's worth
  // (kernels::kRows): its 6 × 32 tile costs the same for 1 to 6 rows, the
  // weights stay in L2 however few rows read them, so a chunk beyond six only
  // adds warm-up, and a seventh adds a nearly empty tile. Measured on a
  // 10-minute bake (bake_bench, one thread, AMD EPYC): the bidirectional model
  // 0.86 s with 37 chunks, 0.78 s with 36, 0.70 s with 12 or 6.
  int chunks_per_thread = kernels::kRows;
  bool sequential = false;               // one chunk from step 0: the reference
};

// Runs the network on z-normalised inputs x [T × input]; returns the
// normalised outputs y [T × output] (no delay, no de-normalisation).
std::vector<float> run_network(const Network& net, const PackedNetwork& packed, const float* x, int64_t T,
                               const InferenceOptions& options = {});

struct NoteListener;

// A pair (session 18, models/README.md): a piano model of two networks whose
// keypoints are averaged. Its features are MFCC-28 and the semitone set side
// by side (mfcc28+semitone); `net` reads the 28 MFCC columns, and the
// listener, a second model of its own (network, normalisation, PCA, delay),
// reads the notes it hears in the semitone columns (features/heard_notes.h)
// by hand. Each alone follows the pianist about as well; their errors differ,
// so the mean follows better than either. In the file the listener's tensors
// carry the prefix "listener." beside its key templates
// ("listener.key_templates", [88, components]); metadata 'listener' holds its
// own metadata and 'hearing' the HearingOptions.
struct Model {
  std::string path;  // where it was read from (for messages)
  Network net;
  std::vector<float> input_mean, input_std;    // [input]
  std::vector<float> output_mean, output_std;  // [k] each ([1] in the file is broadcast)
  bool shared_output_std = false;              // the file stores norm.output_std as [1]
  bool shared_output_mean = false;
  std::vector<float> pca_mean;        // [100]
  std::vector<float> pca_components;  // [k × 100]
  // Target at step t is the pose at t − d. A bidirectional network hears all
  // of the recording at every step, so d only shifts which step's output
  // decodes a pose; 0 is its natural value (a2b train --bidirectional).
  int delay_steps = 0;
  features::FeatureSpec features;     // what the model hears (metadata 'features'); net.input == features.dim(), or 28 in a pair
  std::map<std::string, std::string> metadata;
  std::shared_ptr<const PackedNetwork> packed;  // built by load_model / prepare()
  std::shared_ptr<const NoteListener> listener;  // a pair's second member, or null

  int k() const { return net.output; }
  void prepare();  // (re)builds `packed` after the weights changed

  // Features [T × features.dim()] → normalised outputs [T × k] of `net` (in a pair, its first network's).
  std::vector<float> forward(const float* features, int64_t T, const InferenceOptions& options = {}) const;
  // Features [T × features.dim()] → keypoints [T × 100] (pixels); a pair's
  // the mean of both networks'. The pose at step s is
  // decoded from output min(s + d, T − 1): the last d poses hold the last
  // output, for which no future audio exists. Throws Error naming the model
  // and the step when a prediction is not finite.
  std::vector<float> predict(const float* features, int64_t T, const InferenceOptions& options = {}) const;
  // Normalised outputs [T × k] → keypoints [T × 100] with the delay applied.
  std::vector<float> decode(const std::vector<float>& y, int64_t T) const;
};

struct NoteListener {
  Model model;  // features: notes by hand
  features::KeyTemplates templates;
  features::HearingOptions hearing;
  // The notes heard in semitone rows [T × stride] (their first 88 columns), by hand: `model`'s input [T × 90].
  std::vector<float> hear(const float* semitone, int64_t T, int stride) const;
};

// The pair of an MFCC-28 piano model and a notes-by-hand one (both as a2b
// train writes them) with the key templates the second hears through. Throws
// InvalidInput naming the file that is not what its place needs.
Model make_pair(const Model& mfcc, const Model& notes, const features::KeyTemplates& templates,
                const features::HearingOptions& hearing = {});

// Reads and validates a model file: the container (read_safetensors), every
// required tensor and its shape against the others, finite values, positive
// scales, the format version and the feature record (metadata 'features'):
// an MFCC record must equal this a2b's MFCC-28 (MfccOptions{}.to_json()), a
// semitone record must be one features::from_json accepts, and the network's
// input width must be that set's. Throws ModelFormatError
// with one sentence that starts with the path.
Model load_model(const std::string& path);
// The same for a file held in memory; `name` stands for it in messages.
Model parse_model(const std::string& bytes, const std::string& name);

// Writes the model atomically with its metadata; sets format_version,
// a2b_version, features (model.features.to_json()), keypoint_layout, delay_steps, pca_k and hidden,
// and bidirectional = "true" for a bidirectional network (a causal file has no such key,
// byte for byte as before the key existed).
void save_model(const std::string& path, const Model& model);

// The MFCC-28 feature parameters (a model or dataset without another record has these).
std::string current_feature_json();

}  // namespace a2b
