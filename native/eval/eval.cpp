#include "eval/eval.h"

#include <cmath>


namespace a2b::eval {

double pixel_error(const float* p, const float* g, int64_t T) {
  double sum = 0;
  for (int64_t t = 0; t < T; ++t) {
    double e = 0;
    for (int j = 0; j < 100; ++j) e += double(p[t * 100 + j] - g[t * 100 + j]) * (p[t * 100 + j] - g[t * 100 + j]);
    sum += std::sqrt(e / 100);
  }
  return T ? sum / T : 0;
}

double motion_std(const std::vector<float>& k, int64_t T) {
  double total = 0;
  for (int j = 0; j < 100; ++j) {
    double s = 0, s2 = 0;
    for (int64_t t = 0; t < T; ++t) s += k[t * 100 + j], s2 += double(k[t * 100 + j]) * k[t * 100 + j];
    const double m = s / T;
    total += std::sqrt(std::max(0.0, s2 / T - m * m));
  }
  return total / 100;
}

double lagged_correlation(const std::vector<float>& p, const std::vector<float>& g, int64_t T, int lag) {
  double mp[100] = {0}, mg[100] = {0};
  for (int64_t t = 0; t < T; ++t)
    for (int j = 0; j < 100; ++j) mp[j] += p[t * 100 + j] / double(T), mg[j] += g[t * 100 + j] / double(T);
  double spg = 0, spp = 0, sgg = 0;
  for (int64_t t = std::max<int64_t>(0, -lag); t < T && t + lag < T; ++t)
    for (int j = 0; j < 100; ++j) {
      const double a = p[(t + lag) * 100 + j] - mp[j], b = g[t * 100 + j] - mg[j];
      spg += a * b, spp += a * a, sgg += b * b;
    }
  return spg / std::sqrt(spp * sgg + 1e-300);
}

std::vector<std::string> piece_of_sequences(const train::Dataset& data) {
  std::vector<std::string> out;
  for (const train::Sequence& q : data.sequences) {
    std::string n = q.name;
    const size_t u = n.rfind('_');
    if (u != std::string::npos) n.resize(u);
    out.push_back(n);
  }
  return out;
}

}  // namespace a2b::eval
