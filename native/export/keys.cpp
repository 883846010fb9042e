// Keying a clip's channels (see keys.h).
#include "export/keys.h"

#include <algorithm>

namespace a2b::exporter {

ChannelKeys key_channel(const std::vector<double>& values, int64_t F, int n, bool rotation, motion::FrameRate fps,
                        const ClipKeys& keys, KeyReport& report) {
  ChannelKeys out;
  report.keys_before += F * n;
  ++report.channels_before;
  if (!keys.reduce) {
    out.frames.resize(F);
    for (int64_t f = 0; f < F; ++f) out.frames[f] = f;
    out.output.assign(values.begin(), values.end());
    report.keys_after += F * n;
    ++report.channels_after;
    return out;
  }
  motion::KeyReductionOptions o = keys.reduction;
  o.spherical = true;  // glTF's LINEAR rotation is a slerp
  const motion::ReducedKeys r =
      rotation ? motion::reduce_rotation_keys(values, F, o) : motion::reduce_vector_keys(values, F, n, o);
  out.dropped = std::all_of(r.constant.begin(), r.constant.end(), [](bool c) { return c; });
  if (out.dropped) return out;
  double& worst = rotation ? report.max_degrees : report.max_distance;
  worst = std::max(worst, r.max_deviation);
  out.frames = r.keys;
  report.keys_after += static_cast<int64_t>(r.keys.size()) * n;
  ++report.channels_after;
  if (!o.bezier) {
    for (int64_t k : r.keys) out.output.insert(out.output.end(), &values[k * n], &values[k * n] + n);
    return out;
  }
  // CUBICSPLINE: glTF scales a key's tangents by the time to the next key, so
  // per-second tangents give the reduction's Hermite cubics, whose slopes are
  // per frame. The curve is smooth through a key: in- and out-tangent agree.
  out.interpolation = "CUBICSPLINE";
  const double per_second = fps.fps();
  for (size_t j = 0; j < r.keys.size(); ++j) {
    const double* slope = &r.slopes[j * n];
    for (int part = 0; part < 3; ++part)
      for (int c = 0; c < n; ++c)
        out.output.push_back(static_cast<float>(part == 1 ? values[r.keys[j] * n + c] : slope[c] * per_second));
  }
  return out;
}

}  // namespace a2b::exporter
