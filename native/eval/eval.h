// The paper's basic measures (§4) on keypoint arrays [T × 100]: the pixel
// error (per frame, the RMS over the 100 coordinates of prediction − truth,
// averaged over frames), the spread of motion (Fig. 7) and the correlation
// with the truth against lag (Fig. 8; the LSTM is time-invariant, so shifting
// its output is shifting its input but for the chunk edges). The musical
// metrics are metrics.h's, the report report.h's.
#pragma once

#include <string>
#include <vector>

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

// The pieces of a dataset: test sequences grouped by take (the name without
// its "_NNN" suffix), in order.
std::vector<std::string> piece_of_sequences(const train::Dataset& data);

}  // namespace a2b::eval
