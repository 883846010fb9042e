#include "train/lstm_train.h"

#include <algorithm>
#include <cmath>

#include "common/error.h"
#include "common/splitmix64.h"

namespace a2b::train {

namespace {

Network zeros_like(const Network& n) {
  Network z = n;
  for_each_tensor(z, n, [](std::vector<float>& a, const std::vector<float>&) { std::fill(a.begin(), a.end(), 0.f); });
  return z;
}

}  // namespace

LstmTrainer::LstmTrainer(int input, int hidden, int output) : I_(input), H_(hidden), K_(output) {}

float LstmTrainer::forward(const Network& net, const Batch& b, float dropout, uint64_t seed) {
  if (net.input != I_ || net.hidden != H_ || net.output != K_) throw Error("LstmTrainer: network shape changed");
  const int B = b.size, T = b.steps, I = I_, H = H_, G = 4 * H, K = K_;
  if (b.x.size() != size_t(B) * T * I || b.target.size() != size_t(B) * T * K || b.mask.size() != size_t(B) * T)
    throw InvalidInput("training batch: arrays do not match [B, T, I], [B, T, k], [B, T]");
  B_ = B, T_ = T;
  const size_t TB = size_t(T) * B;
  x_.resize(TB * I), gates_.resize(TB * G), c_.assign((TB + B) * H, 0.f), h_.assign((TB + B) * H, 0.f);
  tanh_c_.resize(TB * H), drop_.resize(TB * H), hd_.resize(TB * H), y_.resize(TB * K);
  target_.resize(TB * K), mask_.resize(TB);
  mask_count_ = 0;
  for (int t = 0; t < T; ++t)
    for (int s = 0; s < B; ++s) {
      const size_t src = size_t(s) * T + t, dst = size_t(t) * B + s;
      std::copy_n(b.x.begin() + src * I, I, x_.begin() + dst * I);
      std::copy_n(b.target.begin() + src * K, K, target_.begin() + dst * K);
      mask_[dst] = b.mask[src];
      mask_count_ += b.mask[src];
    }
  const kernels::PackedB w_ih_t = kernels::pack(net.w_ih.data(), I, G, I, true);
  const kernels::PackedB w_hh_t = kernels::pack(net.w_hh.data(), H, G, H, true);
  const kernels::PackedB fc_t = kernels::pack(net.fc_w.data(), H, K, H, true);
  for (size_t r = 0; r < TB; ++r)
    for (int j = 0; j < G; ++j) gates_[r * G + j] = net.b_ih[j] + net.b_hh[j];
  kernels::gemm(TB, x_.data(), I, w_ih_t, gates_.data(), G, true);
  for (int t = 0; t < T; ++t) {
    float* g = gates_.data() + size_t(t) * B * G;
    kernels::gemm(B, h_.data() + size_t(t) * B * H, H, w_hh_t, g, G, true);
    float* c = c_.data() + size_t(t + 1) * B * H;
    std::copy_n(c_.data() + size_t(t) * B * H, size_t(B) * H, c);
    kernels::lstm_pointwise(B, H, g, c, h_.data() + size_t(t + 1) * B * H, H, true, tanh_c_.data() + size_t(t) * B * H);
  }
  const float* h_out = h_.data() + size_t(B) * H;
  if (dropout > 0) {
    uint64_t state = seed;
    const float keep = 1.0f / (1.0f - dropout);
    const uint64_t threshold = static_cast<uint64_t>(double(dropout) * 18446744073709551615.0);
    for (size_t i = 0; i < TB * H; ++i) {
      drop_[i] = splitmix64(state) < threshold ? 0.0f : keep;
      hd_[i] = h_out[i] * drop_[i];
    }
  } else {
    std::fill(drop_.begin(), drop_.end(), 1.0f);
    std::copy_n(h_out, TB * H, hd_.begin());
  }
  kernels::gemm(TB, hd_.data(), H, fc_t, y_.data(), K, false);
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
  return mask_count_ > 0 ? static_cast<float>(loss / (mask_count_ * K)) : 0.0f;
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

float LstmTrainer::loss_and_gradients(const Network& net, const Batch& b, float dropout, uint64_t seed, Network* grad) {
  const float l = forward(net, b, dropout, seed);
  const int B = B_, T = T_, I = I_, H = H_, G = 4 * H, K = K_;
  const size_t TB = size_t(T) * B;
  *grad = zeros_like(net);
  // dL/dy = 2 (y − target) mask / (N k).
  std::vector<float> dy(TB * K);
  const float norm = mask_count_ > 0 ? static_cast<float>(2.0 / (mask_count_ * K)) : 0.0f;
  for (size_t r = 0; r < TB; ++r)
    for (int j = 0; j < K; ++j) {
      dy[r * K + j] = norm * mask_[r] * (y_[r * K + j] - target_[r * K + j]);
      grad->fc_b[j] += dy[r * K + j];
    }
  // fc.weight: dyᵀ [k × TB] · hd [TB × H].
  std::vector<float> dyt(TB * K);
  kernels::transpose(dy.data(), TB, K, dyt.data());
  kernels::gemm(K, dyt.data(), TB, kernels::pack(hd_.data(), TB, H, H, false), grad->fc_w.data(), H, false);
  // dh from the output layer: dy [TB × k] · fc.weight [k × H], through dropout.
  std::vector<float> dh_out(TB * H);
  kernels::gemm(TB, dy.data(), K, kernels::pack(net.fc_w.data(), K, H, H, false), dh_out.data(), H, false);
  for (size_t i = 0; i < TB * H; ++i) dh_out[i] *= drop_[i];

  // Backward through time. With activations i, f, g, o and tc = tanh(c_t):
  //   dc = dc_next + dh ⊙ o ⊙ (1 − tc²)
  //   da_i = dc ⊙ g ⊙ i(1 − i),  da_f = dc ⊙ c_{t−1} ⊙ f(1 − f)
  //   da_g = dc ⊙ i ⊙ (1 − g²),  da_o = dh ⊙ tc ⊙ o(1 − o)
  //   dc_next = dc ⊙ f,  dh_next = da · W_hh
  const kernels::PackedB w_hh = kernels::pack(net.w_hh.data(), G, H, H, false);
  std::vector<float> da(TB * G), dh_next(size_t(B) * H, 0.f), dc_next(size_t(B) * H, 0.f);
  for (int t = T - 1; t >= 0; --t) {
    const float* gt = gates_.data() + size_t(t) * B * G;
    const float* tc = tanh_c_.data() + size_t(t) * B * H;
    const float* cp = c_.data() + size_t(t) * B * H;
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
  kernels::gemm(G, dat.data(), TB, kernels::pack(h_.data(), TB, H, H, false), grad->w_hh.data(), H, false);
  kernels::gemm(G, dat.data(), TB, kernels::pack(x_.data(), TB, I, I, false), grad->w_ih.data(), I, false);
  for (size_t r = 0; r < TB; ++r)
    for (int j = 0; j < G; ++j) grad->b_ih[j] += da[r * G + j];
  grad->b_hh = grad->b_ih;
  return l;
}

Adam::Adam(const Network& shape, double lr_) : lr(lr_), m_(zeros_like(shape)), v_(zeros_like(shape)) {}

void Adam::step(Network& net, const Network& grad) {
  ++t_;
  const double b1 = 0.9, b2 = 0.999, eps = 1e-8;
  const double c1 = 1 - std::pow(b1, double(t_)), c2 = 1 - std::pow(b2, double(t_));
  auto update = [&](std::vector<float>& p, const std::vector<float>& g, std::vector<float>& m, std::vector<float>& v) {
    for (size_t i = 0; i < p.size(); ++i) {
      m[i] = static_cast<float>(b1 * m[i] + (1 - b1) * g[i]);
      v[i] = static_cast<float>(b2 * v[i] + (1 - b2) * double(g[i]) * g[i]);
      p[i] -= static_cast<float>(lr * (m[i] / c1) / (std::sqrt(v[i] / c2) + eps));
    }
  };
  update(net.w_ih, grad.w_ih, m_.w_ih, v_.w_ih);
  update(net.w_hh, grad.w_hh, m_.w_hh, v_.w_hh);
  update(net.b_ih, grad.b_ih, m_.b_ih, v_.b_ih);
  update(net.b_hh, grad.b_hh, m_.b_hh, v_.b_hh);
  update(net.fc_w, grad.fc_w, m_.fc_w, v_.fc_w);
  update(net.fc_b, grad.fc_b, m_.fc_b, v_.fc_b);
}

double gradient_norm(const Network& g) {
  double s = 0;
  Network& gm = const_cast<Network&>(g);
  for_each_tensor(gm, g, [&](std::vector<float>& a, const std::vector<float>&) {
    for (float x : a) s += double(x) * x;
  });
  return std::sqrt(s);
}

void scale(Network& g, float factor) {
  for_each_tensor(g, g, [&](std::vector<float>& a, const std::vector<float>&) {
    for (float& x : a) x *= factor;
  });
}

}  // namespace a2b::train
