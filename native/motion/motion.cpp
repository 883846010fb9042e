// Smoothing and resampling of the keypoint stream (see motion.h).
#include "motion/motion.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "common/error.h"

namespace a2b::motion {

bool missing(float x, float y) { return !std::isfinite(x) || !std::isfinite(y) || (x == 0.0f && y == 0.0f); }

namespace {

struct Biquad {
  double b0, b1, b2, a1, a2;
};

// 2nd-order Butterworth low-pass by the bilinear transform with pre-warping.
Biquad butterworth(double fc, double fs) {
  const double k = std::tan(M_PI * fc / fs);
  const double q = std::sqrt(0.5);  // 1/√2: Butterworth
  const double norm = 1.0 / (1.0 + k / q + k * k);
  Biquad c;
  c.b0 = k * k * norm;
  c.b1 = 2 * c.b0;
  c.b2 = c.b0;
  c.a1 = 2 * (k * k - 1) * norm;
  c.a2 = (1 - k / q + k * k) * norm;
  return c;
}

// Runs the biquad over x in place, starting from the steady state of x[0]
// (so a constant gives no transient).
void run(const Biquad& c, std::vector<double>& x) {
  if (x.empty()) return;
  // Transposed direct form II; steady state for a constant input v: y = v,
  // z1 = v(1 − b0), z2 = v(b2 − a2).
  const double v = x[0];
  double z1 = v * (1 - c.b0), z2 = v * (c.b2 - c.a2);
  for (double& s : x) {
    const double in = s;
    const double out = c.b0 * in + z1;
    z1 = c.b1 * in - c.a1 * out + z2;
    z2 = c.b2 * in - c.a2 * out;
    s = out;
  }
}

void filtfilt(const Biquad& c, const float* in, int64_t n, int64_t stride, float* out, int64_t pad_len) {
  const int64_t pad = std::min<int64_t>(pad_len, n - 1);
  std::vector<double> x(static_cast<size_t>(n + 2 * pad));
  const double first = in[0], last = in[(n - 1) * stride];
  for (int64_t i = 0; i < pad; ++i) x[i] = 2 * first - in[(pad - i) * stride];
  for (int64_t i = 0; i < n; ++i) x[pad + i] = in[i * stride];
  for (int64_t i = 0; i < pad; ++i) x[pad + n + i] = 2 * last - in[(n - 2 - i) * stride];
  run(c, x);
  std::reverse(x.begin(), x.end());
  run(c, x);
  std::reverse(x.begin(), x.end());
  for (int64_t i = 0; i < n; ++i) out[i] = static_cast<float>(x[pad + i]);  // contiguous
}

}  // namespace

namespace {

// filtfilt of up to kLanes coordinates that are present over the whole stream
// at once: the padded signals time-major in `buf` (the lanes side by side, so
// the biquad's inner loop runs across lanes and vectorises), forward then
// backward in place. The same arithmetic as filtfilt() above, lane by lane.
constexpr int kLanes = 8;

void filtfilt_lanes(const Biquad& c, float* points, int64_t T, int dim, const int* cols, int lanes, int64_t pad_len,
                    std::vector<double>& buf) {
  const int64_t pad = std::min<int64_t>(pad_len, T - 1), N = T + 2 * pad;
  buf.assign(static_cast<size_t>(N * kLanes), 0.0);
  // Row by row (each row of `points` is read once for all lanes).
  for (int64_t i = 0; i < T; ++i) {
    const float* row = points + i * dim;
    double* b = buf.data() + (pad + i) * kLanes;
    for (int l = 0; l < lanes; ++l) b[l] = row[cols[l]];
  }
  for (int64_t i = 0; i < pad; ++i)  // odd reflection about the ends
    for (int l = 0; l < lanes; ++l) {
      buf[i * kLanes + l] = 2 * buf[pad * kLanes + l] - buf[(2 * pad - i) * kLanes + l];
      buf[(pad + T + i) * kLanes + l] = 2 * buf[(pad + T - 1) * kLanes + l] - buf[(pad + T - 2 - i) * kLanes + l];
    }
  double z1[kLanes], z2[kLanes];
  auto start = [&](const double* v) {
    for (int l = 0; l < kLanes; ++l) z1[l] = v[l] * (1 - c.b0), z2[l] = v[l] * (c.b2 - c.a2);
  };
  auto step = [&](double* x) {
    for (int l = 0; l < kLanes; ++l) {
      const double in = x[l], out = c.b0 * in + z1[l];
      z1[l] = c.b1 * in - c.a1 * out + z2[l];
      z2[l] = c.b2 * in - c.a2 * out;
      x[l] = out;
    }
  };
  start(buf.data());
  for (int64_t i = 0; i < N; ++i) step(buf.data() + i * kLanes);
  start(buf.data() + (N - 1) * kLanes);
  for (int64_t i = N - 1; i >= 0; --i) step(buf.data() + i * kLanes);
  for (int64_t i = 0; i < T; ++i) {
    float* row = points + i * dim;
    const double* b = buf.data() + (pad + i) * kLanes;
    for (int l = 0; l < lanes; ++l) row[cols[l]] = static_cast<float>(b[l]);
  }
}

}  // namespace

void smooth(std::vector<float>& points, int64_t T, int dim, const SmoothingOptions& options) {
  if (options.cutoff_hz <= 0 || T < 3) return;
  if (!(options.cutoff_hz < 0.45 * options.rate))
    throw InvalidInput("smoothing cut-off " + std::to_string(options.cutoff_hz) + " Hz must be below " +
                       std::to_string(0.45 * options.rate) + " Hz (0.45 × the stream rate)");
  if (static_cast<int64_t>(points.size()) != T * dim) throw InvalidInput("smooth: points must hold T × dim values");
  const Biquad c = butterworth(options.cutoff_hz, options.rate);
  const int64_t pad = static_cast<int64_t>(std::ceil(3 * options.rate / options.cutoff_hz));
  // Keypoints present in every step go through the lane-parallel path; the
  // others are filtered run by run.
  std::vector<char> whole(static_cast<size_t>(dim / 2), 1);
  for (int64_t t = 0; t < T; ++t) {
    const float* row = points.data() + t * dim;
    for (int p = 0; p + 1 < dim; p += 2)
      if (missing(row[p], row[p + 1])) whole[p / 2] = 0;
  }
  std::vector<int> cols;
  for (int p = 0; p + 1 < dim; p += 2)
    if (whole[p / 2]) cols.push_back(p), cols.push_back(p + 1);
  std::vector<double> buf;
  for (size_t i = 0; i < cols.size(); i += kLanes)
    filtfilt_lanes(c, points.data(), T, dim, cols.data() + i, static_cast<int>(std::min<size_t>(kLanes, cols.size() - i)),
                   pad, buf);
  std::vector<float> tmp;
  for (int p = 0; p + 1 < dim; p += 2) {
    if (whole[p / 2]) continue;
    int64_t t = 0;
    while (t < T) {
      while (t < T && missing(points[t * dim + p], points[t * dim + p + 1])) ++t;
      const int64_t start = t;
      while (t < T && !missing(points[t * dim + p], points[t * dim + p + 1])) ++t;
      const int64_t n = t - start;
      if (n < 3) continue;
      for (int q = p; q <= p + 1; ++q) {
        tmp.resize(static_cast<size_t>(n));
        filtfilt(c, points.data() + start * dim + q, n, dim, tmp.data(), pad);
        for (int64_t i = 0; i < n; ++i) points[(start + i) * dim + q] = tmp[i];
      }
    }
  }
}

FrameRate scene_frame_rate(double fps) {
  if (!(fps > 0 && std::isfinite(fps))) throw InvalidInput("frame rate " + std::to_string(fps) + " is not positive");
  for (int n : {24, 30, 48, 60, 120}) {
    const double ntsc = n * 1000.0 / 1001.0;
    if (std::fabs(fps - ntsc) < 0.006) return {n * 1000, 1001};
  }
  if (std::fabs(fps - std::round(fps)) < 1e-9) return {static_cast<int64_t>(std::llround(fps)), 1};
  return {static_cast<int64_t>(std::llround(fps * 1000)), 1000};
}

FrameRate frame_rate(double fps) {
  if (!(fps >= 23.975 && fps <= 120.0))
    throw InvalidInput("--fps " + std::to_string(fps) + " is outside [23.976, 120]");
  return scene_frame_rate(fps);
}

int64_t frame_count(int64_t samples, int64_t sample_rate, const FrameRate& fps) {
  if (samples <= 0 || sample_rate <= 0) return 0;
  // The smallest n with n·den·sample_rate ≥ samples·num; below 2⁶³ for any
  // recording a2b reads (samples < 2³⁶, num ≤ 120 000, den·rate ≤ 1001·768 000).
  const int64_t per_frame = fps.den * sample_rate;
  return (samples * fps.num + per_frame - 1) / per_frame;
}

std::vector<double> frame_times(int64_t count, const FrameRate& fps) {
  std::vector<double> times(static_cast<size_t>(std::max<int64_t>(count, 0)));
  for (int64_t k = 0; k < count; ++k) times[k] = fps.time(k);
  return times;
}

namespace {

// The steps either side of `time` in a stream of T steps at `rate` Hz and the
// weight of the later one, w in [0, 1); before 0 or after the last step, the
// end step (w = 0).
struct Neighbours {
  int64_t i, j;
  double w;
};
Neighbours neighbours(double time, int64_t T, double rate) {
  const double s = std::clamp(time * rate, 0.0, double(T - 1));
  const int64_t i = std::min<int64_t>(static_cast<int64_t>(std::floor(s)), T - 1);
  return {i, std::min<int64_t>(i + 1, T - 1), s - double(i)};
}

}  // namespace

std::vector<float> resample(const std::vector<float>& points, int64_t T, int dim, const std::vector<double>& times,
                            double rate) {
  std::vector<float> out(times.size() * static_cast<size_t>(dim));
  if (T < 1) throw InvalidInput("resample: the stream has no step");
  for (size_t f = 0; f < times.size(); ++f) {
    const auto [i, j, w] = neighbours(times[f], T, rate);
    const float* a = points.data() + i * dim;
    const float* b = points.data() + j * dim;
    float* o = out.data() + f * dim;
    for (int p = 0; p + 1 < dim; p += 2) {
      if (missing(a[p], a[p + 1]) || (w > 0 && missing(b[p], b[p + 1]))) {
        o[p] = o[p + 1] = NAN;
        continue;
      }
      o[p] = static_cast<float>(a[p] + w * (b[p] - a[p]));
      o[p + 1] = static_cast<float>(a[p + 1] + w * (b[p + 1] - a[p + 1]));
    }
  }
  return out;
}

std::vector<double> resample_series(const std::vector<float>& values, const std::vector<double>& times, double rate) {
  const int64_t T = static_cast<int64_t>(values.size());
  if (T < 1) throw InvalidInput("resample: the series has no step");
  std::vector<double> out(times.size());
  for (size_t f = 0; f < times.size(); ++f) {
    const auto [i, j, w] = neighbours(times[f], T, rate);
    out[f] = values[i] + w * (values[j] - values[i]);
  }
  return out;
}

}  // namespace a2b::motion
