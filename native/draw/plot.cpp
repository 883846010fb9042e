#include "draw/plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace a2b::draw {

void draw_skeleton(Canvas& cv, const float* xy, double s, uint32_t color, double t) {
  static const int body[][2] = {{0, 1}, {1, 2}, {2, 3}, {3, 4}, {1, 5}, {5, 6}, {6, 7}, {4, 8}, {7, 29}};
  auto seg = [&](int a, int b, double th) {
    cv.line(xy[2 * a] * s, xy[2 * a + 1] * s, xy[2 * b] * s, xy[2 * b + 1] * s, color, th);
  };
  for (auto& e : body) seg(e[0], e[1], t);
  for (int base : {8, 29})
    for (int f = 0; f < 5; ++f) {
      int prev = base;
      for (int j = 1; j <= 4; ++j) {
        seg(prev, base + 4 * f + j, std::max(1.0, t / 2));
        prev = base + 4 * f + j;
      }
    }
  for (int i = 0; i < 8; ++i) cv.disc(xy[2 * i] * s, xy[2 * i + 1] * s, t, color);
}

namespace {

// A tick step of 1, 2 or 5 times a power of ten giving about six ticks.
double round_step(double range) {
  const double raw = range / 6, mag = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (m * mag >= raw) return m * mag;
  return 10 * mag;
}

}  // namespace

void write_plot_png(const std::string& path, const std::vector<Line>& lines, const PlotOptions& o) {
  const int W = o.width, H = o.height;
  Canvas cv(W, H);
  const int left = 80, right = 20, top = 40, bottom = 50;
  // On a log axis the plot works in log10 of the values.
  auto value = [&](double y) { return o.log_y ? (y > 0 ? std::log10(y) : NAN) : y; };
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
  for (const Line& l : lines)
    for (size_t i = 0; i < l.x.size(); ++i) {
      const double v = value(l.y[i]);
      if (std::isfinite(v)) x0 = std::min(x0, l.x[i]), x1 = std::max(x1, l.x[i]), y0 = std::min(y0, v), y1 = std::max(y1, v);
    }
  if (!(x1 > x0)) x0 = std::min(x0, 0.0), x1 = x0 + 1;
  if (o.log_y) {
    y0 = std::floor(y0 < 1e300 ? y0 : 0), y1 = std::ceil(y1 > -1e300 ? y1 : 1);
    if (y1 <= y0) y1 = y0 + 1;
  } else {
    if (!(y1 > y0)) y0 -= 1, y1 += 1;
    const double pad = 0.05 * (y1 - y0);
    y0 -= pad, y1 += pad;
  }
  auto X = [&](double x) { return left + (x - x0) / (x1 - x0) * (W - left - right); };
  auto Y = [&](double v) { return H - bottom - (v - y0) / (y1 - y0) * (H - top - bottom); };
  if (o.band_hi > o.band_lo)
    cv.rect(static_cast<int>(X(std::max(o.band_lo, x0))), top, static_cast<int>(X(std::min(o.band_hi, x1))), H - bottom, 0xE6F2E6);
  char b[64];
  const double sx = round_step(x1 - x0), sy = o.log_y ? 1 : round_step(y1 - y0);
  for (double v = std::ceil(x0 / sx) * sx; v <= x1 + 1e-9; v += sx) {
    cv.line(X(v), top, X(v), H - bottom, 0xEEEEEE);
    std::snprintf(b, sizeof b, "%g", std::abs(v) < 1e-12 ? 0.0 : v);
    cv.text(static_cast<int>(X(v)) - 8, H - bottom + 8, b, 0x333333);
  }
  for (double v = std::ceil(y0 / sy) * sy; v <= y1 + 1e-9; v += sy) {
    cv.line(left, Y(v), W - right, Y(v), 0xEEEEEE);
    if (o.log_y) std::snprintf(b, sizeof b, "1e%d", static_cast<int>(std::lround(v)));
    else std::snprintf(b, sizeof b, "%g", std::abs(v) < 1e-12 ? 0.0 : v);
    cv.text(8, static_cast<int>(Y(v)) - 5, b, 0x333333);
  }
  if (!o.log_y && y0 < 0 && y1 > 0) cv.line(left, Y(0), W - right, Y(0), 0xAAAAAA);
  cv.line(left, top, left, H - bottom, 0x000000), cv.line(left, H - bottom, W - right, H - bottom, 0x000000);
  for (const Line& l : lines)
    for (size_t i = 1; i < l.x.size(); ++i) {
      const double a = value(l.y[i - 1]), c = value(l.y[i]);
      if (std::isfinite(a) && std::isfinite(c)) cv.line(X(l.x[i - 1]), Y(a), X(l.x[i]), Y(c), l.color, l.thickness);
    }
  cv.text(left, 12, o.title, 0x000000, 3);
  cv.text(W / 2 - 4 * static_cast<int>(o.xlabel.size()), H - 20, o.xlabel, 0x000000);
  cv.text(left + 6, top + 4, o.ylabel, 0x555555);
  int ly = top + 20;
  for (const Line& l : lines) {
    if (l.label.empty()) continue;
    cv.rect(W - right - 230, ly + 2, W - right - 210, ly + 8, l.color);
    cv.text(W - right - 202, ly, l.label, 0x000000);
    ly += 16;
  }
  cv.write_png(path);
}

}  // namespace a2b::draw
