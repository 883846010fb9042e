// The bake for hosts that key poses themselves (the Blender add-on): the same
// chain as bake() — decode, MFCC-28, model, smoothing, IK with props — but the
// 96 Hz keypoint stream is sampled at the times the host asks for (scene
// frames of any fps, a sound strip's trims, a delay), and the poses come back
// as arrays instead of a file.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "ik/ik.h"
#include "rig/rig.h"

namespace a2b {

struct PoseOptions {
  std::string audio;          // the recording
  std::string model;          // a model file; unused with `keypoints_in`
  std::vector<float> keypoints_in;  // optional: a [T × 100] stream at 96 Hz instead of audio + model
  double smoothing_hz = 6;    // zero-phase low-pass cut-off (motion.h); 0 = none
  int threads = 1;
};

struct PoseResult {
  int64_t steps = 0;               // 96 Hz steps of the stream
  double audio_seconds = 0;
  std::vector<float> keypoints;    // the smoothed stream [steps × 100]
  std::vector<ik::Pose> poses;     // one per requested time
  std::vector<std::string> warnings;  // from the audio: silence, channels in phase opposition
};

// Linear interpolation of a [T × dim] stream at `rate` Hz at each time (s);
// times before 0 or after the last step hold the end values; a point missing
// at either neighbour stays missing (NaN).
std::vector<float> sample_at_times(const std::vector<float>& stream, int64_t T, int dim,
                                   const std::vector<double>& times, double rate = 96.0);

// Poses of `rig` at `times` (seconds of the recording). `progress(fraction)`
// is called now and then. Throws InvalidInput / ModelFormatError / RigError
// with one sentence naming the file.
PoseResult poses_at_times(const rig::Rig& rig, const std::vector<double>& times, const PoseOptions& options,
                          const std::function<void(double)>& progress = {});

}  // namespace a2b
