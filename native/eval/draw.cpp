#include "eval/draw.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "common/atomic_file.h"
#include "train/plot.h"

namespace a2b::eval {

namespace {

// 3×5 glyphs, one row per 3 bits (letters are drawn upper case).
const char* glyph(char c) {
  if (c >= 'a' && c <= 'z') c = static_cast<char>(c - 'a' + 'A');
  switch (c) {
    case '0': return "111101101101111"; case '1': return "010110010010111"; case '2': return "111001111100111";
    case '3': return "111001111001111"; case '4': return "101101111001001"; case '5': return "111100111001111";
    case '6': return "111100111101111"; case '7': return "111001001001001"; case '8': return "111101111101111";
    case '9': return "111101111001111"; case '.': return "000000000000010"; case '-': return "000000111000000";
    case '+': return "000010111010000"; case ',': return "000000000010100"; case ':': return "000010000010000";
    case '%': return "101001010100101"; case '(': return "010100100100010"; case ')': return "010001001001010";
    case '=': return "000111000111000"; case '/': return "001001010100100"; case '_': return "000000000000111";
    case 'A': return "010101111101101"; case 'B': return "110101110101110"; case 'C': return "011100100100011";
    case 'D': return "110101101101110"; case 'E': return "111100110100111"; case 'F': return "111100110100100";
    case 'G': return "011100101101011"; case 'H': return "101101111101101"; case 'I': return "111010010010111";
    case 'J': return "001001001101010"; case 'K': return "101101110101101"; case 'L': return "100100100100111";
    case 'M': return "101111111101101"; case 'N': return "110101101101101"; case 'O': return "010101101101010";
    case 'P': return "110101110100100"; case 'Q': return "010101101110011"; case 'R': return "110101110101101";
    case 'S': return "011100010001110"; case 'T': return "111010010010010"; case 'U': return "101101101101111";
    case 'V': return "101101101101010"; case 'W': return "101101111111101"; case 'X': return "101101010101101";
    case 'Y': return "101101010010010"; case 'Z': return "111001010100111";
    default: return "000000000000000";
  }
}

}  // namespace

Canvas::Canvas(int w, int h, uint32_t bg) : width(w), height(h), rgb(size_t(w) * h * 3) {
  for (size_t i = 0; i < size_t(w) * h; ++i) rgb[3 * i] = bg >> 16, rgb[3 * i + 1] = (bg >> 8) & 0xFF, rgb[3 * i + 2] = bg & 0xFF;
}

void Canvas::pixel(int x, int y, uint32_t c) {
  if (x < 0 || y < 0 || x >= width || y >= height) return;
  uint8_t* p = &rgb[(size_t(y) * width + x) * 3];
  p[0] = c >> 16, p[1] = (c >> 8) & 0xFF, p[2] = c & 0xFF;
}

void Canvas::disc(double cx, double cy, double r, uint32_t c) {
  for (int y = static_cast<int>(std::floor(cy - r)); y <= static_cast<int>(std::ceil(cy + r)); ++y)
    for (int x = static_cast<int>(std::floor(cx - r)); x <= static_cast<int>(std::ceil(cx + r)); ++x)
      if ((x - cx) * (x - cx) + (y - cy) * (y - cy) <= r * r) pixel(x, y, c);
}

void Canvas::line(double x0, double y0, double x1, double y1, uint32_t c, double t) {
  if (!std::isfinite(x0) || !std::isfinite(y0) || !std::isfinite(x1) || !std::isfinite(y1)) return;
  const double len = std::hypot(x1 - x0, y1 - y0);
  const int n = std::max(1, static_cast<int>(std::ceil(len)));
  if (n > 20000) return;
  for (int i = 0; i <= n; ++i) {
    const double x = x0 + (x1 - x0) * i / n, y = y0 + (y1 - y0) * i / n;
    if (t <= 1.01) pixel(static_cast<int>(std::lround(x)), static_cast<int>(std::lround(y)), c);
    else disc(x, y, t / 2, c);
  }
}

void Canvas::rect(int x0, int y0, int x1, int y1, uint32_t c) {
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) pixel(x, y, c);
}

