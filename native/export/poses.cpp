// Poses at the host's times (see poses.h).
#include "export/poses.h"

#include <cmath>
#include <limits>

#include "audio/audio.h"
#include "common/error.h"
#include "features/mfcc.h"
#include "model/model.h"
#include "motion/motion.h"

namespace a2b {

std::vector<float> sample_at_times(const std::vector<float>& stream, int64_t T, int dim,
                                   const std::vector<double>& times, double rate) {
  std::vector<float> out(times.size() * static_cast<size_t>(dim));
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (size_t f = 0; f < times.size(); ++f) {
    const double s = std::clamp(times[f] * rate, 0.0, double(T - 1));
    const int64_t i = std::min<int64_t>(static_cast<int64_t>(std::floor(s)), T - 1);
    const int64_t j = std::min<int64_t>(i + 1, T - 1);
    const float w = static_cast<float>(s - double(i));
    const float* a = stream.data() + i * dim;
    const float* b = stream.data() + j * dim;
    float* o = out.data() + f * dim;
    for (int d = 0; d < dim; d += 2) {
      const bool gone = motion::missing(a[d], a[d + 1]) || (w > 0 && motion::missing(b[d], b[d + 1]));
      o[d] = gone ? nan : a[d] + w * (b[d] - a[d]);
      o[d + 1] = gone ? nan : a[d + 1] + w * (b[d + 1] - a[d + 1]);
    }
  }
  return out;
}

PoseResult poses_at_times(const rig::Rig& rig, const std::vector<double>& times, const PoseOptions& o,
                          const std::function<void(double)>& progress) {
  auto report = [&](double f) {
    if (progress) progress(f);
  };
  for (double t : times)
    if (!std::isfinite(t)) throw InvalidInput("bake times: a frame time is not finite");
  PoseResult r;
  if (o.keypoints_in.empty()) {
    const Model model = load_model(o.model);  // refused before the audio is decoded
    report(0.0);
    const Audio audio = load_audio(o.audio);
    r.audio_seconds = double(audio.samples.size()) / audio.sample_rate;
    r.warnings = audio.warnings;
    const Mfcc mfcc;
    std::vector<float> features;
    try {
      features = mfcc.compute(audio.samples.data(), static_cast<int64_t>(audio.samples.size()), o.threads);
    } catch (const InvalidInput& e) {
      throw InvalidInput(o.audio + ": " + e.what());
    }
    r.steps = static_cast<int64_t>(features.size()) / mfcc.dim();
    report(0.2);
    InferenceOptions io;
    io.threads = o.threads;
    r.keypoints = model.predict(features.data(), r.steps, io);
  } else {
    if (o.keypoints_in.size() % 100 != 0) throw InvalidInput("keypoint stream: expected [T, 50, 2] values");
    r.keypoints = o.keypoints_in;
    r.steps = static_cast<int64_t>(r.keypoints.size() / 100);
    r.audio_seconds = double(r.steps) / 96.0;
  }
  if (r.steps < 1) throw InvalidInput(o.audio + ": too short to bake (no 96 Hz step)");
  report(0.5);
  motion::SmoothingOptions so;
  so.cutoff_hz = o.smoothing_hz;
  motion::smooth(r.keypoints, r.steps, 100, so);

  const std::vector<float> frames = sample_at_times(r.keypoints, r.steps, 100, times);
  const int64_t count = static_cast<int64_t>(times.size());
  const ik::Camera camera = ik::align_camera(rig, r.keypoints.data(), r.steps);
  const ik::Solver solver(rig, camera);
  r.poses.reserve(times.size());
  for (int64_t f = 0; f < count; ++f) {
    r.poses.push_back(solver.solve(frames.data() + f * 100, f ? &r.poses.back() : nullptr));
    if ((f & 255) == 0) report(0.55 + 0.45 * double(f) / double(std::max<int64_t>(count, 1)));
  }
  report(1.0);
  return r;
}

}  // namespace a2b
