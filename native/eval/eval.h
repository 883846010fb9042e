// Evaluation like the paper's (§4, Tables 1–2, Figs. 6–8) on held-out whole
// pieces: the pixel error (per frame, the RMS over the 100 keypoint
// coordinates of prediction − truth, averaged over frames), beside the mean
// pose and the model fed another piece's audio; the random-noise check
// (Fig. 7: the output's standard deviation over time on noise against real
// audio) and the sync curve (Fig. 8: the correlation of prediction with
// truth as the prediction is shifted against the audio by ±500 ms; the LSTM
// is time-invariant, so shifting its output is shifting its input but for
// the chunk edges).
#pragma once

#include <string>
#include <vector>

#include "features/feature_set.h"
#include "model/model.h"
#include "train/dataset.h"

namespace a2b::eval {

// The paper's error of predictions [T × 100] against truth [T × 100].
double pixel_error(const float* pred, const float* truth, int64_t T);

// Mean over coordinates of the standard deviation over time.
double motion_std(const std::vector<float>& keypoints, int64_t T);

// Pearson correlation of centred prediction and truth with the prediction
// shifted by `lag` steps (pred[t + lag] against truth[t]).
double lagged_correlation(const std::vector<float>& pred, const std::vector<float>& truth, int64_t T, int lag);

// The features (MFCC-28 unless `spec` names another set) of `seconds` of
// white noise, RMS-normalised as audio input is.
std::vector<float> noise_features(double seconds, uint64_t seed, const features::FeatureSpec& spec = {});

struct PieceResult {
  std::string piece;
  int64_t steps = 0;
  double model_px = 0, mean_pose_px = 0, other_piece_px = 0;
};

// The pieces of a dataset: test sequences grouped by take (the name without
// its "_NNN" suffix), in order.
std::vector<std::string> piece_of_sequences(const train::Dataset& data);

}  // namespace a2b::eval
