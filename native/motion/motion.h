// The keypoint stream between the model and the IK: smoothing at 96 Hz and
// resampling to the scene's frame rate at exact frame times (DESIGN.md, "Time").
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
  double time(int64_t frame) const { return double(frame) * double(den) / double(num); }
};
// Accepts 23.976 … 120; 23.976/23.98, 29.97, 47.952, 59.94 and 119.88 are the
// NTSC rates N·1000/1001, any other value is taken as it is (num/den = value·1000/1000).
// Throws InvalidInput naming the value otherwise.
FrameRate frame_rate(double fps);

// Frames whose time f/fps lies within the stream [0, (T − 1)/rate].
int64_t frame_count(int64_t T, const FrameRate& fps, double rate = kStreamRate);

// Samples [T × dim] at `rate` Hz at each frame time by linear interpolation
// (frame f at f·den/num s); a point missing at either neighbour stays missing (NaN).
std::vector<float> resample(const std::vector<float>& points, int64_t T, int dim, const FrameRate& fps,
                            double rate = kStreamRate);

}  // namespace a2b::motion