void Canvas::text(int x, int y, const std::string& s, uint32_t c, int scale) {
  for (char ch : s) {
    const char* g = glyph(ch);
    for (int r = 0; r < 5; ++r)
      for (int q = 0; q < 3; ++q)
        if (g[r * 3 + q] == '1') rect(x + q * scale, y + r * scale, x + (q + 1) * scale, y + (r + 1) * scale, c);
    x += 4 * scale;
  }
}

std::string Canvas::png() const { return train::encode_png(rgb, width, height); }

void Canvas::write_png(const std::string& path) const {
  AtomicFile f(path);
  f.write(png());
  f.commit();
}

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

void write_plot_png(const std::string& path, const std::vector<Line>& lines, const std::string& title,
                    const std::string& xlabel, const std::string& ylabel, double band_lo, double band_hi, int W, int H) {
  Canvas cv(W, H);
  const int left = 80, right = 20, top = 40, bottom = 50;
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
  for (const Line& l : lines)
    for (size_t i = 0; i < l.x.size(); ++i)
      if (std::isfinite(l.y[i])) x0 = std::min(x0, l.x[i]), x1 = std::max(x1, l.x[i]), y0 = std::min(y0, l.y[i]), y1 = std::max(y1, l.y[i]);
  if (!(x1 > x0)) x0 = 0, x1 = 1;
  if (!(y1 > y0)) y0 -= 1, y1 += 1;
  const double pad = 0.05 * (y1 - y0);
  y0 -= pad, y1 += pad;
  auto X = [&](double x) { return left + (x - x0) / (x1 - x0) * (W - left - right); };
  auto Y = [&](double y) { return H - bottom - (y - y0) / (y1 - y0) * (H - top - bottom); };
  if (band_hi > band_lo) cv.rect(static_cast<int>(X(std::max(band_lo, x0))), top, static_cast<int>(X(std::min(band_hi, x1))), H - bottom, 0xE6F2E6);
  // Ticks at round steps.
  auto step_of = [](double range) {
    const double raw = range / 6, mag = std::pow(10.0, std::floor(std::log10(raw)));
    for (double m : {1.0, 2.0, 5.0, 10.0})
      if (m * mag >= raw) return m * mag;
    return 10 * mag;
  };
  char b[64];
  const double sx = step_of(x1 - x0), sy = step_of(y1 - y0);
  for (double v = std::ceil(x0 / sx) * sx; v <= x1 + 1e-9; v += sx) {
    cv.line(X(v), top, X(v), H - bottom, 0xEEEEEE);
    std::snprintf(b, sizeof b, "%g", std::abs(v) < 1e-12 ? 0.0 : v);
    cv.text(static_cast<int>(X(v)) - 8, H - bottom + 8, b, 0x333333);
  }
  for (double v = std::ceil(y0 / sy) * sy; v <= y1 + 1e-9; v += sy) {
    cv.line(left, Y(v), W - right, Y(v), 0xEEEEEE);
    std::snprintf(b, sizeof b, "%g", std::abs(v) < 1e-12 ? 0.0 : v);
    cv.text(8, static_cast<int>(Y(v)) - 5, b, 0x333333);
  }
  if (y0 < 0 && y1 > 0) cv.line(left, Y(0), W - right, Y(0), 0xAAAAAA);
  cv.line(left, top, left, H - bottom, 0x000000), cv.line(left, H - bottom, W - right, H - bottom, 0x000000);
  for (const Line& l : lines)
    for (size_t i = 1; i < l.x.size(); ++i) cv.line(X(l.x[i - 1]), Y(l.y[i - 1]), X(l.x[i]), Y(l.y[i]), l.color, 2);
  cv.text(left, 12, title, 0x000000, 3);
  cv.text(W / 2 - 4 * static_cast<int>(xlabel.size()), H - 20, xlabel, 0x000000);
  cv.text(left + 6, top + 4, ylabel, 0x555555);
  int ly = top + 20;
  for (const Line& l : lines) {
    if (l.label.empty()) continue;
    cv.rect(W - right - 230, ly + 2, W - right - 210, ly + 8, l.color);
    cv.text(W - right - 202, ly, l.label, 0x000000);
    ly += 16;
  }
  cv.write_png(path);
}

}  // namespace a2b::eval
