// The loss curve as a PNG, drawn by the one drawing module (draw/plot.h).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "draw/canvas.h"

namespace a2b::train {

struct Series {
  std::vector<double> values;  // one per epoch
  uint32_t rgb;                // 0xRRGGBB
  std::string label;
};

// Plots the series against epoch 1..n on a log10 y axis; writes atomically.
void write_curve_png(const std::string& path, const std::vector<Series>& series, int width = 800, int height = 480);

using draw::encode_png;

}  // namespace a2b::train
