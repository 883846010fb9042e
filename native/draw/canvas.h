// The one drawing module of a2b: an RGB canvas with thick lines, discs,
// rectangles and a 3×5 pixel font, and a PNG encoder (zlib "stored" blocks,
// so no compressor is needed). Every plot and video frame a2b draws — the
// training curve (train/plot.h), the evaluation's figures and skeleton video
// (eval/) — is drawn here. No plotting library.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace a2b::draw {

struct Canvas {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;  // [height × width × 3]
  Canvas(int w, int h, uint32_t background = 0xFFFFFF);
  void pixel(int x, int y, uint32_t color);
  void line(double x0, double y0, double x1, double y1, uint32_t color, double thickness = 1);
  void disc(double x, double y, double r, uint32_t color);
  void rect(int x0, int y0, int x1, int y1, uint32_t color);
  // 3×5 font scaled by `scale`: A–Z (lower case drawn as upper), 0–9 and .,-+%:()=/_
  void text(int x, int y, const std::string& s, uint32_t color, int scale = 2);
  std::string png() const;
  void write_png(const std::string& path) const;  // atomically
};

// Encodes an 8-bit RGB image [height × width × 3] as PNG bytes.
std::string encode_png(const std::vector<uint8_t>& rgb, int width, int height);

}  // namespace a2b::draw
