#include "train/lstm_train.h"

#include <algorithm>
#include <cmath>

#include "common/error.h"
#include "common/splitmix64.h"
#include "model/side_by_side.h"

namespace a2b::train {

Network zeros_like(const Network& n) {
  Network z = n;
  for (NetworkTensor& t : z.tensors()) std::fill(t.values->begin(), t.values->end(), 0.f);
  return z;
}

LstmTrainer::LstmTrainer(int input, int hidden, int output, bool bidirectional, float velocity_weight)
    : I_(input),
      H_(hidden),
      K_(output),
      bidirectional_(bidirectional),
      velocity_weight_(velocity_weight),
      W_(bidirectional ? 2 * hidden : hidden) {}

void LstmTrainer::run_lstm(const std::vector<float>& w_ih, const std::vector<float>& w_hh,
                           const std::vector<float>& b_ih, const std::vector<float>& b_hh, Direction& d) const {
  const int B = B_, T = T_, I = I_, H = H_, G = 4 * H;
  const size_t TB = size_t(T) * B;
  d.gates.resize(TB * G), d.c.assign((TB + B) * H, 0.f), d.h.assign((TB + B) * H, 0.f), d.tanh_c.resize(TB * H);
  const kernels::PackedB w_ih_t = kernels::pack(w_ih.data(), I, G, I, true);
  const kernels::PackedB w_hh_t = kernels::pack(w_hh.data(), H, G, H, true);
  for (size_t r = 0; r < TB; ++r)
    for (int j = 0; j < G; ++j) d.gates[r * G + j] = b_ih[j] + b_hh[j];
  kernels::gemm(TB, d.x.data(), I, w_ih_t, d.gates.data(), G, true);
  for (int t = 0; t < T; ++t) {
    float* g = d.gates.data() + size_t(t) * B * G;
    kernels::gemm(B, d.h.data() + size_t(t) * B * H, H, w_hh_t, g, G, true);
    float* c = d.c.data() + size_t(t + 1) * B * H;
    std::copy_n(d.c.data() + size_t(t) * B * H, size_t(B) * H, c);
    kernels::lstm_pointwise(B, H, g, c, d.h.data() + size_t(t + 1) * B * H, H, true,
                            d.tanh_c.data() + size_t(t) * B * H);
  }
}

float LstmTrainer::forward(const Network& net, const Batch& b, float dropout, uint64_t seed) {
  if (net.input != I_ || net.hidden != H_ || net.output != K_ || net.bidirectional != bidirectional_)
    throw Error("LstmTrainer: network shape changed");
  const int B = b.size, T = b.steps, I = I_, H = H_, W = W_, K = K_;
  if (b.x.size() != size_t(B) * T * I || b.target.size() != size_t(B) * T * K || b.mask.size() != size_t(B) * T)
    throw InvalidInput("training batch: arrays do not match [B, T, I], [B, T, k], [B, T]");
  B_ = B, T_ = T;
  const size_t TB = size_t(T) * B;
  Direction& fwd = dir_[0];
  fwd.x.resize(TB * I), drop_.resize(TB * W), hd_.resize(TB * W), y_.resize(TB * K);
  target_.resize(TB * K), mask_.resize(TB);
  mask_count_ = 0;
  for (int t = 0; t < T; ++t)
    for (int s = 0; s < B; ++s) {
      const size_t src = size_t(s) * T + t, dst = size_t(t) * B + s;
      std::copy_n(b.x.begin() + src * I, I, fwd.x.begin() + dst * I);
      std::copy_n(b.target.begin() + src * K, K, target_.begin() + dst * K);
      mask_[dst] = b.mask[src];
      mask_count_ += b.mask[src];
    }
  if (bidirectional_) {  // the two directions side by side, as at inference
    Direction& bwd = dir_[1];
    bwd.x.resize(TB * I);
    for (int t = 0; t < T; ++t)
      std::copy_n(fwd.x.data() + size_t(T - 1 - t) * B * I, size_t(B) * I, bwd.x.data() + size_t(t) * B * I);
    side_by_side([&] { run_lstm(net.w_ih_r, net.w_hh_r, net.b_ih_r, net.b_hh_r, bwd); },
                 [&] { run_lstm(net.w_ih, net.w_hh, net.b_ih, net.b_hh, fwd); });
  } else {
    run_lstm(net.w_ih, net.w_hh, net.b_ih, net.b_hh, fwd);
  }
  // hd = [h_fwd,t ; h_bwd,t] per row, then dropout.
  for (size_t r = 0; r < TB; ++r) std::copy_n(fwd.h.data() + (B + r) * H, H, hd_.data() + r * W);
  if (bidirectional_) {
    const Direction& bwd = dir_[1];
    for (int t = 0; t < T; ++t)
      for (int s = 0; s < B; ++s)
        std::copy_n(bwd.h.data() + (size_t(T - t) * B + s) * H, H, hd_.data() + (size_t(t) * B + s) * W + H);
  }
  if (dropout > 0) {
    uint64_t state = seed;
    const float keep = 1.0f / (1.0f - dropout);
    const uint64_t threshold = static_cast<uint64_t>(double(dropout) * 18446744073709551615.0);
    for (size_t i = 0; i < TB * W; ++i) {
      drop_[i] = splitmix64(state) < threshold ? 0.0f : keep;
      hd_[i] *= drop_[i];
    }
  } else {
    std::fill(drop_.begin(), drop_.end(), 1.0f);
  }
  const kernels::PackedB fc_t = kernels::pack(net.fc_w.data(), W, K, W, true);
  kernels::gemm(TB, hd_.data(), W, fc_t, y_.data(), K, false);
  double loss = 0;
  for (size_t r = 0; r < TB; ++r) {
    double e = 0;
    for (int j = 0; j < K; ++j) {
      y_[r * K + j] += net.fc_b[j];
      const double d = y_[r * K + j] - target_[r * K + j];
      e += d * d;
    }
    loss += mask_[r] * e;
  }
  double total = mask_count_ > 0 ? loss / (mask_count_ * K) : 0.0;
  pair_count_ = 0;
  if (velocity_weight_ > 0) {
    // velocity_error_[r] = mask_t mask_{t−1}·(Δy − Δtarget) of row r = t·B + s
    // and its step before, r − B (zero for t = 0).
    velocity_error_.assign(TB * K, 0.f);
    double velocity = 0;
    for (size_t r = B; r < TB; ++r) {
      const float w = mask_[r] * mask_[r - B];
      if (w == 0) continue;
      pair_count_ += w;
      for (int j = 0; j < K; ++j) {
        const float d = (y_[r * K + j] - y_[(r - B) * K + j]) - (target_[r * K + j] - target_[(r - B) * K + j]);
        velocity_error_[r * K + j] = w * d;
        velocity += double(w) * d * d;
      }
    }
    if (pair_count_ > 0) total += velocity_weight_ * velocity / (pair_count_ * K);
  }
  return static_cast<float>(total);
}

float LstmTrainer::loss(const Network& net, const Batch& b, std::vector<float>* y) {
  const float l = forward(net, b, 0.0f, 0);
  if (y) {
    y->resize(size_t(b.size) * b.steps * K_);
    for (int t = 0; t < b.steps; ++t)
      for (int s = 0; s < b.size; ++s)
        std::copy_n(y_.begin() + (size_t(t) * b.size + s) * K_, K_, y->begin() + (size_t(s) * b.steps + t) * K_);
  }
  return l;
}

void LstmTrainer::backpropagate(const std::vector<float>& w_hh_in, const Direction& d, const std::vector<float>& dh_out,
                                std::vector<float>& g_ih, std::vector<float>& g_hh, std::vector<float>& g_b_ih,
                                std::vector<float>& g_b_hh) const {
  const int B = B_, T = T_, I = I_, H = H_, G = 4 * H;
  const size_t TB = size_t(T) * B;
  // Backward through time. With activations i, f, g, o and tc = tanh(c_t):
  //   dc = dc_next + dh ⊙ o ⊙ (1 − tc²)
  //   da_i = dc ⊙ g ⊙ i(1 − i),  da_f = dc ⊙ c_{t−1} ⊙ f(1 − f)
  //   da_g = dc ⊙ i ⊙ (1 − g²),  da_o = dh ⊙ tc ⊙ o(1 − o)
  //   dc_next = dc ⊙ f,  dh_next = da · W_hh
  const kernels::PackedB w_hh = kernels::pack(w_hh_in.data(), G, H, H, false);
  std::vector<float> da(TB * G), dh_next(size_t(B) * H, 0.f), dc_next(size_t(B) * H, 0.f);
  for (int t = T - 1; t >= 0; --t) {
    const float* gt = d.gates.data() + size_t(t) * B * G;
    const float* tc = d.tanh_c.data() + size_t(t) * B * H;
    const float* cp = d.c.data() + size_t(t) * B * H;
    const float* dho = dh_out.data() + size_t(t) * B * H;
    float* dat = da.data() + size_t(t) * B * G;
    for (int s = 0; s < B; ++s) {
      const float* gi = gt + size_t(s) * G;
      const float *gf = gi + H, *gg = gf + H, *go = gg + H;
      float* ai = dat + size_t(s) * G;
      float *af = ai + H, *ag = af + H, *ao = ag + H;
      float* dcn = dc_next.data() + size_t(s) * H;
      const float* dhn = dh_next.data() + size_t(s) * H;
#pragma omp simd
      for (int j = 0; j < H; ++j) {
        const float dh = dho[size_t(s) * H + j] + dhn[j];
        const float tcj = tc[size_t(s) * H + j];
        const float i = gi[j], f = gf[j], g = gg[j], o = go[j];
        const float dc = dcn[j] + dh * o * (1 - tcj * tcj);
        ai[j] = dc * g * i * (1 - i);
        af[j] = dc * cp[size_t(s) * H + j] * f * (1 - f);
        ag[j] = dc * i * (1 - g * g);
        ao[j] = dh * tcj * o * (1 - o);
        dcn[j] = dc * f;
      }
    }
    if (t > 0) kernels::gemm(B, dat, G, w_hh, dh_next.data(), H, false);
  }
  // Weight gradients as single products over all steps:
  //   W_hh: daᵀ [4H × TB] · h_{t−1} [TB × H],  W_ih: daᵀ · x [TB × I].
  std::vector<float> dat(TB * G);
  kernels::transpose(da.data(), TB, G, dat.data());
  kernels::gemm(G, dat.data(), TB, kernels::pack(d.h.data(), TB, H, H, false), g_hh.data(), H, false);
  kernels::gemm(G, dat.data(), TB, kernels::pack(d.x.data(), TB, I, I, false), g_ih.data(), I, false);
  for (size_t r = 0; r < TB; ++r)
    for (int j = 0; j < G; ++j) g_b_ih[j] += da[r * G + j];
  g_b_hh = g_b_ih;
}

float LstmTrainer::loss_and_gradients(const Network& net, const Batch& b, float dropout, uint64_t seed, Network* grad) {
  const float l = forward(net, b, dropout, seed);
  const int B = B_, T = T_, H = H_, W = W_, K = K_;
  const size_t TB = size_t(T) * B;
  *grad = zeros_like(net);
  // dL/dy = 2 (y − target) mask / (N k), and the velocity term's.
  std::vector<float> dy(TB * K);
  const float norm = mask_count_ > 0 ? static_cast<float>(2.0 / (mask_count_ * K)) : 0.0f;
  for (size_t r = 0; r < TB; ++r)
    for (int j = 0; j < K; ++j) dy[r * K + j] = norm * mask_[r] * (y_[r * K + j] - target_[r * K + j]);
  // The velocity term: each pair's error pulls on both of its steps.
  if (pair_count_ > 0) {
    const float vnorm = static_cast<float>(2.0 * velocity_weight_ / (pair_count_ * K));
    for (size_t r = B; r < TB; ++r)
      for (int j = 0; j < K; ++j) {
        const float e = vnorm * velocity_error_[r * K + j];
        dy[r * K + j] += e, dy[(r - B) * K + j] -= e;
      }
  }
  for (size_t r = 0; r < TB; ++r)
    for (int j = 0; j < K; ++j) grad->fc_b[j] += dy[r * K + j];
  // fc.weight: dyᵀ [k × TB] · hd [TB × W].
  std::vector<float> dyt(TB * K);
  kernels::transpose(dy.data(), TB, K, dyt.data());
  kernels::gemm(K, dyt.data(), TB, kernels::pack(hd_.data(), TB, W, W, false), grad->fc_w.data(), W, false);
  // dh from the output layer: dy [TB × k] · fc.weight [k × W], through dropout.
  std::vector<float> dh_out(TB * W);
  kernels::gemm(TB, dy.data(), K, kernels::pack(net.fc_w.data(), K, W, W, false), dh_out.data(), W, false);
  for (size_t i = 0; i < TB * W; ++i) dh_out[i] *= drop_[i];
  if (!bidirectional_) {
    backpropagate(net.w_hh, dir_[0], dh_out, grad->w_ih, grad->w_hh, grad->b_ih, grad->b_hh);
    return l;
  }
  // Each direction's columns of dh, in the order it read the sequence.
  std::vector<float> dh_fwd(TB * H), dh_bwd(TB * H);
  for (int t = 0; t < T; ++t)
    for (int s = 0; s < B; ++s) {
      const float* row = dh_out.data() + (size_t(t) * B + s) * W;
      std::copy_n(row, H, dh_fwd.data() + (size_t(t) * B + s) * H);
      std::copy_n(row + H, H, dh_bwd.data() + (size_t(T - 1 - t) * B + s) * H);
    }
  side_by_side(
      [&] { backpropagate(net.w_hh_r, dir_[1], dh_bwd, grad->w_ih_r, grad->w_hh_r, grad->b_ih_r, grad->b_hh_r); },
      [&] { backpropagate(net.w_hh, dir_[0], dh_fwd, grad->w_ih, grad->w_hh, grad->b_ih, grad->b_hh); });
  return l;
}

Adam::Adam(const Network& shape, double lr_) : lr(lr_), m_(zeros_like(shape)), v_(zeros_like(shape)) {}

void Adam::step(Network& net, const Network& grad) {
  ++t_;
  const double b1 = 0.9, b2 = 0.999, eps = 1e-8;
  const double c1 = 1 - std::pow(b1, double(t_)), c2 = 1 - std::pow(b2, double(t_));
  const std::vector<NetworkTensor> p = net.tensors(), m = m_.tensors(), v = v_.tensors();
  const std::vector<ConstNetworkTensor> g = grad.tensors();
  for (size_t k = 0; k < p.size(); ++k)
    for (size_t i = 0; i < p[k].values->size(); ++i) {
      float &pi = (*p[k].values)[i], &mi = (*m[k].values)[i], &vi = (*v[k].values)[i];
      const float gi = (*g[k].values)[i];
      mi = static_cast<float>(b1 * mi + (1 - b1) * gi);
      vi = static_cast<float>(b2 * vi + (1 - b2) * double(gi) * gi);
      pi -= static_cast<float>(lr * (mi / c1) / (std::sqrt(vi / c2) + eps));
    }
}

double gradient_norm(const Network& g) {
  double s = 0;
  for (const ConstNetworkTensor& t : g.tensors())
    for (float x : *t.values) s += double(x) * x;
  return std::sqrt(s);
}

void scale(Network& g, float factor) {
  for (NetworkTensor& t : g.tensors())
    for (float& x : *t.values) x *= factor;
}

void update_weight_average(Network& avg, const Network& net, double decay, int64_t t) {
  const double beta = std::min(decay, (1.0 + double(t)) / (10.0 + double(t)));
  const float w = static_cast<float>(1 - beta);
  const std::vector<NetworkTensor> a = avg.tensors();
  const std::vector<ConstNetworkTensor> n = net.tensors();
  for (size_t k = 0; k < a.size(); ++k) {
    std::vector<float>& av = *a[k].values;
    const std::vector<float>& nv = *n[k].values;
    for (size_t i = 0; i < av.size(); ++i) av[i] += w * (nv[i] - av[i]);
  }
}

}  // namespace a2b::train
