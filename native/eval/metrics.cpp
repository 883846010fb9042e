#include "eval/metrics.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "synth/performer.h"

namespace a2b::eval {

namespace {

constexpr int kFingertips[5] = {4, 8, 12, 16, 20};  // of a 21-point hand

double x_of(const float* k, int64_t t, int point) { return k[t * 100 + 2 * point]; }
double y_of(const float* k, int64_t t, int point) { return k[t * 100 + 2 * point + 1]; }

double angle_distance(double a, double b) { return std::abs(std::remainder(a - b, 2 * M_PI)); }

}  // namespace

const char* part_name(Part part) {
  switch (part) {
    case Part::all: return "all 50 points";
    case Part::body: return "body (8 points)";
    case Part::right_hand: return "right hand (21)";
    case Part::left_hand: return "left hand (21)";
    case Part::fingers: return "fingers (40: both hands but the wrists)";
    case Part::hand_wrists: return "where the hands are: their wrists (2)";
    case Part::finger_shapes: return "the hands' shapes: the fingers from their wrist (40)";
  }
  return "";
}

std::vector<int> points_of(Part part) {
  std::vector<int> out;
  auto range = [&](int a, int b) {
    for (int i = a; i < b; ++i) out.push_back(i);
  };
  switch (part) {
    case Part::all: range(0, 50); break;
    case Part::body: range(0, 8); break;
    case Part::right_hand: range(kRightHandBase, kRightHandBase + 21); break;
    case Part::left_hand: range(kLeftHandBase, kLeftHandBase + 21); break;
    case Part::fingers:
    case Part::finger_shapes: range(kRightHandBase + 1, kRightHandBase + 21), range(kLeftHandBase + 1, kLeftHandBase + 21); break;
    case Part::hand_wrists: out = {kRightHandBase, kLeftHandBase}; break;
  }
  return out;
}

double part_error(const float* p, const float* g, int64_t T, Part part) {
  const std::vector<int> points = points_of(part);
  // For the shapes, each point from its own hand's wrist point.
  auto origin = [&](int i) { return part != Part::finger_shapes ? -1 : i < kLeftHandBase ? kRightHandBase : kLeftHandBase; };
  double sum = 0;
  for (int64_t t = 0; t < T; ++t) {
    double e = 0;
    for (int i : points)
      for (int c = 0; c < 2; ++c) {
        double d = double(p[t * 100 + 2 * i + c]) - g[t * 100 + 2 * i + c];
        if (const int o = origin(i); o >= 0) d -= double(p[t * 100 + 2 * o + c]) - g[t * 100 + 2 * o + c];
        e += d * d;
      }
    sum += std::sqrt(e / (2.0 * points.size()));
  }
  return T ? sum / T : 0;
}

std::vector<float> own_mean_pose(const float* g, int64_t T) {
  std::vector<double> mean(100, 0.0);
  for (int64_t t = 0; t < T; ++t)
    for (int j = 0; j < 100; ++j) mean[j] += g[t * 100 + j];
  std::vector<float> out(size_t(T) * 100);
  for (int64_t t = 0; t < T; ++t)
    for (int j = 0; j < 100; ++j) out[t * 100 + j] = static_cast<float>(mean[j] / T);
  return out;
}

double correlation(const std::vector<double>& a, const std::vector<double>& b) {
  const size_t n = std::min(a.size(), b.size());
  if (n < 2) return 0;
  const double ma = std::accumulate(a.begin(), a.begin() + n, 0.0) / n, mb = std::accumulate(b.begin(), b.begin() + n, 0.0) / n;
  double ab = 0, aa = 0, bb = 0;
  for (size_t i = 0; i < n; ++i) ab += (a[i] - ma) * (b[i] - mb), aa += (a[i] - ma) * (a[i] - ma), bb += (b[i] - mb) * (b[i] - mb);
  // A series that does not vary (to float rounding) correlates with nothing.
  if (aa <= 1e-9 * n || bb <= 1e-9 * n) return 0;
  return ab / std::sqrt(aa * bb);
}

double planar_correlation(const std::vector<double>& ax, const std::vector<double>& ay, const std::vector<double>& bx,
                          const std::vector<double>& by) {
  const size_t n = ax.size();
  if (n < 2) return 0;
  auto mean = [n](const std::vector<double>& v) { return std::accumulate(v.begin(), v.end(), 0.0) / n; };
  const double ax0 = mean(ax), ay0 = mean(ay), bx0 = mean(bx), by0 = mean(by);
  double ab = 0, aa = 0, bb = 0;
  for (size_t i = 0; i < n; ++i) {
    const double dax = ax[i] - ax0, day = ay[i] - ay0, dbx = bx[i] - bx0, dby = by[i] - by0;
    ab += dax * dbx + day * dby, aa += dax * dax + day * day, bb += dbx * dbx + dby * dby;
  }
  if (aa <= 1e-9 * n || bb <= 1e-9 * n) return 0;
  return ab / std::sqrt(aa * bb);
}

Tracking wrist_tracking(const float* p, const float* g, int64_t T, int point) {
  std::vector<double> px(T), py(T), gx(T), gy(T);
  for (int64_t t = 0; t < T; ++t) px[t] = x_of(p, t, point), py[t] = y_of(p, t, point), gx[t] = x_of(g, t, point), gy[t] = y_of(g, t, point);
  Tracking r;
  r.x = correlation(px, gx), r.y = correlation(py, gy), r.mean = (r.x + r.y) / 2;
  r.planar = planar_correlation(px, py, gx, gy);
  return r;
}

double mean_jerk(const float* k, int64_t T) {
  if (T < 4) return 0;
  double sum = 0;
  for (int64_t t = 3; t < T; ++t)
    for (int j = 0; j < 100; ++j)
      sum += std::abs(double(k[t * 100 + j]) - 3.0 * k[(t - 1) * 100 + j] + 3.0 * k[(t - 2) * 100 + j] - k[(t - 3) * 100 + j]);
  return sum / (double(T - 3) * 100);
}

double jerk_ratio(const float* p, const float* g, int64_t T) {
  const double jg = mean_jerk(g, T);
  return jg > 0 ? mean_jerk(p, T) / jg : NAN;
}

F1 match_events(const std::vector<int>& truth, const std::vector<int>& pred, int tolerance) {
  struct Pair {
    int d;
    size_t a, b;
  };
  std::vector<Pair> pairs;
  for (size_t a = 0; a < truth.size(); ++a)
    for (size_t b = 0; b < pred.size(); ++b)
      if (std::abs(truth[a] - pred[b]) <= tolerance) pairs.push_back({std::abs(truth[a] - pred[b]), a, b});
  std::stable_sort(pairs.begin(), pairs.end(), [](const Pair& x, const Pair& y) { return x.d < y.d; });
  std::vector<char> used_a(truth.size()), used_b(pred.size());
  F1 r;
  r.truth = static_cast<int>(truth.size()), r.predicted = static_cast<int>(pred.size());
  for (const Pair& q : pairs)
    if (!used_a[q.a] && !used_b[q.b]) used_a[q.a] = used_b[q.b] = 1, ++r.matched;
  r.precision = r.predicted ? double(r.matched) / r.predicted : 0;
  r.recall = r.truth ? double(r.matched) / r.truth : 0;
  r.f1 = r.matched ? 2 * r.precision * r.recall / (r.precision + r.recall) : 0;
  return r;
}

Axis principal_axis(const float* g, int64_t T, int point) {
  double mx = 0, my = 0;
  for (int64_t t = 0; t < T; ++t) mx += x_of(g, t, point) / T, my += y_of(g, t, point) / T;
  double sxx = 0, sxy = 0, syy = 0;
  for (int64_t t = 0; t < T; ++t) {
    const double dx = x_of(g, t, point) - mx, dy = y_of(g, t, point) - my;
    sxx += dx * dx, sxy += dx * dy, syy += dy * dy;
  }
  const double theta = 0.5 * std::atan2(2 * sxy, sxx - syy);  // the covariance's major axis
  return {std::cos(theta), std::sin(theta)};
}

std::vector<double> along(const float* k, int64_t T, int point, Axis a) {
  std::vector<double> out(T);
  for (int64_t t = 0; t < T; ++t) out[t] = a.x * x_of(k, t, point) + a.y * y_of(k, t, point);
  return out;
}

std::vector<float> without_bow_direction(const float* g, int64_t T) {
  std::vector<float> out(g, g + T * 100);
  if (T == 0) return out;
  const Axis bow = principal_axis(g, T, kRightWrist);
  const std::vector<double> a = along(g, T, kRightWrist, bow);
  const double mean = std::accumulate(a.begin(), a.end(), 0.0) / T;
  std::vector<int> arm = {kRightWrist};
  for (int i = 0; i < 21; ++i) arm.push_back(kRightHandBase + i);
  for (int64_t t = 0; t < T; ++t)
    for (int point : arm) {
      out[t * 100 + 2 * point] -= static_cast<float>((a[t] - mean) * bow.x);
      out[t * 100 + 2 * point + 1] -= static_cast<float>((a[t] - mean) * bow.y);
    }
  return out;
}

std::vector<float> with_planned_bow(const float* k, int64_t T, const std::vector<float>& planned) {
  std::vector<float> out(k, k + T * 100);
  if (T == 0 || planned.empty()) return out;
  const double angle = synth::violin_bow_image_angle(1.5);  // the middle strings: 25.5°
  const Axis bow{-std::cos(angle), std::sin(angle)};
  const std::vector<double> a = along(k, T, kRightWrist, bow);
  const int64_t n = std::min<int64_t>(T, planned.size());
  const double model_mean = std::accumulate(a.begin(), a.end(), 0.0) / T;
  const double plan_mean = std::accumulate(planned.begin(), planned.begin() + n, 0.0) / n;
  std::vector<int> arm = {kRightWrist};
  for (int i = 0; i < 21; ++i) arm.push_back(kRightHandBase + i);
  for (int64_t t = 0; t < T; ++t) {
    const double s = planned[std::min(t, n - 1)];
    const double shift = (s - plan_mean) * synth::kViolinBowPx - (a[t] - model_mean);
    for (int point : arm) {
      out[t * 100 + 2 * point] += static_cast<float>(shift * bow.x);
      out[t * 100 + 2 * point + 1] += static_cast<float>(shift * bow.y);
    }
  }
  return out;
}

std::vector<int> direction_changes(const std::vector<double>& pos, double deadband) {
  std::vector<int> out;
  int dir = 0;
  for (size_t f = 1; 4 * f < pos.size(); ++f) {
    const double v = pos[4 * f] - pos[4 * (f - 1)];  // frame f − 1 → f
    const int now = v > deadband ? 1 : v < -deadband ? -1 : 0;
    if (now == 0 || now == dir) continue;
    if (dir != 0) out.push_back(static_cast<int>(f - 1));  // the turn is at the frame between the two velocities
    dir = now;
  }
  return out;
}

F1 bow_change_f1(const float* p, const float* g, int64_t T) {
  const Axis bow = principal_axis(g, T, kRightWrist);
  return match_events(direction_changes(along(g, T, kRightWrist, bow), kBowDeadband),
                      direction_changes(along(p, T, kRightWrist, bow), kBowDeadband), kBowTolerance);
}

F1 planned_bow_change_f1(const std::vector<float>& planned, const float* g, int64_t T) {
  const Axis bow = principal_axis(g, T, kRightWrist);
  std::vector<double> pos(planned.begin(), planned.begin() + std::min<int64_t>(T, planned.size()));
  for (double& v : pos) v *= synth::kViolinBowPx;
  return match_events(direction_changes(along(g, T, kRightWrist, bow), kBowDeadband), direction_changes(pos, kBowDeadband),
                      kBowTolerance);
}

std::vector<double> bow_angle(const float* k, int64_t T) {
  std::vector<double> out(T);
  const int wrist = kRightHandBase, knuckle = kRightHandBase + 9;
  for (int64_t t = 0; t < T; ++t) out[t] = std::atan2(y_of(k, t, knuckle) - y_of(k, t, wrist), x_of(k, t, knuckle) - x_of(k, t, wrist));
  return out;
}

StringShare string_share(const float* p, const float* g, int64_t T, const std::vector<int>& string_of_step) {
  const std::vector<double> ap = bow_angle(p, T), ag = bow_angle(g, T);
  // The truth's mean angle on each string (a circular mean).
  double c[4] = {0, 0, 0, 0}, s[4] = {0, 0, 0, 0};
  int n[4] = {0, 0, 0, 0};
  for (int64_t t = 0; t < T && t < int64_t(string_of_step.size()); ++t)
    if (const int k = string_of_step[t]; k >= 0 && k < 4) c[k] += std::cos(ag[t]), s[k] += std::sin(ag[t]), ++n[k];
  double mean[4];
  for (int k = 0; k < 4; ++k) mean[k] = std::atan2(s[k], c[k]);
  auto nearest = [&](double a) {
    int best = -1;
    for (int k = 0; k < 4; ++k)
      if (n[k] && (best < 0 || angle_distance(a, mean[k]) < angle_distance(a, mean[best]))) best = k;
    return best;
  };
  StringShare r;
  int hit_p = 0, hit_g = 0;
  for (int64_t t = 0; t < T && t < int64_t(string_of_step.size()); ++t) {
    const int k = string_of_step[t];
    if (k < 0 || k > 3) continue;
    ++r.steps, hit_p += nearest(ap[t]) == k, hit_g += nearest(ag[t]) == k;
  }
  r.prediction = r.steps ? double(hit_p) / r.steps : NAN;
  r.truth = r.steps ? double(hit_g) / r.steps : NAN;
  return r;
}

double fingerboard_error(const float* p, const float* g, int64_t T) {
  const Axis neck = principal_axis(g, T, kLeftWrist);
  const std::vector<double> a = along(p, T, kLeftWrist, neck), b = along(g, T, kLeftWrist, neck);
  double sum = 0;
  for (int64_t t = 0; t < T; ++t) sum += std::abs(a[t] - b[t]);
  return T ? sum / T : 0;
}

namespace {

// The fingertip x of hand `hand` at step t nearest to x.
double nearest_tip(const float* k, int64_t t, int hand, double x) {
  const int base = hand == 0 ? kRightHandBase : kLeftHandBase;
  double best = NAN;
  for (int f : kFingertips) {
    const double tx = x_of(k, t, base + f);
    if (std::isfinite(tx) && (!std::isfinite(best) || std::abs(tx - x) < std::abs(best - x))) best = tx;
  }
  return best;
}

}  // namespace

KeyDistance onset_key_distance(const float* p, const float* g, int64_t T, const std::vector<ScoreNote>& notes) {
  std::vector<ScoreNote> on;
  for (const ScoreNote& n : notes)
    if (n.step >= 0 && n.step < T) on.push_back(n);
  KeyDistance r;
  r.onsets = static_cast<int>(on.size());
  if (on.size() < 2) return r;
  // The keyboard line x = a + b·pitch: from the performer's 10.5 px per
  // semitone (A0 on the image's right), placed at the truth's hands, then
  // refitted to the truth's fingertip nearest each key, three times.
  double b = -10.5, a = 0;
  {
    std::vector<double> offsets;
    for (const ScoreNote& n : on) {
      const int base = n.hand == 0 ? kRightHandBase : kLeftHandBase;
      double mx = 0;
      for (int f : kFingertips) mx += x_of(g, n.step, base + f) / 5;
      offsets.push_back(mx - b * n.pitch);
    }
    std::nth_element(offsets.begin(), offsets.begin() + offsets.size() / 2, offsets.end());
    a = offsets[offsets.size() / 2];
  }
  for (int iteration = 0; iteration < 3; ++iteration) {
    double sp = 0, sx = 0, spp = 0, spx = 0;
    int m = 0;
    for (const ScoreNote& n : on) {
      const double x = nearest_tip(g, n.step, n.hand, a + b * n.pitch);
      if (!std::isfinite(x)) continue;
      sp += n.pitch, sx += x, spp += double(n.pitch) * n.pitch, spx += n.pitch * x, ++m;
    }
    const double det = m * spp - sp * sp;
    if (m < 2 || std::abs(det) < 1e-9) break;  // one pitch only: keep the performer's slope
    b = (m * spx - sp * sx) / det;
    a = (sx - b * sp) / m;
  }
  r.px_per_semitone = std::abs(b);
  const double key_width = std::abs(b) * 12.0 / 7.0;
  int within = 0, within_truth = 0;
  double sum = 0, sum_truth = 0;
  for (const ScoreNote& n : on) {
    const double key = a + b * n.pitch;
    const double d = std::abs(nearest_tip(p, n.step, n.hand, key) - key) / key_width;
    sum += d, within += d <= 1.0;
    const double dg = std::abs(nearest_tip(g, n.step, n.hand, key) - key) / key_width;
    sum_truth += dg, within_truth += dg <= 1.0;
  }
  r.mean_key_widths = sum / on.size();
  r.within_one = double(within) / on.size();
  r.truth_mean_key_widths = sum_truth / on.size();
  r.truth_within_one = double(within_truth) / on.size();
  return r;
}

int violin_string(int pitch) {
  static const int open[4] = {55, 62, 69, 76};
  int s = 0;
  for (int k = 0; k < 4; ++k)
    if (open[k] <= pitch) s = k;
  return s;
}

std::vector<int> string_per_step(const std::vector<ScoreNote>& notes, int64_t T) {
  std::vector<int> out(std::max<int64_t>(T, 0), -1);
  std::vector<ScoreNote> sorted = notes;
  std::stable_sort(sorted.begin(), sorted.end(), [](const ScoreNote& x, const ScoreNote& y) { return x.step < y.step; });
  for (size_t i = 0; i < sorted.size(); ++i) {
    const int64_t from = std::max<int64_t>(0, sorted[i].step);
    int64_t to = std::min<int64_t>(T, static_cast<int64_t>(std::ceil(sorted[i].end_step)));
    if (i + 1 < sorted.size()) to = std::min<int64_t>(to, sorted[i + 1].step);
    for (int64_t t = from; t < to; ++t) out[t] = violin_string(sorted[i].pitch);
  }
  return out;
}

}  // namespace a2b::eval
