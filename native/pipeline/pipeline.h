// The main job, once (DESIGN.md, "Data flow"): a recording → the smoothed
// 96 Hz keypoint stream; the stream + frame times → rig poses. `a2b bake`
// (bake.h), `a2b predict`, `_a2b.bake_poses` and dataset ingest call these and
// nothing else of the chain, so the CLI and Blender cannot drift apart.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "audio/audio.h"
#include "ik/ik.h"
#include "model/model.h"
#include "rig/rig.h"

namespace a2b::pipeline {

// `progress(fraction, stage)`: called as each stage starts (fraction in [0, 1]).
using Progress = std::function<void(double, const char*)>;

// The features the model names (DESIGN.md, "Features" and "Other feature
// sets") of decoded mono samples at 44.1 kHz, [steps × dim] at 96 Hz, by
// features::compute: the set `spec` names (a model's `features`, or a
// dataset's). `source` names the recording in the error a bad signal gives.
struct Features {
  std::vector<float> values;
  int64_t steps = 0;
  int dim = 0;
};
Features compute_features(const features::FeatureSpec& spec, const std::vector<float>& samples, int threads,
                          const std::string& source);

// A 96 Hz keypoint stream [steps × 100] (50 keypoints × x, y; pixels) and the
// recording it belongs to: its duration is `samples` / `sample_rate` (the
// source file's own count and rate; a stream given without audio lasts
// steps / 96 s).
struct KeypointStream {
  std::vector<float> keypoints;
  int64_t steps = 0;
  int64_t samples = 0;
  int64_t sample_rate = 0;
  std::vector<std::string> warnings;  // from the audio: silence, channels in phase opposition
  // With StreamOptions::plan_bow and a recording: the bow position planned
  // from its sound (motion/bowing.h; 0 frog … 1 tip) per step, else empty.
  std::vector<float> bow;
  double seconds() const { return sample_rate > 0 ? double(samples) / double(sample_rate) : 0.0; }
};

// decode → the features the model names → the model: the raw stream (a2b predict).
KeypointStream predict(const Model& model, const std::string& audio, int threads, const Progress& progress = {});

struct StreamOptions {
  std::string audio;               // the recording; may be empty with `keypoints`
  std::string model;               // a model file; unused with `keypoints`
  std::vector<float> keypoints;    // optional: a [T × 100] stream at 96 Hz instead of the model
  std::string keypoints_name = "keypoint stream";  // names `keypoints` in errors ("--keypoints K.npy")
  double smoothing_hz = 6;         // zero-phase low-pass cut-off (motion.h); 0 = none
  int threads = 1;
  // A violin's bow planned from the recording's onsets (motion/bowing.h)
  // rather than read from the keypoints' right hand: the stream's `bow`.
  bool plan_bow = false;
};

// The smoothed stream: from audio + model, or from `keypoints` (checked
// against the audio's length when there is audio: ± 1 step). The one validity
// check: no step at all, or an infinite coordinate, is refused (NaN and (0, 0)
// are a missing keypoint, as motion.h reads them). The model is loaded, and
// refused, before the audio is decoded. Throws InvalidInput / ModelFormatError
// with one sentence naming the file.
KeypointStream keypoint_stream(const StreamOptions& options, const Progress& progress = {});

// The keypoint frames the IK solves: the stream sampled at `times` (s of the
// recording; motion::resample) and the camera they are seen through.
//
// The camera-alignment policy: the camera (paper §5 "alignment", ik::align_camera)
// is fitted to the whole smoothed 96 Hz stream, never to the frames asked for,
// so one recording is seen through one camera at any fps, start frame, trim or
// delay — and the CLI's frames and a host's frames of the same times give the
// same poses.
struct Frames {
  ik::Camera camera;
  std::vector<float> keypoints;  // [count × 100]
  std::vector<double> bow;       // the stream's planned bow at the frames' times, or empty
  int64_t count = 0;
};
Frames frames_at_times(const rig::Rig& rig, const KeypointStream& stream, const std::vector<double>& times);

// The poses of the frames, one per frame. `local_only` keeps only what a clip
// needs (the local rotations and the props; Pose::rot and Pose::head, 60 % of
// a pose, are dropped). `progress(fraction, "ik")` now and then.
std::vector<ik::Pose> solve(const rig::Rig& rig, const Frames& frames, bool local_only, const Progress& progress = {});

}  // namespace a2b::pipeline
