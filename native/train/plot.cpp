#include "train/plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "common/atomic_file.h"

namespace a2b::train {

namespace {

uint32_t crc32(const std::string& bytes, size_t begin) {
  static uint32_t table[256];
  static bool ready = false;
  if (!ready) {
    for (uint32_t n = 0; n < 256; ++n) {
      uint32_t c = n;
      for (int k = 0; k < 8; ++k) c = c & 1 ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      table[n] = c;
    }
    ready = true;
  }
  uint32_t c = 0xFFFFFFFFu;
  for (size_t i = begin; i < bytes.size(); ++i) c = table[(c ^ static_cast<uint8_t>(bytes[i])) & 0xff] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

void put32(std::string& s, uint32_t v) {
  for (int i = 3; i >= 0; --i) s += static_cast<char>((v >> (8 * i)) & 0xff);
}

void chunk(std::string& png, const char* type, const std::string& data) {
  put32(png, static_cast<uint32_t>(data.size()));
  std::string body = type + data;
  png += body;
  put32(png, crc32(body, 0));
}

// 3×5 glyphs for digits, '.', '-', 'e' and a few letters, one row per 3 bits.
const char* glyph(char c) {
  switch (c) {
    case '0': return "111101101101111";
    case '1': return "010110010010111";
    case '2': return "111001111100111";
    case '3': return "111001111001111";
    case '4': return "101101111001001";
    case '5': return "111100111001111";
    case '6': return "111100111101111";
    case '7': return "111001001001001";
    case '8': return "111101111101111";
    case '9': return "111101111001111";
    case '.': return "000000000000010";
    case '-': return "000000111000000";
    case 'e': return "000111111100111";
    default: return "000000000000000";
  }
}

struct Canvas {
  int w, h;
  std::vector<uint8_t> px;
  Canvas(int w_, int h_) : w(w_), h(h_), px(size_t(w_) * h_ * 3, 255) {}
  void set(int x, int y, uint32_t rgb) {
    if (x < 0 || y < 0 || x >= w || y >= h) return;
    uint8_t* p = &px[(size_t(y) * w + x) * 3];
    p[0] = rgb >> 16, p[1] = (rgb >> 8) & 0xff, p[2] = rgb & 0xff;
  }
  void line(int x0, int y0, int x1, int y1, uint32_t rgb, int thick = 1) {
    const int dx = std::abs(x1 - x0), dy = -std::abs(y1 - y0), sx = x0 < x1 ? 1 : -1, sy = y0 < y1 ? 1 : -1;
    int err = dx + dy;
    for (;;) {
      for (int a = 0; a < thick; ++a)
        for (int b = 0; b < thick; ++b) set(x0 + a, y0 + b, rgb);
      if (x0 == x1 && y0 == y1) break;
      const int e2 = 2 * err;
      if (e2 >= dy) err += dy, x0 += sx;
      if (e2 <= dx) err += dx, y0 += sy;
    }
  }
  void text(int x, int y, const std::string& s, uint32_t rgb, int scale = 2) {
    for (char c : s) {
      const char* g = glyph(c);
      for (int r = 0; r < 5; ++r)
        for (int q = 0; q < 3; ++q)
          if (g[r * 3 + q] == '1')
            for (int a = 0; a < scale; ++a)
              for (int b = 0; b < scale; ++b) set(x + q * scale + a, y + r * scale + b, rgb);
      x += 4 * scale;
    }
  }
};

}  // namespace

std::string encode_png(const std::vector<uint8_t>& rgb, int width, int height) {
  std::string png("\x89PNG\r\n\x1a\n", 8);
  std::string ihdr;
  put32(ihdr, width), put32(ihdr, height);
  ihdr += std::string("\x08\x02\x00\x00\x00", 5);  // 8-bit RGB, no interlace
  chunk(png, "IHDR", ihdr);
  // Raw scanlines (filter 0) in zlib stored blocks of ≤ 65535 bytes.
  std::string raw;
  for (int y = 0; y < height; ++y) {
    raw += '\0';
    raw.append(reinterpret_cast<const char*>(&rgb[size_t(y) * width * 3]), size_t(width) * 3);
  }
  std::string z("\x78\x01", 2);
  for (size_t pos = 0; pos < raw.size() || pos == 0;) {
    const size_t n = std::min<size_t>(65535, raw.size() - pos);
    const bool last = pos + n >= raw.size();
    z += static_cast<char>(last ? 1 : 0);
    z += static_cast<char>(n & 0xff), z += static_cast<char>(n >> 8);
    z += static_cast<char>(~n & 0xff), z += static_cast<char>((~n >> 8) & 0xff);
    z.append(raw, pos, n);
    pos += n;
    if (last) break;
  }
  uint32_t a = 1, b = 0;
  for (unsigned char c : raw) a = (a + c) % 65521, b = (b + a) % 65521;
  put32(z, (b << 16) | a);
  chunk(png, "IDAT", z);
  chunk(png, "IEND", "");
  return png;
}

void write_curve_png(const std::string& path, const std::vector<Series>& series, int width, int height) {
  Canvas c(width, height);
  const int left = 90, right = width - 20, top = 40, bottom = height - 40;
  double lo = INFINITY, hi = -INFINITY;
  size_t n = 0;
  for (const Series& s : series) {
    n = std::max(n, s.values.size());
    for (double v : s.values)
      if (v > 0 && std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
  }
  if (!(lo <= hi)) lo = 1, hi = 10;
  double l0 = std::floor(std::log10(lo)), l1 = std::ceil(std::log10(hi));
  if (l1 <= l0) l1 = l0 + 1;
  auto X = [&](size_t i) { return left + static_cast<int>(n > 1 ? double(i) * (right - left) / double(n - 1) : 0); };
  auto Y = [&](double v) { return bottom - static_cast<int>((std::log10(v) - l0) / (l1 - l0) * (bottom - top)); };
  for (double e = l0; e <= l1; ++e) {  // decades: grid line and label 1e-3 …
    const int y = Y(std::pow(10.0, e));
    for (int x = left; x <= right; x += 4) c.set(x, y, 0xcccccc);
    char buf[16];
    std::snprintf(buf, sizeof buf, "1e%d", static_cast<int>(e));
    c.text(10, y - 5, buf, 0x000000);
  }
  c.line(left, top, left, bottom, 0x000000);
  c.line(left, bottom, right, bottom, 0x000000);
  char buf[16];
  std::snprintf(buf, sizeof buf, "%zu", n);  // last epoch at the right end
  c.text(right - 24, bottom + 10, buf, 0x000000);
  c.text(left, bottom + 10, "1", 0x000000);
  for (size_t k = 0; k < series.size(); ++k) {
    const Series& s = series[k];
    for (int a = 0; a < 12; ++a)  // legend swatch, top left
      for (int b = 0; b < 12; ++b) c.set(left + 10 + 20 * int(k) + a, 12 + b, s.rgb);
    for (size_t i = 1; i < s.values.size(); ++i)
      if (s.values[i - 1] > 0 && s.values[i] > 0)
        c.line(X(i - 1), Y(s.values[i - 1]), X(i), Y(s.values[i]), s.rgb, 2);
    if (s.values.size() == 1 && s.values[0] > 0) c.line(X(0), Y(s.values[0]), X(0) + 3, Y(s.values[0]), s.rgb, 3);
  }
  AtomicFile out(path);
  out.write(encode_png(c.px, width, height));
  out.commit();
}

}  // namespace a2b::train
