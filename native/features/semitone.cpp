#include "features/semitone.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <thread>

#include "common/error.h"
#include "common/huge_pages.h"
#include "features/fft.h"
#include "features/lanes.h"

namespace a2b {
namespace {

void require(bool ok, const std::string& what) {
  if (!ok) throw InvalidInput("semitone feature option " + what);
}

}  // namespace

double midi_hz(double m) { return 440.0 * std::pow(2.0, (m - 69.0) / 12.0); }

void SemitoneOptions::check() const {
  require(sample_rate >= 8000 && sample_rate <= 192000, "sample_rate must be in [8000, 192000] Hz");
  require(frame_rate > 0 && frame_rate <= 1000, "frame_rate must be in (0, 1000] Hz");
  require(fft_size >= 256 && fft_size <= 65536 && (fft_size & (fft_size - 1)) == 0,
          "fft_size must be a power of two in [256, 65536]");
  require(lowest_midi >= 0 && lowest_midi <= highest_midi, "lowest_midi must be in [0, highest_midi]");
  require(midi_hz(highest_midi + 1) < sample_rate / 2, "highest_midi must lie a semitone under the Nyquist frequency");
  require(input_scale > 0, "input_scale must be > 0");
  require(analysis_every >= 1 && analysis_every <= 4, "analysis_every must be in [1, 4]");
}

std::string SemitoneOptions::to_json() const {
  std::ostringstream s;
  s.precision(17);
  s << "{\"algorithm\": \"semitone-spectrum\", \"sample_rate\": " << sample_rate << ", \"frame_rate\": " << frame_rate
    << ", \"fft_size\": " << fft_size << ", \"window_type\": \"hann-periodic\", \"lowest_midi\": " << lowest_midi
    << ", \"highest_midi\": " << highest_midi << ", \"input_scale\": " << input_scale
    << ", \"analysis_every\": " << analysis_every << ", \"between\": \"linear\""
    << ", \"relative\": " << (relative ? "true" : "false")
    << ", \"remove_dc_offset\": true, \"edges\": \"mirrored\", \"frame_centre\": \"t / frame_rate\""
    << ", \"order\": \"ln(1+band power) per semitone lowest..highest, onset flux, loudness\"}";
  return s.str();
}

SemitoneOptions SemitoneOptions::for_instrument(const std::string& instrument) {
  SemitoneOptions o;
  if (instrument == "violin") o.lowest_midi = 55, o.highest_midi = 100;
  return o;
}

SemitoneSpectrum::SemitoneSpectrum(const SemitoneOptions& options) : options_(options) {
  options_.check();
  const int n = options_.fft_size, nb = options_.num_bands();
  window_.resize(n);
  for (int i = 0; i < n; ++i) window_[i] = static_cast<float>(0.5 - 0.5 * std::cos(2 * M_PI * i / n));
  const double bin_hz = options_.sample_rate / n;
  first_bin_.resize(nb), weights_.resize(nb);
  for (int b = 0; b < nb; ++b) {
    const int m = options_.lowest_midi + b;
    const double centre = midi_hz(m);
    const double left = std::max(centre - midi_hz(m - 1), bin_hz), right = std::max(midi_hz(m + 1) - centre, bin_hz);
    const int first = std::max(0, static_cast<int>(std::floor((centre - left) / bin_hz)) + 1);
    const int last = std::min(n / 2, static_cast<int>(std::ceil((centre + right) / bin_hz)) - 1);
    std::vector<double> w;
    for (int k = first; k <= last; ++k) {
      const double f = k * bin_hz;
      w.push_back(f < centre ? 1 - (centre - f) / left : 1 - (f - centre) / right);
    }
    double sum = 0;
    for (double v : w) sum += v;
    first_bin_[b] = first;
    for (double v : w) weights_[b].push_back(static_cast<float>(v / sum));
    last_bin_ = std::max(last_bin_, last);
  }
}

int64_t SemitoneSpectrum::num_frames(int64_t num_samples) const {
  const double frames = std::ceil(num_samples * options_.frame_rate / options_.sample_rate - 1e-9);
  return std::max<int64_t>(static_cast<int64_t>(frames), 0);
}

int64_t SemitoneSpectrum::window_start(int64_t t) const {
  return static_cast<int64_t>(std::floor(static_cast<double>(t) * hop() - 0.5 * (options_.fft_size - 1) + 0.5));
}

void SemitoneSpectrum::compute_bands(const float* samples, int64_t num_samples, int64_t begin, int64_t end,
                                     float* rows, int64_t row_stride) const {
  const int step = options_.analysis_every;
  const int n = options_.fft_size, nb = options_.num_bands();
  const float scale = static_cast<float>(options_.input_scale), inv_n = 1.0f / n;
  PowerSpectrum8 spectrum(n);
  std::vector<float> frames(size_t(n) * kLanes), power(size_t(last_bin_ + 1) * kLanes);  // [index][lane]
  std::vector<float> band(size_t(nb + 1) * kLanes), log_band(size_t(nb + 1) * kLanes);  // [band][lane], + loudness
  for (int64_t t0 = begin; t0 < end; t0 += kLanes) {
    int64_t start[kLanes];
    bool inside = true;
    for (int l = 0; l < kLanes; ++l) {
      start[l] = window_start(step * std::min<int64_t>(t0 + l, end - 1));  // a short last block repeats its last frame
      inside = inside && start[l] >= 0 && start[l] + n <= num_samples;
    }
    double sum[kLanes], sum_squares[kLanes];
    if (inside) {
      load_frames8(samples, start, nullptr, nullptr, scale, n, frames.data(), sum, sum_squares);
    } else {  // mirror: x[−1−i] = x[i], x[N+i] = x[N−1−i]
      for (int l = 0; l < kLanes; ++l) {
        sum[l] = 0;
        for (int i = 0; i < n; ++i) {
          int64_t s = start[l] + i;
          if (s < 0) s = -s - 1;
          if (s >= num_samples) s = 2 * num_samples - 1 - s;
          frames[size_t(i) * kLanes + l] = samples[s] * scale;
          sum[l] += frames[size_t(i) * kLanes + l];
        }
      }
    }
    float mean[kLanes];
    for (int l = 0; l < kLanes; ++l) mean[l] = static_cast<float>(sum[l] / n);
    remove_mean_and_window8(frames.data(), mean, window_.data(), n);
    spectrum.compute(frames.data(), power.data(), last_bin_);
    float total[kLanes] = {0};
    for (int b = 0; b < nb; ++b) {
      float* e = band.data() + size_t(b) * kLanes;
      weighted_sum8(weights_[b].data(), static_cast<int>(weights_[b].size()),
                    power.data() + size_t(first_bin_[b]) * kLanes, e);
      for (int l = 0; l < kLanes; ++l) total[l] += e[l] * inv_n, e[l] = 1 + e[l] * inv_n;
    }
    for (int l = 0; l < kLanes; ++l) band[size_t(nb) * kLanes + l] = 1 + total[l] / nb;
    log_floored(band.data(), log_band.data(), (nb + 1) * kLanes);  // ln(1 + e): the argument is ≥ 1
    for (int l = 0; l < kLanes && t0 + l < end; ++l) {
      float* row = rows + step * (t0 + l) * row_stride;
      for (int b = 0; b < nb; ++b) row[b] = log_band[size_t(b) * kLanes + l];
      row[nb + 1] = log_band[size_t(nb) * kLanes + l];
    }
  }
}

std::vector<float> SemitoneSpectrum::compute(const float* samples, int64_t num_samples, int threads) const {
  std::vector<float> rows;  // 20 MB for 10 minutes of the piano's set
  reserve_in_huge_pages(rows, static_cast<size_t>(num_frames(num_samples)) * options_.dim());
  rows.resize(static_cast<size_t>(num_frames(num_samples)) * options_.dim());
  compute_into(samples, num_samples, threads, rows.data(), options_.dim());
  return rows;
}

void SemitoneSpectrum::compute_into(const float* samples, int64_t num_samples, int threads, float* out,
                                    int64_t row_stride) const {
  const int n = options_.fft_size, nb = options_.num_bands(), dim = options_.dim();
  if (num_samples < n) {
    char msg[200];
    std::snprintf(msg, sizeof msg, "audio is %.1f ms long, shorter than one analysis window (%d samples, %.1f ms)",
                  1000.0 * num_samples / options_.sample_rate, n, 1000.0 * n / options_.sample_rate);
    throw InvalidInput(msg);
  }
  const int64_t frames = num_frames(num_samples), step = options_.analysis_every;
  const int64_t analysed = (frames + step - 1) / step;  // frames 0, step, 2 step, …
  threads = static_cast<int>(std::clamp<int64_t>(threads, 1, std::max<int64_t>(1, analysed / 256)));
  std::vector<std::thread> pool;
  for (int w = 1; w < threads; ++w) {
    const int64_t begin = analysed * w / threads, end = analysed * (w + 1) / threads;
    pool.emplace_back([=] { compute_bands(samples, num_samples, begin, end, out, row_stride); });
  }
  compute_bands(samples, num_samples, 0, analysed / threads, out, row_stride);
  for (auto& th : pool) th.join();
  // The frames between analysed ones: linear interpolation (the last ones hold the last analysed frame).
  for (int64_t t = 0; t < frames; ++t) {
    const int64_t a = t / step * step, b = a + step;
    if (t == a) continue;
    const float u = b < frames ? float(t - a) / step : 0.f;
    const float* ra = out + a * row_stride;
    const float* rb = out + (b < frames ? b : a) * row_stride;
    float* row = out + t * row_stride;
    for (int j = 0; j < dim; ++j) row[j] = ra[j] + u * (rb[j] - ra[j]);
  }
  // Onset strength: the rise of the log band powers since the previous frame
  // (the rises vectorised, their sum in order).
  std::vector<float> rises(nb);
  for (int64_t t = 0; t < frames; ++t) {
    float* row = out + t * row_stride;
    double rise = 0;
    if (t > 0) {
      positive_rise(row - row_stride, row, nb, rises.data());
      for (int b = 0; b < nb; ++b) rise += rises[b];
    }
    row[nb] = static_cast<float>(rise / nb);
  }
  if (options_.relative)  // after the flux, which reads the absolute bands
    for (int64_t t = 0; t < frames; ++t)
      for (int b = 0; b < nb; ++b) out[t * row_stride + b] -= out[t * row_stride + nb + 1];
}

}  // namespace a2b
