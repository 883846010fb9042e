#include "train/normalisation.h"

#include <algorithm>
#include <cmath>

namespace a2b::train {

FrameSums sum_training_frames(const Dataset& data, const std::vector<ChunkRef>& train_chunks, int steps, int input) {
  const int I = input;
  FrameSums s;
  s.feature_sum = Eigen::VectorXd::Zero(I), s.feature_sq = Eigen::VectorXd::Zero(I);
  s.keypoint_sum = Eigen::VectorXd::Zero(kKeypointDim);
  s.keypoint_outer = Eigen::MatrixXd::Zero(kKeypointDim, kKeypointDim);
  for (const ChunkRef& c : train_chunks) {
    const Sequence& q = data.sequences[c.seq];
    for (int64_t t = c.start; t < c.start + steps; ++t) {
      Eigen::Map<const Eigen::VectorXf> f(q.features.data() + t * I, I), k(q.keypoints.data() + t * kKeypointDim, kKeypointDim);
      s.feature_sum += f.cast<double>(), s.feature_sq += f.cast<double>().cwiseAbs2(), s.keypoint_sum += k.cast<double>();
      s.keypoint_outer.selfadjointView<Eigen::Lower>().rankUpdate(k.cast<double>());
      s.frames += 1;
    }
  }
  return s;
}

void fit_input_normalisation(const FrameSums& s, Model& m) {
  const int I = static_cast<int>(s.feature_sum.size());
  m.input_mean.resize(I), m.input_std.resize(I);
  for (int j = 0; j < I; ++j) {
    const double mean = s.feature_sum[j] / s.frames, var = std::max(0.0, s.feature_sq[j] / s.frames - mean * mean);
    m.input_mean[j] = static_cast<float>(mean);
    m.input_std[j] = static_cast<float>(var > 1e-12 ? std::sqrt(var) : 1.0);
  }
}

PcaFit fit_pca(const FrameSums& s, int pca_k, double pca_variance, Model& m) {
  const int D = kKeypointDim;
  PcaFit fit;
  fit.mean = s.keypoint_sum / s.frames;
  Eigen::MatrixXd cov = s.keypoint_outer.selfadjointView<Eigen::Lower>();
  cov = cov / s.frames - fit.mean * fit.mean.transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(cov);
  const Eigen::VectorXd values = eig.eigenvalues().reverse().cwiseMax(0.0);
  const Eigen::MatrixXd vectors = eig.eigenvectors().rowwise().reverse();
  const double total = std::max(values.sum(), 1e-300);
  int K = pca_k;
  if (K <= 0) {
    double acc = 0;
    for (K = 0; K < D;) {
      acc += values[K++];
      if (acc >= pca_variance * total) break;
    }
  }
  K = std::min(K, D);
  m.pca_mean.assign(D, 0.f);
  for (int j = 0; j < D; ++j) m.pca_mean[j] = static_cast<float>(fit.mean[j]);
  m.pca_components.assign(size_t(K) * D, 0.f);
  for (int c = 0; c < K; ++c) {
    Eigen::VectorXd v = vectors.col(c);
    Eigen::Index big;
    v.cwiseAbs().maxCoeff(&big);
    if (v[big] < 0) v = -v;  // deterministic sign: the largest entry is positive
    for (int j = 0; j < D; ++j) m.pca_components[size_t(c) * D + j] = static_cast<float>(v[j]);
  }
  fit.k = K;
  fit.explained = values.head(K).sum() / total;
  return fit;
}

Prepared project_sequences(const Dataset& data, const Model& m, const PcaFit& pca) {
  const int I = static_cast<int>(m.input_mean.size()), K = pca.k, D = kKeypointDim;
  Prepared p;
  p.input = I, p.k = K;
  p.x.resize(data.sequences.size()), p.y.resize(data.sequences.size());
  for (size_t s = 0; s < data.sequences.size(); ++s) {
    const Sequence& q = data.sequences[s];
    p.x[s].resize(size_t(q.steps) * I), p.y[s].resize(size_t(q.steps) * K);
    for (int64_t t = 0; t < q.steps; ++t) {
      for (int j = 0; j < I; ++j)
        p.x[s][t * I + j] = (q.features[t * I + j] - m.input_mean[j]) / m.input_std[j];
      for (int c = 0; c < K; ++c) {
        double v = 0;
        for (int j = 0; j < D; ++j) v += (q.keypoints[t * D + j] - pca.mean[j]) * m.pca_components[size_t(c) * D + j];
        p.y[s][t * K + c] = static_cast<float>(v);
      }
    }
  }
  return p;
}

void fit_output_normalisation(const std::vector<ChunkRef>& train_chunks, int steps, double frames, Prepared& p,
                              Model& m) {
  const int K = p.k;
  std::vector<double> csum(K, 0.0);
  double csq = 0;
  for (const ChunkRef& c : train_chunks)
    for (int64_t t = c.start; t < c.start + steps; ++t)
      for (int j = 0; j < K; ++j) {
        const double v = p.y[c.seq][t * K + j];
        csum[j] += v, csq += v * v;
      }
  m.output_mean.resize(K);
  const double var = csq / (frames * K);  // about the PCA mean, around which coefficients are centred
  for (int j = 0; j < K; ++j) m.output_mean[j] = static_cast<float>(csum[j] / frames);
  const float ostd = static_cast<float>(std::sqrt(std::max(var, 1e-12)));
  m.output_std.assign(K, ostd);
  m.shared_output_std = true;
  for (auto& y : p.y)
    for (size_t i = 0; i < y.size(); ++i) y[i] = (y[i] - m.output_mean[i % K]) / ostd;
}

}  // namespace a2b::train
