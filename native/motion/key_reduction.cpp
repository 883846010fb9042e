// Key reduction (see key_reduction.h): Ramer–Douglas–Peucker over time with
// linear or cubic Hermite segments.
#include "motion/key_reduction.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "common/error.h"

namespace a2b::motion {
namespace {

// A component is constant when it never strays further than this from its
// first value: float32 rounding of an unmoving channel, nothing more.
constexpr double kConstant = 1e-6;

void check(const KeyReductionOptions& o, int64_t F, int n, size_t size) {
  if (!(o.tolerance_degrees >= 0 && o.tolerance_degrees <= 90))
    throw InvalidInput("key reduction: tolerance must be in [0, 90] degrees, got " + std::to_string(o.tolerance_degrees));
  if (!(o.tolerance_distance >= 0) || !std::isfinite(o.tolerance_distance))
    throw InvalidInput("key reduction: distance tolerance must be ≥ 0, got " + std::to_string(o.tolerance_distance));
  if (o.step < 1 || o.step > 8)
    throw InvalidInput("key reduction: keys on every " + std::to_string(o.step) + " frames; expected 1 (ones) … 8");
  if (F < 1 || n < 1 || size != static_cast<size_t>(F) * static_cast<size_t>(n))
    throw InvalidInput("key reduction: " + std::to_string(size) + " values for " + std::to_string(F) + " frames × " +
                       std::to_string(n) + " components");
}

// The curve's slope (per frame index) at every frame: central differences, one-sided at the ends.
std::vector<double> slopes_of(const std::vector<double>& v, int64_t F, int n) {
  std::vector<double> m(v.size(), 0.0);
  if (F < 2) return m;
  for (int64_t i = 0; i < F; ++i) {
    const int64_t lo = std::max<int64_t>(i - 1, 0), hi = std::min<int64_t>(i + 1, F - 1);
    for (int c = 0; c < n; ++c) m[i * n + c] = (v[hi * n + c] - v[lo * n + c]) / double(hi - lo);
  }
  return m;
}

// How the keys interpolate between kept keys: per component (linear or cubic
// Hermite), or spherically (linear rotations in glTF).
enum class Interpolation { linear, hermite, slerp };

// Slerp from a to b at s (glTF 2.0, Appendix "Interpolation"): the shorter arc
// between the normalised ends.
void slerp(const double* a, const double* b, double s, double* out) {
  double dot = 0, na = 0, nb = 0;
  for (int c = 0; c < 4; ++c) dot += a[c] * b[c], na += a[c] * a[c], nb += b[c] * b[c];
  na = std::sqrt(na), nb = std::sqrt(nb);
  const double cosine = dot / (na * nb), sign = cosine < 0 ? -1.0 : 1.0;
  const double angle = std::acos(std::min(1.0, std::abs(cosine)));
  double wa = 1 - s, wb = s;  // nearly equal ends: the chord is the arc
  if (angle > 1e-9) wa = std::sin((1 - s) * angle) / std::sin(angle), wb = std::sin(s * angle) / std::sin(angle);
  for (int c = 0; c < 4; ++c) out[c] = wa * a[c] / na + sign * wb * b[c] / nb;
}

// The value the key interpolation gives at frame index i between kept keys a < b.
void interpolate(const std::vector<double>& v, const std::vector<double>& m, int n, Interpolation how, int64_t a,
                 int64_t b, int64_t i, double* out) {
  const double s = double(i - a) / double(b - a), d = double(b - a);
  if (how == Interpolation::slerp) return slerp(&v[a * n], &v[b * n], s, out);
  for (int c = 0; c < n; ++c) {
    const double va = v[a * n + c], vb = v[b * n + c];
    if (how == Interpolation::linear) {
      out[c] = va + s * (vb - va);
      continue;
    }
    const double s2 = s * s, s3 = s2 * s;  // cubic Hermite basis
    out[c] = (2 * s3 - 3 * s2 + 1) * va + (s3 - 2 * s2 + s) * d * m[a * n + c] + (-2 * s3 + 3 * s2) * vb +
             (s3 - s2) * d * m[b * n + c];
  }
}

// How far an interpolated value strays from the baked one, as a score that
// grows with the deviation and is cheap per frame (no acos, no sqrt), with
// the tolerance as a score and the score back in degrees or distance.
struct Deviation {
  virtual double score(const double* baked, const double* interpolated) const = 0;
  virtual double score_of(double tolerance) const = 0;
  virtual double in_units(double score) const = 0;
  virtual ~Deviation() = default;
};

// 1 − cos(θ/2), θ the turn between the two (normalised) orientations.
struct TurnDeviation final : Deviation {
  double score(const double* baked, const double* got) const override {
    double dot = 0, nb = 0, ng = 0;
    for (int c = 0; c < 4; ++c) dot += baked[c] * got[c], nb += baked[c] * baked[c], ng += got[c] * got[c];
    return 1.0 - std::min(1.0, std::abs(dot) / std::sqrt(nb * ng));
  }
  double score_of(double degrees) const override { return 1.0 - std::cos(degrees * M_PI / 360.0); }
  double in_units(double score) const override { return 2.0 * std::acos(1.0 - score) * 180.0 / M_PI; }
};

// The squared distance.
struct DistanceDeviation final : Deviation {
  explicit DistanceDeviation(int n) : n(n) {}
  double score(const double* baked, const double* got) const override {
    double d2 = 0;
    for (int c = 0; c < n; ++c) d2 += (baked[c] - got[c]) * (baked[c] - got[c]);
    return d2;
  }
  double score_of(double distance) const override { return distance * distance; }
  double in_units(double score) const override { return std::sqrt(score); }
  int n;
};

ReducedKeys reduce(const std::vector<double>& v, int64_t F, int n, const KeyReductionOptions& o, Interpolation how,
                   double tolerance_in_units, const Deviation& deviation) {
  const double tolerance = deviation.score_of(tolerance_in_units);
  for (double x : v)
    if (!std::isfinite(x)) throw InvalidInput("key reduction: the channel holds a non-finite value");
  const std::vector<double> m = o.bezier ? slopes_of(v, F, n) : std::vector<double>(v.size(), 0.0);
  // The frames that may hold a key: every step-th from the first, and the last.
  auto allowed_between = [&](int64_t a, int64_t b, int64_t near) -> int64_t {
    int64_t best = -1;
    for (int64_t k = (a / o.step + 1) * o.step; k < b; k += o.step)
      if (best < 0 || std::llabs(k - near) < std::llabs(best - near)) best = k;
    return best;
  };
  std::vector<double> at(n);
  auto worst_in = [&](int64_t a, int64_t b) {
    std::pair<double, int64_t> worst{0.0, -1};
    for (int64_t i = a + 1; i < b; ++i) {
      interpolate(v, m, n, how, a, b, i, at.data());
      const double e = deviation.score(&v[i * n], at.data());
      if (e > worst.first) worst = {e, i};
    }
    return worst;
  };

  std::vector<int64_t> keys = {0};
  if (F > 1) keys.push_back(F - 1);
  std::vector<std::pair<int64_t, int64_t>> spans;
  if (F > 2) spans.push_back({0, F - 1});
  while (!spans.empty()) {
    const auto [a, b] = spans.back();
    spans.pop_back();
    const auto [error, where] = worst_in(a, b);
    if (error <= tolerance) continue;
    const int64_t k = allowed_between(a, b, where);
    if (k < 0) continue;  // on twos, no frame between a and b may hold a key
    keys.push_back(k);
    spans.push_back({a, k});
    spans.push_back({k, b});
  }
  std::sort(keys.begin(), keys.end());

  ReducedKeys r;
  r.keys = keys;
  for (int64_t k : keys)
    for (int c = 0; c < n; ++c) r.slopes.push_back(m[k * n + c]);
  double worst = 0;
  for (size_t j = 0; j + 1 < keys.size(); ++j) worst = std::max(worst, worst_in(keys[j], keys[j + 1]).first);
  r.max_deviation = deviation.in_units(worst);
  r.constant.assign(n, false);
  if (o.drop_constant)
    for (int c = 0; c < n; ++c) {
      double spread = 0;
      for (int64_t i = 0; i < F; ++i) spread = std::max(spread, std::abs(v[i * n + c] - v[c]));
      r.constant[c] = spread <= kConstant;
    }
  return r;
}

}  // namespace

ReducedKeys reduce_rotation_keys(const std::vector<double>& q, int64_t F, const KeyReductionOptions& options) {
  check(options, F, 4, q.size());
  const Interpolation how = options.bezier      ? Interpolation::hermite
                            : options.spherical ? Interpolation::slerp
                                                : Interpolation::linear;
  return reduce(q, F, 4, options, how, options.tolerance_degrees, TurnDeviation());
}

ReducedKeys reduce_vector_keys(const std::vector<double>& v, int64_t F, int n, const KeyReductionOptions& options) {
  check(options, F, n, v.size());
  const Interpolation how = options.bezier ? Interpolation::hermite : Interpolation::linear;
  return reduce(v, F, n, options, how, options.tolerance_distance, DistanceDeviation(n));
}

}  // namespace a2b::motion
