// The loss curve as a PNG, without a plotting library: an RGB canvas, lines,
// a 3×5 pixel font for the axis labels, and a PNG encoder (zlib "stored"
// blocks, so no compressor is needed; CRC-32 and Adler-32 computed here).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace a2b::train {

struct Series {
  std::vector<double> values;  // one per epoch
  uint32_t rgb;                // 0xRRGGBB
  std::string label;
};

// Plots the series against epoch 1..n on a log10 y axis; writes atomically.
void write_curve_png(const std::string& path, const std::vector<Series>& series, int width = 800, int height = 480);

// Encodes an 8-bit RGB image [height × width × 3] as PNG bytes.
std::string encode_png(const std::vector<uint8_t>& rgb, int width, int height);

}  // namespace a2b::train
