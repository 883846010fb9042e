#include "train/plot.h"

#include "draw/plot.h"

namespace a2b::train {

void write_curve_png(const std::string& path, const std::vector<Series>& series, int width, int height) {
  std::vector<draw::Line> lines;
  for (const Series& s : series) {
    draw::Line l;
    for (size_t i = 0; i < s.values.size(); ++i) l.x.push_back(double(i + 1)), l.y.push_back(s.values[i]);
    l.color = s.rgb, l.label = s.label;
    lines.push_back(std::move(l));
  }
  draw::PlotOptions o;
  o.xlabel = "EPOCH", o.log_y = true, o.width = width, o.height = height;
  draw::write_plot_png(path, lines, o);
}

}  // namespace a2b::train
