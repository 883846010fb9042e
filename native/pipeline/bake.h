// The bake: a recording in, an animated performer out (DESIGN.md, data flow):
// the pipeline (pipeline.h: decode → features → model → smoothing, then the
// recording's frame grid at the scene fps → IK with props) → glTF. Used by
// `a2b bake` and bench/bake_bench; each stage is timed.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "export/gltf.h"

namespace a2b {

struct BakeOptions {
  std::string audio;          // the recording
  std::string rig;            // rigs/pianist.json or rigs/violinist.json
  std::string model;          // a model file (.safetensors); unused with `keypoints_in`
  std::string keypoints_in;   // optional: a [T, 50, 2] .npy stream at 96 Hz instead of the model
  std::string output;         // .glb or .gltf; empty: no file (benchmarks, tests)
  std::string keypoints_out;  // optional: the 96 Hz stream the bake used, [T, 50, 2] .npy
  double fps = 24;            // 23.976 … 120
  double smoothing_hz = 6;    // cut-off of the zero-phase low-pass; 0 = none (motion.h)
  int threads = 1;            // model inference threads
  // A violin's bow planned from the recording's onsets (motion/bowing.h), else
  // where the keypoints' right hand puts it.
  bool bow_from_sound = true;
  exporter::ClipKeys keys;    // how the glTF's channels are keyed (default: every frame)
};

struct BakeStage {
  const char* name;
  double seconds;
};

struct BakeResult {
  std::string clip;            // the animation's name
  int64_t steps = 0;           // 96 Hz keypoint steps
  int64_t frames = 0;          // scene frames
  double audio_seconds = 0;
  double clip_seconds = 0;     // time of the last key
  std::vector<BakeStage> stages;
  std::vector<std::string> warnings;  // from the audio: silence, channels in phase opposition
  exporter::KeyReport keys;    // what the glTF's keying made (when a file was written)
  exporter::Clip animation;    // the baked frames: local rotations and props only (pose.rot, pose.head empty)
};

// `progress(fraction, stage)` is called now and then (fraction in [0, 1]).
BakeResult bake(const BakeOptions& options, const std::function<void(double, const char*)>& progress = {});

}  // namespace a2b
