#include "features/mfcc.h"

#include <immintrin.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <sstream>
#include <thread>

#include "common/error.h"
#include "common/huge_pages.h"
#include "common/splitmix64.h"
#include "features/lanes.h"

namespace a2b {
namespace {

double mel(double hz) { return 1127.0 * std::log(1.0 + hz / 700.0); }

void require(bool ok, const std::string& what) {
  if (!ok) throw InvalidInput("MFCC option " + what);
}

// Σ a[i] b[i], vectorised (the pragma allows reassociating the sum).
__attribute__((target_clones("arch=x86-64-v3", "default"))) float dot(const float* __restrict a,
                                                                const float* __restrict b, int n) {
  float sum = 0;
#pragma omp simd reduction(+ : sum)
  for (int i = 0; i < n; ++i) sum += a[i] * b[i];
  return sum;
}

// raw[i] = src[i] · scale + noise[i] (noise may be null), with the sums
// Σ raw[i] and Σ raw[i]² in double, so that the energy after DC removal,
// Σ (x − m)² = Σ x² − n m², keeps its precision under any offset a 16-bit
// signal can have.
struct Sums {
  double sum, sum_squares;
};

__attribute__((target_clones("arch=x86-64-v3", "default"))) Sums load_frame(
    const float* __restrict src, const float* __restrict noise, float scale, int n, float* __restrict raw) {
  double sum = 0, sum_squares = 0;
  if (noise) {
#pragma omp simd reduction(+ : sum, sum_squares)
    for (int i = 0; i < n; ++i) {
      raw[i] = src[i] * scale + noise[i];
      sum += raw[i];
      sum_squares += double(raw[i]) * raw[i];
    }
  } else {
#pragma omp simd reduction(+ : sum, sum_squares)
    for (int i = 0; i < n; ++i) {
      raw[i] = src[i] * scale;
      sum += raw[i];
      sum_squares += double(raw[i]) * raw[i];
    }
  }
  return {sum, sum_squares};
}

// Kaldi's pre-emphasis and window of the DC-removed frame d = x − m, into
// `frame`:  y[i] = (d[i] − p·d[i−1]) · w[i],  d[−1] = d[0]. (Subtracting m
// before the difference keeps the float rounding of Kaldi's own order.)
__attribute__((target_clones("arch=x86-64-v3", "default"))) void emphasise_and_window(
    const float* __restrict raw, float mean, const float* __restrict window, int n, float p,
    float* __restrict frame) {
  frame[0] = (1 - p) * (raw[0] - mean) * window[0];
#pragma omp simd
  for (int i = 1; i < n; ++i) frame[i] = ((raw[i] - mean) - p * (raw[i - 1] - mean)) * window[i];
}

}  // namespace

void MfccOptions::check() const {
  require(sample_rate >= 8000 && sample_rate <= 192000, "sample_rate must be in [8000, 192000] Hz");
  require(frame_rate > 0 && frame_rate <= 1000, "frame_rate must be in (0, 1000] Hz");
  const double window = std::floor(sample_rate * window_seconds);
  require(window >= 16, "window_seconds gives fewer than 16 samples");
  require(fft_size >= window && (fft_size & (fft_size - 1)) == 0,
          "fft_size must be a power of two no smaller than the window (" +
              std::to_string(int(window)) + " samples)");
  require(num_mel_bins >= 4 && num_mel_bins <= 256, "num_mel_bins must be in [4, 256]");
  require(low_freq >= 0 && low_freq < high_freq && high_freq <= sample_rate / 2,
          "low_freq/high_freq must satisfy 0 <= low < high <= Nyquist");
  require(num_ceps >= 2 && num_ceps <= num_mel_bins, "num_ceps must be in [2, num_mel_bins]");
  require(preemphasis >= 0 && preemphasis <= 1, "preemphasis must be in [0, 1]");
  require(cepstral_lifter >= 0, "cepstral_lifter must be >= 0");
  require(energy_floor >= 0, "energy_floor must be >= 0");
  require(input_scale > 0, "input_scale must be > 0");
  require(dither >= 0 && dither <= 1000, "dither must be in [0, 1000]");
  require(delta_window >= 1 && delta_window <= 10, "delta_window must be in [1, 10]");
}

std::string MfccOptions::to_json() const {
  std::ostringstream s;
  s.precision(17);
  s << "{\"algorithm\": \"kaldi-mfcc\", \"sample_rate\": " << sample_rate
    << ", \"frame_rate\": " << frame_rate << ", \"window_seconds\": " << window_seconds
    << ", \"window_type\": \"hamming\", \"fft_size\": " << fft_size
    << ", \"num_mel_bins\": " << num_mel_bins << ", \"low_freq\": " << low_freq
    << ", \"high_freq\": " << high_freq << ", \"num_ceps\": " << num_ceps
    << ", \"use_energy\": true, \"raw_energy\": true, \"cepstral_lifter\": " << cepstral_lifter
    << ", \"preemphasis\": " << preemphasis
    << ", \"remove_dc_offset\": " << (remove_dc_offset ? "true" : "false")
    << ", \"input_scale\": " << input_scale << ", \"energy_floor\": " << energy_floor
    << ", \"dither\": " << dither << ", \"dither_kind\": \"splitmix64 table, triangular\""
    << ", \"delta_window\": " << delta_window
    << ", \"edges\": \"mirrored\", \"frame_centre\": \"t / frame_rate\""
    << ", \"order\": \"logE, c1..c13, dlogE, dc1..dc13\"}";
  return s.str();
}

Mfcc::Mfcc(const MfccOptions& options) : options_(options) {
  options_.check();
  const MfccOptions& o = options_;
  window_length_ = static_cast<int>(std::floor(o.sample_rate * o.window_seconds));
  const int n = window_length_;

  window_.resize(n);
  for (int i = 0; i < n; ++i)
    window_[i] = static_cast<float>(0.54 - 0.46 * std::cos(2 * M_PI * i / (n - 1)));

  // Kaldi's triangular filters, on FFT bins 0 .. fft_size/2 - 1 (the Nyquist
  // bin gets no weight), edges equally spaced in mel.
  const int fft_bins = o.fft_size / 2;
  const double bin_hz = o.sample_rate / o.fft_size;
  const double mel_low = mel(o.low_freq), mel_high = mel(o.high_freq);
  const double delta = (mel_high - mel_low) / (o.num_mel_bins + 1);
  mel_first_bin_.resize(o.num_mel_bins);
  mel_weights_.resize(o.num_mel_bins);
  for (int b = 0; b < o.num_mel_bins; ++b) {
    const double left = mel_low + b * delta, centre = left + delta, right = centre + delta;
    int first = -1;
    std::vector<float>& w = mel_weights_[b];
    for (int k = 0; k < fft_bins; ++k) {
      const double m = mel(bin_hz * k);
      const double weight = std::max(0.0, std::min((m - left) / (centre - left), (right - m) / (right - centre)));
      if (weight > 0) {
        if (first < 0) first = k;
        w.resize(k - first + 1, 0.f);
        w[k - first] = static_cast<float>(weight);
      }
    }
    mel_first_bin_[b] = std::max(first, 0);
    last_bin_ = std::max(last_bin_, mel_first_bin_[b] + static_cast<int>(w.size()) - 1);
  }

  log_energy_floor_ = o.energy_floor > 0 ? std::log(static_cast<float>(o.energy_floor))
                                        : -std::numeric_limits<float>::infinity();
  if (o.dither > 0) {
    dither_ = dither_table(o.fft_size);
    for (float& v : dither_) v *= static_cast<float>(o.dither);
  }

  // Orthonormal DCT-II rows, each scaled by its lifter coefficient.
  const int nb = o.num_mel_bins;
  dct_.resize(static_cast<size_t>(o.num_ceps) * nb);
  for (int i = 0; i < o.num_ceps; ++i) {
    const double scale = i == 0 ? std::sqrt(1.0 / nb) : std::sqrt(2.0 / nb);
    const double lifter = o.cepstral_lifter > 0 ? 1.0 + 0.5 * o.cepstral_lifter * std::sin(M_PI * i / o.cepstral_lifter) : 1.0;
    for (int j = 0; j < nb; ++j)
      dct_[i * nb + j] = static_cast<float>(lifter * scale * std::cos(M_PI / nb * (j + 0.5) * i));
  }
}

std::vector<float> dither_table(int fft_size) {
  std::vector<float> table(kDitherPeriod + fft_size);
  for (size_t k = 0; k < table.size(); ++k) {
    const uint64_t z = splitmix64_mix(k + kSplitmix64Increment);  // splitmix64 seeded 0, k-th number
    const double u1 = double(z >> 40) / 16777216.0, u2 = double((z >> 16) & 0xFFFFFF) / 16777216.0;
    table[k] = static_cast<float>(u1 + u2 - 1.0);
  }
  return table;
}

int64_t Mfcc::num_frames(int64_t num_samples) const {
  // Smallest T with T · hop >= num_samples; exact for the rational hops in use.
  const double frames = std::ceil(num_samples * options_.frame_rate / options_.sample_rate - 1e-9);
  return std::max<int64_t>(static_cast<int64_t>(frames), 0);
}

int64_t Mfcc::window_start(int64_t t) const {
  const double centre = static_cast<double>(t) * hop();
  return static_cast<int64_t>(std::floor(centre - 0.5 * (window_length_ - 1) + 0.5));
}

// Scratch arrays of one thread.
struct Mfcc::Work {
  explicit Work(const Mfcc& mfcc)
      : spectrum(mfcc.options_.fft_size), spectrum8(mfcc.options_.fft_size) {
    const int n = mfcc.window_length_, nb = mfcc.options_.num_mel_bins, fft = mfcc.options_.fft_size;
    raw.resize(n);
    mirrored.resize(n);
    frame.assign(fft, 0.f);  // frame[n..fft) stays zero: the padding
    power.resize(spectrum.num_bins());
    mel.resize(nb);
    log_mel.resize(nb);
    frame8.resize(static_cast<size_t>(fft) * 8);  // rows n..fft: the padding, zeroed for each FFT
    power8.resize(static_cast<size_t>(mfcc.last_bin_ + 1) * 8);
    mel8.resize(static_cast<size_t>(nb) * 8);
    log_mel8.resize(static_cast<size_t>(nb) * 8);
  }
  PowerSpectrum spectrum;
  PowerSpectrum8 spectrum8;
  std::vector<float> raw, mirrored, frame, power, mel, log_mel;
  std::vector<float> frame8, power8, mel8, log_mel8;  // [index][lane]
};

namespace {

// The 8-lane form of emphasise_and_window, in place on the frames x loaded
// by load_frames8: y[i][l] = ((x[i][l] − m_l) − p (x[i−1][l] − m_l)) · w[i].
// It runs from the last sample down, so x[i−1] is still the loaded sample
// when y[i] is computed; one buffer instead of two keeps the frame set (64 KB)
// in cache for the FFT.
__attribute__((target_clones("arch=x86-64-v3", "default"))) void emphasise_and_window8(
    float* __restrict frame, const float* __restrict mean, const float* __restrict window, int n, float p) {
  for (int i = n - 1; i >= 1; --i) {
    const float w = window[i];
#pragma omp simd
    for (int l = 0; l < kLanes; ++l)
      frame[i * kLanes + l] = ((frame[i * kLanes + l] - mean[l]) - p * (frame[(i - 1) * kLanes + l] - mean[l])) * w;
  }
#pragma omp simd
  for (int l = 0; l < kLanes; ++l) frame[l] = (1 - p) * (frame[l] - mean[l]) * window[0];
}

}  // namespace

void Mfcc::compute_single(const float* samples, int64_t num_samples, int64_t t, Work& w, float* out) const {
  const MfccOptions& o = options_;
  const int n = window_length_;
  const int nb = o.num_mel_bins;
  const int64_t start = window_start(t);
  const float* src = samples + start;
  if (start < 0 || start + n > num_samples) {  // mirror: x[-1-i] = x[i], x[N+i] = x[N-1-i]
    for (int i = 0; i < n; ++i) {
      int64_t s = start + i;
      if (s < 0) s = -s - 1;
      if (s >= num_samples) s = 2 * num_samples - 1 - s;
      w.mirrored[i] = samples[s];
    }
    src = w.mirrored.data();
  }
  const float* noise = dither_.empty() ? nullptr : dither_.data() + (t * kDitherStride) % kDitherPeriod;
  const Sums sums = load_frame(src, noise, static_cast<float>(o.input_scale), n, w.raw.data());
  const double mean = o.remove_dc_offset ? sums.sum / n : 0.0;
  // Raw energy: after DC removal, before pre-emphasis and window.
  const double energy = std::max(sums.sum_squares - 2 * mean * sums.sum + n * mean * mean, 0.0);
  emphasise_and_window(w.raw.data(), static_cast<float>(mean), window_.data(), n, static_cast<float>(o.preemphasis),
                       w.frame.data());
  w.spectrum.compute(w.frame.data(), w.power.data(), last_bin_);
  for (int b = 0; b < nb; ++b) {
    const std::vector<float>& weights = mel_weights_[b];
    w.mel[b] = dot(weights.data(), w.power.data() + mel_first_bin_[b], static_cast<int>(weights.size()));
  }
  log_floored(w.mel.data(), w.log_mel.data(), nb);
  float energy_f = static_cast<float>(energy), log_energy;
  log_floored(&energy_f, &log_energy, 1);
  out[0] = std::max(log_energy, log_energy_floor_);
  for (int i = 1; i < o.num_ceps; ++i) out[i] = dot(dct_.data() + i * nb, w.log_mel.data(), nb);
}

void Mfcc::compute_block8(const float* samples, int64_t t0, Work& w, float* out) const {
  const MfccOptions& o = options_;
  const int n = window_length_;
  const int nb = o.num_mel_bins;
  int64_t start[kLanes], noise_start[kLanes];
  for (int l = 0; l < kLanes; ++l) {
    start[l] = window_start(t0 + l);
    noise_start[l] = ((t0 + l) * kDitherStride) % kDitherPeriod;
  }
  double sum[kLanes], sum_squares[kLanes];
  load_frames8(samples, start, dither_.empty() ? nullptr : dither_.data(), noise_start,
               static_cast<float>(o.input_scale), n, w.frame8.data(), sum, sum_squares);
  float mean[kLanes], energy[kLanes], log_energy[kLanes];
  for (int l = 0; l < kLanes; ++l) {
    const double m = o.remove_dc_offset ? sum[l] / n : 0.0;
    mean[l] = static_cast<float>(m);
    energy[l] = static_cast<float>(std::max(sum_squares[l] - 2 * m * sum[l] + n * m * m, 0.0));
  }
  log_floored(energy, log_energy, kLanes);
  emphasise_and_window8(w.frame8.data(), mean, window_.data(), n, static_cast<float>(o.preemphasis));
  // The padding rows: the previous block's FFT worked in place in them.
  std::fill(w.frame8.begin() + static_cast<size_t>(n) * kLanes, w.frame8.end(), 0.f);
  w.spectrum8.compute(w.frame8.data(), w.power8.data(), last_bin_);
  for (int b = 0; b < nb; ++b) {
    const std::vector<float>& weights = mel_weights_[b];
    weighted_sum8(weights.data(), static_cast<int>(weights.size()), w.power8.data() + mel_first_bin_[b] * kLanes,
                  w.mel8.data() + b * kLanes);
  }
  log_floored(w.mel8.data(), w.log_mel8.data(), nb * kLanes);
  const int nc = o.num_ceps;
  for (int l = 0; l < kLanes; ++l) out[l * nc] = std::max(log_energy[l], log_energy_floor_);
  for (int i = 1; i < nc; ++i) {
    float c[kLanes];
    weighted_sum8(dct_.data() + i * nb, nb, w.log_mel8.data(), c);
    for (int l = 0; l < kLanes; ++l) out[l * nc + i] = c[l];
  }
}

void Mfcc::compute_static(const float* samples, int64_t num_samples, int64_t begin, int64_t end,
                          float* ceps) const {
  Work work(*this);
  const int nc = options_.num_ceps;
  const int n = window_length_;
  int64_t t = begin;
  while (t < end) {
    const bool block_fits = t + kLanes <= end && window_start(t) >= 0 && window_start(t + kLanes - 1) + n <= num_samples;
    if (block_fits) {
      compute_block8(samples, t, work, ceps + (t - begin) * nc);
      t += kLanes;
    } else {
      compute_single(samples, num_samples, t, work, ceps + (t - begin) * nc);
      t += 1;
    }
  }
}

void log_floored_for_tests(const float* in, float* out, int n) { log_floored(in, out, n); }

void append_deltas(const float* ceps, int64_t frames, int num_ceps, int window, float* features,
                   int64_t row_stride) {
  float denominator = 0;
  for (int k = 1; k <= window; ++k) denominator += 2.0f * k * k;
  for (int64_t t = 0; t < frames; ++t) {
    float* row = features + t * row_stride;
    for (int i = 0; i < num_ceps; ++i) {
      float sum = 0;
      for (int k = 1; k <= window; ++k) {
        const int64_t ahead = std::min(t + k, frames - 1), behind = std::max<int64_t>(t - k, 0);
        sum += k * (ceps[ahead * num_ceps + i] - ceps[behind * num_ceps + i]);
      }
      row[i] = ceps[t * num_ceps + i];
      row[num_ceps + i] = sum / denominator;
    }
  }
}

std::vector<float> Mfcc::compute(const float* samples, int64_t num_samples, int threads) const {
  std::vector<float> features;
  reserve_in_huge_pages(features, static_cast<size_t>(num_frames(num_samples)) * dim());
  features.resize(static_cast<size_t>(num_frames(num_samples)) * dim());
  compute_into(samples, num_samples, threads, features.data(), dim());
  return features;
}

void Mfcc::compute_into(const float* samples, int64_t num_samples, int threads, float* out,
                        int64_t row_stride) const {
  if (num_samples < window_length_) {
    char msg[200];
    std::snprintf(msg, sizeof msg,
                  "audio is %.1f ms long, shorter than one analysis window (%d samples, %.1f ms)",
                  1000.0 * num_samples / options_.sample_rate, window_length_,
                  1000.0 * window_length_ / options_.sample_rate);
    throw InvalidInput(msg);
  }
  const int64_t frames = num_frames(num_samples);
  const int nc = options_.num_ceps;
  std::vector<float> ceps(static_cast<size_t>(frames) * nc);
  threads = static_cast<int>(std::clamp<int64_t>(threads, 1, std::max<int64_t>(1, frames / 256)));
  if (threads == 1) {
    compute_static(samples, num_samples, 0, frames, ceps.data());
  } else {
    std::vector<std::thread> pool;
    for (int w = 0; w < threads; ++w) {
      const int64_t begin = frames * w / threads, end = frames * (w + 1) / threads;
      pool.emplace_back([=, &ceps] { compute_static(samples, num_samples, begin, end, ceps.data() + begin * nc); });
    }
    for (auto& th : pool) th.join();
  }
  append_deltas(ceps.data(), frames, nc, options_.delta_window, out, row_stride);
}

}  // namespace a2b
