// The keypoint stream between the model and the IK: smoothing at 96 Hz, the
// frame grid of a recording, and sampling the stream at frame times (DESIGN.md,
// "Time").
//
// Smoothing is a zero-phase low-pass: a 2nd-order Butterworth biquad (bilinear
// transform, cut-off pre-warped) run forward then backward, so it adds no lag
// (the motion stays in sync with the audio). The cut-off is where the
// forward-backward gain is 1/2 (−6 dB); the gain at f is
// 1 / (1 + (tan(πf/fs) / tan(πfc/fs))⁴). The default 6 Hz keeps finger strikes
// (≤ 5 Hz repetition in the paper's data) and removes the model's frame-to-frame
// jitter. Ends are padded by odd reflection (as scipy's filtfilt) so a constant
// or a line passes unchanged. Missing keypoints (non-finite, or (0, 0) as
// OpenPose writes them) are never smoothed into: each coordinate is filtered
// over its runs of present values.
#pragma once

#include <cstdint>
#include <vector>

namespace a2b::motion {

constexpr double kStreamRate = 96.0;

struct SmoothingOptions {
  double cutoff_hz = 6.0;  // (0, 0.45 · rate); ≤ 0 means no smoothing
  double rate = kStreamRate;
};

// A keypoint is missing when a coordinate is not finite or both are exactly 0.
bool missing(float x, float y);

// Smooths `points` [T × dim] (dim = 2 × keypoints, x/y pairs) in place.
void smooth(std::vector<float>& points, int64_t T, int dim, const SmoothingOptions& options = {});

// A frame rate as a rational num/den: 24 = 24/1, 23.976 = 24000/1001.
struct FrameRate {
  int64_t num = 24, den = 1;
  double fps() const { return double(num) / double(den); }
  // Seconds of `frame` (frames counted from time 0; a fraction is allowed).
  double time(double frame) const { return frame * double(den) / double(num); }
};
// Any positive rate (a Blender scene's fps / fps_base): 23.976/23.98, 29.97,
// 47.952, 59.94 and 119.88 are the NTSC rates N·1000/1001, a whole number is
// N/1, any other value is taken as it is (value·1000/1000). Throws
// InvalidInput naming the value when it is not positive and finite.
FrameRate scene_frame_rate(double fps);
// The same for an --fps option, which must lie in [23.976, 120].
FrameRate frame_rate(double fps);

// The one frame grid of a recording (DESIGN.md, "Time"): a recording of
// `samples` samples at `sample_rate` Hz lasts D = samples / sample_rate and
// has the frames k = 0, 1, … with k / fps < D — in the CLI and in Blender
// alike. Exact in integers (k·den·sample_rate < samples·num).
int64_t frame_count(int64_t samples, int64_t sample_rate, const FrameRate& fps);
// The times k / fps (s) of frames 0 … count − 1.
std::vector<double> frame_times(int64_t count, const FrameRate& fps);

// Samples a [T × dim] stream at `rate` Hz at each time (s) by linear
// interpolation; times before 0 or after the last step hold the end values; a
// point missing at either neighbour stays missing (NaN).
std::vector<float> resample(const std::vector<float>& points, int64_t T, int dim, const std::vector<double>& times,
                            double rate = kStreamRate);
// The same for one value per step (no value is missing).
std::vector<double> resample_series(const std::vector<float>& values, const std::vector<double>& times,
                                    double rate = kStreamRate);

}  // namespace a2b::motion
