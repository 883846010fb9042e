// A take on disk, the layout `a2b synth` writes and `a2b dataset` reads — the
// same door real data comes through (OpenPose run on a video, plus the
// sidecar OpenPose lacks):
//
//   DIR/take.json          sidecar: {"format": "a2b-take", "version": 1,
//                          "image_width": 1920, "image_height": 1080, "fps": 24,
//                          "audio": "audio.wav", "instrument": "piano",
//                          "keypoints": "pose", "keypoint_scale": "pixels", …}
//   DIR/audio.wav          the recording (any format load_audio reads)
//   DIR/pose/<stem>_<12-digit frame>_keypoints.json   OpenPose's --write_json output
//   DIR/score.mid          the score that was played (synth only)
//
// "keypoint_scale" is "pixels" (OpenPose's default), "unit" (--keypoint_scale 3:
// [0, 1]) or "signed" (--keypoint_scale 4: [−1, 1]). "piece" (optional) names
// what the take plays; takes of one piece validate together in training
// (train/chunks.h). The synth writes the score's file name or "generator seed N".
#pragma once

#include <string>

#include "synth/performer.h"
#include "synth/render.h"
#include "synth/score.h"

namespace a2b::synth {

constexpr const char* kTakeSidecar = "take.json";

// One OpenPose JSON document (format version 1.3) for the people of a frame.
std::string openpose_json(const std::vector<Person>& people);

// Writes the frames as DIR/<folder>/<stem>_<frame>_keypoints.json, into a
// temporary folder renamed into place when complete (a previous folder of
// that name is replaced).
void write_openpose_folder(const std::string& dir, const std::string& folder, const std::string& stem,
                           const Performance& performance);

struct TakeOptions {
  // Seconds of silence before the score and after its last note, filled by
  // the room's sound (RenderOptions) while the performer waits at rest: the
  // lead-in and lead-out a real recording has.
  double lead_seconds = 0;
  RenderOptions render;
  PerformerOptions performer;
  CorruptionOptions corruption;
  std::string split = "train";  // recorded in the sidecar
};

// Renders and performs `score` (delayed by the lead) and writes the whole take into `dir`
// (created if needed): audio.wav, score.mid, pose/, then take.json last, so
// a take with a sidecar is complete. Returns the performance written.
Performance write_take(const std::string& dir, const Score& score, const TakeOptions& options);

}  // namespace a2b::synth
