// The training-data container that `a2b train` reads (and that the training-
// data issue fills from OpenPose JSON): a folder with an index.json
//
//   {"format": "a2b-dataset", "version": 1, "frame_rate": 96,
//    "instrument": "piano",                  // optional
//    "features": {…FeatureSpec::to_json()…},  // optional (absent: MFCC-28); a set this a2b computes
//    "sequences": [{"name": "take1", "features": "take1.features.npy",
//                   "keypoints": "take1.keypoints.npy", "split": "train",
//                   "piece": "scores/bach_bwv126_6.mid"}, …]}       // piece: optional
//
// Each sequence is one continuous recording at 96 Hz: features float32
// [T, D] (the set "features" names, D = 28 for MFCC-28) and keypoints float32 [T, 50, 2] in pixels of the
// 1920 × 1080 reference frame (DESIGN.md "Keypoints"), the same T. Paths are
// relative to the folder. "split" is "train" (default: used for training and
// validation, 80/20 by chunks, whole pieces on one side: train/chunks.h) or
// "test" (held out; its error goes to the model's metadata). "piece" names
// what the sequence plays (default: its own name): sequences of one piece (its
// renders, the segments of one take) are validated together.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "features/feature_set.h"

namespace a2b::train {

struct Sequence {
  std::string name;
  std::string piece;  // empty: the sequence's own name
  int64_t steps = 0;
  std::vector<float> features;   // [steps × Dataset::features.dim()]
  std::vector<float> keypoints;  // [steps × 100]
  bool test = false;
};

struct Dataset {
  std::string path;
  std::string instrument;  // from index.json, may be empty
  features::FeatureSpec features;  // the set the sequences hold
  std::vector<Sequence> sequences;
  std::string hash;  // "fnv1a64:…" over index.json and every array file
};

// Reads and checks the whole container; throws InvalidInput naming the file
// and the problem.
Dataset read_dataset(const std::string& folder);

// Writes a container (arrays and index.json, each atomically); for tests and
// the training-data stage.
void write_dataset(const std::string& folder, const Dataset& data);

}  // namespace a2b::train
