// What `a2b train` fits before the first epoch, from the training chunks only
// (paper §3.3): the z-normalisation of the features, the PCA of the
// keypoints (90 % of the variance or k components) and the normalisation of
// the PCA coefficients, written into the model; and the normalised inputs and
// targets of every sequence that the batches read.
#pragma once

#include <vector>

#include <Eigen/Dense>

#include "model/model.h"
#include "train/chunks.h"
#include "train/dataset.h"

namespace a2b::train {

// Sums over the frames of the training chunks: features (and their squares),
// keypoints and the keypoints' outer products (lower triangle).
struct FrameSums {
  Eigen::VectorXd feature_sum, feature_sq, keypoint_sum;
  Eigen::MatrixXd keypoint_outer;
  double frames = 0;
};

FrameSums sum_training_frames(const Dataset& data, const std::vector<ChunkRef>& train_chunks, int steps, int input);

// input_mean and input_std (1 where a feature does not vary).
void fit_input_normalisation(const FrameSums& sums, Model& m);

struct PcaFit {
  int k = 0;
  double explained = 0;        // fraction of the keypoint variance the k components hold
  Eigen::VectorXd mean;        // the keypoint mean in double, which the projection uses
};

// pca_mean and pca_components: the k leading eigenvectors of the keypoint
// covariance (k = pca_k when > 0, else the fewest reaching pca_variance),
// each signed so that its largest entry is positive.
PcaFit fit_pca(const FrameSums& sums, int pca_k, double pca_variance, Model& m);

// Normalised inputs and (not yet normalised) PCA coefficients of every sequence.
Prepared project_sequences(const Dataset& data, const Model& m, const PcaFit& pca);

// output_mean per coefficient and one shared output_std for all (so that the
// loss stays proportional to the squared pixel error), from the training
// chunks; then normalises p.y with them.
void fit_output_normalisation(const std::vector<ChunkRef>& train_chunks, int steps, double frames, Prepared& p,
                              Model& m);

}  // namespace a2b::train
