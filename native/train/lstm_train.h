// The training pass of the paper's network (§3.3): LSTM → dropout → Linear on
// a batch of equal-length sequences, a masked mean squared error, and its
// gradients by backpropagation through time; for a bidirectional network
// through both directions, the backward one over the reversed sequence (the
// two directions run on two threads; the numbers do not depend on it). Time-major buffers make every
// product but the recurrent one a single large GEMM; the recurrent products
// are [B × H]·[H × 4H] forward and [B × 4H]·[4H × H] backward.
#pragma once

#include <cstdint>
#include <utility>
#include <vector>

#include "model/kernels.h"
#include "model/model.h"

namespace a2b::train {

// A batch of `size` sequences of `steps` steps, batch-major (PyTorch's
// batch_first): x [B × T × I] normalised inputs, target [B × T × k]
// normalised outputs, mask [B × T] (1 = the step counts in the loss).
struct Batch {
  int size = 0, steps = 0;
  std::vector<float> x, target, mask;
};

// A network of `n`'s shape with every parameter 0 (a gradient's accumulator;
// its output is 0 at every step, the constant-mean predictor's).
Network zeros_like(const Network& n);

class LstmTrainer {
 public:
  // velocity_weight λ adds the error of the step-to-step change to the loss:
  //   loss = Σ mask·(y − target)² / (Σ mask · k)
  //        + λ Σ mask_t mask_{t−1}·(Δy − Δtarget)² / (Σ mask_t mask_{t−1} · k),
  // Δy = y_t − y_{t−1}. It penalises the jitter a position loss hardly sees
  // (a 96 Hz wobble of a pixel moves the error little and the jerk much).
  LstmTrainer(int input, int hidden, int output, bool bidirectional = false, float velocity_weight = 0);

  // The loss above; fills `grad` (same shapes as `net`) with d loss / d
  // weights. Dropout p on the LSTM output (inverted: kept values scaled by
  // 1/(1 − p)), drawn from `seed`; p = 0 turns it off.
  float loss_and_gradients(const Network& net, const Batch& batch, float dropout, uint64_t seed, Network* grad);

  // Forward only, no dropout: the loss and the outputs y [B × T × k].
  float loss(const Network& net, const Batch& batch, std::vector<float>* y = nullptr);

  // The last pass's output for sequence b at step t ([k] values).
  const float* output_row(int b, int t) const { return y_.data() + (size_t(t) * B_ + b) * K_; }

 private:
  // One direction's record of the forward pass, time-major in the order it
  // reads the sequence (the backward direction's step τ is step T − 1 − τ).
  struct Direction {
    std::vector<float> x;       // [T × B × I]
    std::vector<float> gates;   // [T × B × 4H], activations after forward
    std::vector<float> c, h;    // [(T+1) × B × H], slot 0 = zero state
    std::vector<float> tanh_c;  // [T × B × H]
  };
  float forward(const Network& net, const Batch& batch, float dropout, uint64_t seed);
  void run_lstm(const std::vector<float>& w_ih, const std::vector<float>& w_hh, const std::vector<float>& b_ih,
                const std::vector<float>& b_hh, Direction& d) const;
  // Backpropagation through time of direction d, given d loss / d h [T × B × H]
  // in its reading order; accumulates nothing, writes the four gradients.
  void backpropagate(const std::vector<float>& w_hh, const Direction& d, const std::vector<float>& dh,
                     std::vector<float>& g_ih, std::vector<float>& g_hh, std::vector<float>& g_b_ih,
                     std::vector<float>& g_b_hh) const;
  int I_, H_, K_;
  bool bidirectional_;
  float velocity_weight_;
  int W_;  // what the output layer reads: H, or 2H when bidirectional
  int B_ = 0, T_ = 0;
  Direction dir_[2];          // forward; backward (bidirectional only)
  std::vector<float> drop_;   // [T × B × W] dropout scale (0 or 1/(1−p))
  std::vector<float> hd_;     // [T × B × W] [h_fwd ; h_bwd] after dropout
  std::vector<float> y_;      // [T × B × k]
  std::vector<float> target_, mask_;  // time-major
  std::vector<float> velocity_error_;  // [T × B × k] the velocity term's weighted residuals (forward)
  double mask_count_ = 0, pair_count_ = 0;  // steps in the loss; consecutive pairs in the velocity term
};

// Adam (Kingma & Ba) with PyTorch's defaults β = (0.9, 0.999), ε = 1e-8.
class Adam {
 public:
  Adam(const Network& shape, double lr);
  void step(Network& net, const Network& grad);
  double lr;

  // The optimiser's state, for training checkpoints: the first and second
  // moment estimates and the number of steps taken.
  const Network& first_moment() const { return m_; }
  const Network& second_moment() const { return v_; }
  int64_t steps() const { return t_; }
  void restore(Network m, Network v, int64_t steps) { m_ = std::move(m), v_ = std::move(v), t_ = steps; }

 private:
  Network m_, v_;
  int64_t t_ = 0;
};

// √(Σ g²) over all parameter tensors, and scaling by a factor.
double gradient_norm(const Network& g);
void scale(Network& g, float factor);

// An exponential moving average of the weights (Polyak averaging), updated
// after every optimiser step: avg ← avg + (1 − β_t)(net − avg), with
// β_t = min(β, (1 + t) / (10 + t)) at update t, so that the first updates are
// not held to the random initialisation.
void update_weight_average(Network& avg, const Network& net, double decay, int64_t t);

}  // namespace a2b::train
