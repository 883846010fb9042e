// Line plots and the keypoint skeleton on draw::Canvas (canvas.h).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "draw/canvas.h"

namespace a2b::draw {

struct Line {
  std::vector<double> x, y;
  uint32_t color = 0;
  std::string label;
  double thickness = 2;
};

struct PlotOptions {
  std::string title, xlabel, ylabel;
  double band_lo = 0, band_hi = 0;  // a shaded x band when band_hi > band_lo
  bool log_y = false;               // decades on the y axis (values <= 0 are left out)
  int width = 900, height = 420;
};

// A line plot with axes, ticks at round numbers (decades on a log axis), a
// legend of the labelled lines, written as PNG atomically.
void write_plot_png(const std::string& path, const std::vector<Line>& lines, const PlotOptions& options);

// The skeleton of a2b's 50 keypoints (xy [100], pixels of the 1920 × 1080
// frame; DESIGN.md "Keypoints") scaled by `scale`; segments with a
// non-finite end are skipped.
void draw_skeleton(Canvas& canvas, const float* xy, double scale, uint32_t color, double thickness = 2);

}  // namespace a2b::draw
