// Drawing for the evaluation report: an RGB canvas with thick lines and
// discs, the 50-keypoint skeleton (DESIGN.md "Keypoints") and line plots,
// written as PNG through train/plot.h's encoder. No plotting library.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace a2b::eval {

struct Canvas {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;  // [height × width × 3]
  Canvas(int w, int h, uint32_t background = 0xFFFFFF);
  void pixel(int x, int y, uint32_t color);
  void line(double x0, double y0, double x1, double y1, uint32_t color, double thickness = 1);
  void disc(double x, double y, double r, uint32_t color);
  void rect(int x0, int y0, int x1, int y1, uint32_t color);
  void text(int x, int y, const std::string& s, uint32_t color, int scale = 2);  // 5×7 font, A–Z 0–9 and .,-+%:()=/
  std::string png() const;
  void write_png(const std::string& path) const;  // atomically
};

// The skeleton of 50 keypoints (xy [100], pixels of the 1920 × 1080 frame)
// scaled by `scale`; points with a non-finite coordinate are skipped.
void draw_skeleton(Canvas& canvas, const float* xy, double scale, uint32_t color, double thickness = 2);

struct Line {
  std::vector<double> x, y;
  uint32_t color = 0;
  std::string label;
};

// A line plot with axes, ticks labelled at round numbers, a legend, an
// optional shaded x band [band_lo, band_hi] and title/axis labels.
void write_plot_png(const std::string& path, const std::vector<Line>& lines, const std::string& title,
                    const std::string& xlabel, const std::string& ylabel, double band_lo = 0, double band_hi = 0,
                    int width = 900, int height = 420);

}  // namespace a2b::eval
