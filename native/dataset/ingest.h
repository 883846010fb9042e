// Ingestion: take folders (synth/take.h — OpenPose JSON frames, a sidecar, the
// audio) → the dataset container `a2b train` reads (train/dataset.h), with
// the paper's cleaning (§3.1): frames are dropped when a keypoint is missing
// (c = 0, never read as (0, 0)), has low confidence, or jumps by more than
// 10 % of the frame width since the previous kept frame; of several people
// the one tracked from the reference frame is kept. Each take is aligned to
// the reference by one non-reflective similarity (Umeyama: scale, rotation,
// translation) of its median nose, neck and shoulders (points 0, 1, 2, 5;
// the arms move with the music), so camera placement is
// removed while the performer's own motion is kept. Runs of kept frames
// become sequences; keypoints are upsampled 24 → 96 Hz linearly (a step t
// at t/96 s reads frames ⌊t/4⌋ and ⌊t/4⌋+1), features computed from the
// take's audio at the same times.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "train/dataset.h"

namespace a2b::dataset {

// One person of one OpenPose frame, as a2b's 50 points: xy [100], c [50].
struct Detection {
  std::array<float, 100> xy{};
  std::array<float, 50> c{};
};

// Parses one OpenPose JSON document. BODY_25 (75 numbers) and COCO-18 (54)
// poses are told apart by length (their points 0–7 agree); hands must be 63
// numbers or empty (a hand not seen). Returns false with `why` set for a
// document that is not OpenPose output (bad JSON, wrong lengths, non-numbers)
// or is beyond the limits of common/limits.h (size, depth, people).
bool parse_openpose(const std::string& text, std::vector<Detection>& people, std::string& why);

// A take's sidecar (synth/take.h describes the fields); paths are inside the take folder.
struct Sidecar {
  std::filesystem::path dir;
  int width = 0, height = 0;
  double fps = 24;
  std::filesystem::path audio, keypoints;
  std::string instrument, scale = "pixels", split = "train";
  // The piece the take plays: "piece", else "source" (takes written before
  // "piece" was), else the folder's path; one piece's sequences validate together.
  std::string piece;
};

// Parses and checks the text of `take_dir`/take.json (the files it names are
// not looked at). Throws InvalidInput naming the sidecar.
Sidecar parse_sidecar(const std::string& text, const std::string& take_dir);

struct IngestOptions {
  bool filter = true;               // false: keep every frame as detected ("frames not dropped")
  double min_confidence = 0.1;      // a point below this (and above 0) is low confidence
  double max_jump = 0.1;            // of the image width, per frame
  double min_segment_seconds = 1.0; // shorter runs of kept frames are dropped too
  int upsample = 4;                 // 4: linear 24 → 96 Hz; 2: linear to 48 Hz, each pose held two steps
  int threads = 1;                  // feature threads
  std::string features = "mfcc28";  // the feature set (features/feature_set.h): mfcc28 | semitone
  std::string split;                // "", "train" or "test": overrides the sidecars
};

struct TakeReport {
  std::string path;
  int64_t frames = 0, kept = 0, several_people = 0, sequences = 0;
  std::map<std::string, int64_t> dropped;  // reason → frames
  double seconds_kept = 0;
  std::array<double, 4> alignment{1, 0, 0, 0};  // scale, rotation (rad), tx, ty
};

struct IngestReport {
  std::vector<TakeReport> takes;
  std::map<std::string, int64_t> dropped;
  int64_t frames = 0, kept = 0;
  double hours_kept = 0;
  std::string to_json() const;
};

// The reference: median body points 0–7 (xy [16], pixels) of a take.
std::array<float, 16> reference_pose(const std::string& take_dir);

// Reads every take (a folder with take.json; a folder of such folders counts
// as its takes, sorted by name) and builds the dataset. Throws InvalidInput
// naming the file for a missing or bad sidecar, missing audio, normalised
// coordinates that the sidecar does not declare, or no usable frame at all;
// a single bad frame is a counted drop ("malformed").
train::Dataset ingest(const std::vector<std::string>& inputs, const std::array<float, 16>& reference,
                      const IngestOptions& options, IngestReport& report);

// The take folders an input names.
std::vector<std::string> take_folders(const std::string& input);

}  // namespace a2b::dataset
